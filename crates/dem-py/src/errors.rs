//! How Rust errors become Python exceptions: bad input (a field outside its range, a wrong
//! length, an impossible request) raises `ValueError`, a bad index `IndexError`, a file
//! problem `OSError`, and a fault while simulating `ceramdem.SimulationError`; the message is
//! the Rust error's own text (field, value, allowed range).

use dem_core::CoreError;
use dem_defects::DefectError;
use dem_pack::PackError;
use dem_tests::LabError;
use pyo3::exceptions::{PyIndexError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;

pyo3::create_exception!(
    ceramdem,
    SimulationError,
    PyRuntimeError,
    "A fault while simulating: a runaway or non-finite particle, a placement or genesis stage \
     that could not reach its goal. The message names the step, particle or stage."
);

/// Which Python exception a Rust error becomes.
#[derive(Clone, Copy)]
enum Kind {
    Value,
    Index,
    Os,
    Simulation,
}

fn raise(kind: Kind, message: String) -> PyErr {
    match kind {
        Kind::Value => PyValueError::new_err(message),
        Kind::Index => PyIndexError::new_err(message),
        Kind::Os => PyOSError::new_err(message),
        Kind::Simulation => SimulationError::new_err(message),
    }
}

fn core_kind(e: &CoreError) -> Kind {
    match e {
        CoreError::InvalidParameter { .. }
        | CoreError::LengthMismatch { .. }
        | CoreError::TooMany { .. }
        | CoreError::SelfBond(_)
        | CoreError::TimeStepTooLarge { .. }
        | CoreError::Empty
        | CoreError::Checkpoint(_) => Kind::Value,
        CoreError::IndexOutOfRange { .. } => Kind::Index,
        CoreError::File { .. } => Kind::Os,
        CoreError::NonFinite { .. } | CoreError::Runaway { .. } | CoreError::WallRunaway { .. } => {
            Kind::Simulation
        }
    }
}

/// An error of one of the ceramdem crates, as a Python exception.
pub(crate) trait ToPyErr {
    /// The exception, with this error's message.
    fn to_py_err(self) -> PyErr;
}

impl ToPyErr for CoreError {
    fn to_py_err(self) -> PyErr {
        raise(core_kind(&self), self.to_string())
    }
}

impl ToPyErr for PackError {
    fn to_py_err(self) -> PyErr {
        let kind = match &self {
            PackError::InvalidParameter { .. } => Kind::Value,
            PackError::Placement { .. } => Kind::Simulation,
            PackError::Engine { source, .. } => core_kind(source),
            PackError::File { .. } => Kind::Os,
        };
        raise(kind, self.to_string())
    }
}

impl ToPyErr for DefectError {
    fn to_py_err(self) -> PyErr {
        let kind = match &self {
            DefectError::InvalidParameter { .. } | DefectError::PoreDoesNotFit { .. } => Kind::Value,
            DefectError::PlacementFailed { .. } => Kind::Simulation,
            DefectError::Core(source) => core_kind(source),
        };
        raise(kind, self.to_string())
    }
}

impl ToPyErr for LabError {
    fn to_py_err(self) -> PyErr {
        let kind = match &self {
            LabError::InvalidParameter { .. } | LabError::Specimen(_) | LabError::Calibration(_) => {
                Kind::Value
            }
            LabError::File { .. } => Kind::Os,
            LabError::NotQuasiStatic(_) => Kind::Simulation,
            // A static solve without one equilibrium (a floating body, a mechanism).
            LabError::Static(_) => Kind::Simulation,
            LabError::Engine(source) => core_kind(source),
        };
        raise(kind, self.to_string())
    }
}

/// `Result<T, E>` to `PyResult<T>` for the crates' errors.
pub(crate) trait OrRaise<T> {
    /// The value, or the error as a Python exception.
    fn or_raise(self) -> pyo3::PyResult<T>;
}

impl<T, E: ToPyErr> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> pyo3::PyResult<T> {
        self.map_err(ToPyErr::to_py_err)
    }
}

/// A `ValueError` in the crates' wording: `invalid FIELD = VALUE: allowed RANGE`.
pub(crate) fn invalid(field: &str, value: impl std::fmt::Display, allowed: &str) -> PyErr {
    PyValueError::new_err(format!("invalid {field} = {value}: allowed {allowed}"))
}

/// A `FileNotFoundError` naming `path` if it does not exist (before a load whose own error
/// would not say so).
pub(crate) fn must_exist(path: &std::path::Path) -> pyo3::PyResult<()> {
    if path.exists() {
        Ok(())
    } else {
        Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!("{}: no such file", path.display())))
    }
}
