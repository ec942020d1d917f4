//! The static elastic solve of the UCS test (`dem_tests::elastic`): E and nu of a specimen
//! without time stepping, by prescribed platen displacements in a few load steps, with the
//! load-step curve and the displacement field of the last step as numpy arrays (SI units).

use crate::arrays::{f64s, i64s, to_python, vec2s};
use crate::errors::{invalid, OrRaise};
use crate::specimen::PySpecimen;
use dem_static::ContactMode;
use dem_tests::elastic::{run_static_ucs_field, StaticUcsConfig, StaticUcsField, StaticUcsResult};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1};
use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

/// The result and field together, the form of `to_json` / `from_json`.
#[derive(Serialize, Deserialize)]
struct Document {
    result: StaticUcsResult,
    field: StaticUcsField,
}

/// The result of a static UCS solve: E and nu fitted over the load steps' strain window,
/// the load steps, and the displacement field of the last step (SI units, compression
/// positive for the axial stress and strain).
#[pyclass(module = "ceramdem", name = "StaticUcsResult", frozen)]
pub struct PyStaticUcsResult {
    doc: Document,
}

#[pymethods]
impl PyStaticUcsResult {
    /// Young's modulus (Pa): slope of the platen stress over the platen strain in the window.
    #[getter]
    fn youngs_modulus(&self) -> f64 {
        self.doc.result.youngs_modulus
    }
    /// Poisson's ratio (-): slope of lateral over axial strain in the window.
    #[getter]
    fn poisson_ratio(&self) -> f64 {
        self.doc.result.poisson_ratio
    }
    /// Young's modulus from the gauge bands' axial strain (Pa), same window.
    #[getter]
    fn youngs_modulus_gauge(&self) -> f64 {
        self.doc.result.youngs_modulus_gauge
    }
    /// Axial strain of each load step (-, from the initial platen gap, seating included).
    #[getter]
    fn axial_strain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.doc.result.curve.iter().map(|p| p.axial_strain))
    }
    /// Axial stress of each load step (Pa, the mean of the two platens).
    #[getter]
    fn axial_stress<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.doc.result.curve.iter().map(|p| p.axial_stress))
    }
    /// Lateral strain of each load step (-, expansion positive, from the side gauges).
    #[getter]
    fn lateral_strain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.doc.result.curve.iter().map(|p| p.lateral_strain))
    }
    /// Active-set iterations (linear solves) of each load step.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.doc.result.curve.iter().map(|p| p.iterations as i64))
    }
    /// Displacement of every particle at the last load step (m), shape (n, 2), in the
    /// specimen's particle order.
    #[getter]
    fn displacements<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.doc.field.displacement.iter().copied())
    }
    /// Rotation of every particle at the last load step (rad, counter-clockwise), shape (n,).
    #[getter]
    fn rotations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.doc.field.rotation.iter().copied())
    }
    /// Free degrees of freedom of the solve.
    #[getter]
    fn dofs(&self) -> usize {
        self.doc.result.dofs
    }
    /// Floating particles (rattlers) held in place.
    #[getter]
    fn floating_held(&self) -> usize {
        self.doc.result.floating_held
    }
    /// Strain energy of the bonds and contacts at the last step (J).
    #[getter]
    fn strain_energy(&self) -> f64 {
        self.doc.result.strain_energy
    }
    /// Wall-clock seconds of the solves (s).
    #[getter]
    fn seconds(&self) -> f64 {
        self.doc.result.solve_seconds
    }
    /// The whole result as a dict (the Rust `StaticUcsResult`: settings, load steps, counts;
    /// SI units), without the displacement field.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.doc.result)
    }
    /// The result and the displacement field as JSON text (`{"result": ..., "field": ...}`,
    /// every float exact); `StaticUcsResult.from_json` reads it back.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.doc).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    }
    /// A result from the text of `to_json()`. Raises `ValueError` for text that is not one.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let doc: Document = serde_json::from_str(text).map_err(|e| {
            invalid(
                "text",
                format!("<{} characters>", text.len()),
                &format!("the JSON of StaticUcsResult.to_json() ({e})"),
            )
        })?;
        Ok(PyStaticUcsResult { doc })
    }
    fn __repr__(&self) -> String {
        let r = &self.doc.result;
        format!(
            "StaticUcsResult(E={:.4} GPa, nu={:.4}, steps={}, dofs={})",
            r.youngs_modulus / 1e9,
            r.poisson_ratio,
            r.curve.len(),
            r.dofs
        )
    }
}

/// Solves the UCS test's elastic response of `specimen` statically (no time stepping): the
/// platens of `ucs()` close by `strain` (-) in `load_steps` steps (>= 3) after seating on the
/// specimen, and E and nu are fitted over the axial strain `window` (-, from the initial
/// gap). `first_strain` (-) sets the strain of the first step (the others even from it to
/// `strain`; `None`: even steps from zero). `platen_friction` (-) as in `ucs()`.
/// `contacts`: `"active-set"` (contacts open, stick and slide with the load) or
/// `"initial-tangent"` (the contacts touching at the start stick, gaps stay open). The GIL is released while
/// solving. Raises `ValueError` naming a field out of range, `SimulationError` when the
/// specimen has no single equilibrium.
#[pyfunction]
#[pyo3(signature = (specimen, *, strain=1e-3, load_steps=4, first_strain=None, window=(0.0, 1.0), platen_friction=0.0, contacts="active-set"))]
pub fn static_ucs(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    strain: f64,
    load_steps: usize,
    first_strain: Option<f64>,
    window: (f64, f64),
    platen_friction: f64,
    contacts: &str,
) -> PyResult<PyStaticUcsResult> {
    let contacts = match contacts {
        "active-set" => ContactMode::ActiveSet,
        "initial-tangent" => ContactMode::InitialTangent,
        other => return Err(invalid("contacts", other, "\"active-set\" or \"initial-tangent\"")),
    };
    let config = StaticUcsConfig { strain, load_steps, first_strain, window, platen_friction, contacts };
    let asm = &specimen.asm;
    let (result, field) = py.detach(|| run_static_ucs_field(asm, &config)).or_raise()?;
    Ok(PyStaticUcsResult { doc: Document { result, field } })
}

/// The effective Young's modulus ratios E/E0 (-) of a plate with randomly oriented
/// elliptical holes at the pore contents `p` (-, paper eq 9) and eccentricities `q` (-, eq
/// 13), 1-D arrays (or lists) of equal length, by `scheme`: "mori-tanaka" (eq 14),
/// "self-consistent" (eq 15), "non-interaction" or "differential" (the `homog` crate;
/// Kachanov, Tsukrov & Shafiro 1994). Returns a float64 array. Raises `ValueError` for `p` outside [0, 1),
/// `q < 0`, or the self-consistent scheme at `3p + q >= 1`.
#[pyfunction]
pub fn modulus_ratio<'py>(
    py: Python<'py>,
    scheme: &str,
    p: PyArrayLike1<'py, f64, AllowTypeChange>,
    q: PyArrayLike1<'py, f64, AllowTypeChange>,
) -> PyResult<Bound<'py, PyAny>> {
    let scheme =
        homog::Scheme::ALL.into_iter().find(|s| s.name().eq_ignore_ascii_case(scheme)).ok_or_else(|| {
            invalid(
                "scheme",
                scheme,
                "\"mori-tanaka\", \"self-consistent\", \"non-interaction\" or \"differential\"",
            )
        })?;
    let (p, q) = (p.as_array(), q.as_array());
    if p.len() != q.len() {
        return Err(invalid("q.shape[0]", q.len(), &format!("{} (one q per p)", p.len())));
    }
    let mut out = Vec::with_capacity(p.len());
    for (p, q) in p.iter().zip(q.iter()) {
        out.push(
            scheme.evaluate(*p, *q).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?,
        );
    }
    Ok(f64s(py, out.into_iter()).into_any())
}
