//! Errors of the virtual lab tests: bad settings name the field, value and allowed range;
//! engine faults carry the engine's error (which names the step and particle).

use thiserror::Error;

/// Everything that can go wrong in a lab test.
#[derive(Debug, Error)]
pub enum LabError {
    /// A test setting is outside its allowed range.
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The specimen cannot be tested as asked (e.g. empty, or no gauge particles).
    #[error("specimen: {0}")]
    Specimen(String),
    /// A calibration problem is ill-posed (bad bounds, unknown target, no free variable).
    #[error("calibration: {0}")]
    Calibration(String),
    /// A checkpoint or output file could not be written or read, or is damaged.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// A test that assumes static equilibrium never reached it (loading too fast).
    #[error("not quasi-static: {0}")]
    NotQuasiStatic(String),
    /// The engine stopped with an error.
    #[error("engine: {0}")]
    Engine(#[from] dem_core::CoreError),
    /// A static solve failed (a floating particle, an unheld body, a mechanism).
    #[error("static solve: {0}")]
    Static(#[from] dem_static::StaticError),
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, LabError>;

/// Turns an engine file error into [`LabError::File`], other engine errors into
/// [`LabError::Engine`].
pub(crate) fn file_error(e: dem_core::CoreError) -> LabError {
    match e {
        dem_core::CoreError::File { path, reason } => LabError::File { path, reason },
        other => LabError::Engine(other),
    }
}

pub(crate) fn check(field: &'static str, value: f64, ok: bool, allowed: &'static str) -> Result<()> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(LabError::InvalidParameter { field, value, allowed })
    }
}
