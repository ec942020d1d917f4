//! The calibration tests beyond the paper's from Python: confined (biaxial) compression with
//! servo walls, the Brazilian disk and direct tension. Each runs to its end with the GIL
//! released between chunks and returns the whole dem-tests result as a dict (SI units, the
//! fields of `result.json` of `cargo xtask lab`).

use crate::errors::OrRaise;
use crate::lab::drive;
use crate::specimen::PySpecimen;
use dem_core::Stepper;
use dem_tests::brazilian::{disk, BrazilianConfig, BrazilianRun};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::tension::{TensionConfig, TensionRun};
use dem_tests::ucs::{Confinement, UcsConfig, UcsRun};
use pyo3::prelude::*;

/// A serialisable result as a Python dict (through the `json` module).
fn to_dict<T: serde::Serialize>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    let text =
        serde_json::to_string(value).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

fn float(py: Python<'_>, v: f64) -> PyResult<Py<PyAny>> {
    Ok(v.into_pyobject(py)?.into_any().unbind())
}

/// Confined (biaxial) compression of `specimen` at the confining stress `confinement`
/// (sigma_3, Pa, >= 0): the specimen is brought to sigma_3 on all four sides, then loaded
/// axially by the platens at `platen_speed` (m/s each; `elastic_factor` (-) times faster
/// until the first break, default 8, 4 for a specimen with pores) to 80 % post-peak, the
/// sides held at sigma_3 by servo walls (`relaxation` (-, in (0, 1)), at most `max_speed`
/// (m/s; default 4 times the fastest platen speed, at least 1 m/s)); `platen_friction` (-)
/// of the platens. Returns the UCS result as a dict, with
/// `lateral_stress` (Pa, left and right wall per sample) and `properties.peak_stress`
/// (sigma_1 at the peak, Pa). `progress(sigma_1)` is called after each sample.
#[pyfunction]
#[pyo3(signature = (specimen, confinement, *, platen_speed=0.25, elastic_factor=None, platen_friction=0.0, sample_every=100, relaxation=0.5, max_speed=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn biaxial(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    confinement: f64,
    platen_speed: f64,
    elastic_factor: Option<f64>,
    platen_friction: f64,
    sample_every: u64,
    relaxation: f64,
    max_speed: Option<f64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let adaptive =
        AdaptiveLoading::recommended_ucs(!specimen.pores.is_empty()).with_elastic_factor(elastic_factor);
    let fastest = platen_speed * adaptive.elastic_factor.max(1.0);
    let cfg = UcsConfig {
        platen_speed,
        adaptive,
        platen_friction,
        sample_every,
        confinement: Some(Confinement {
            relaxation,
            max_speed: max_speed.unwrap_or((4.0 * fastest).max(1.0)),
            ..Confinement::at(confinement)
        }),
        ..UcsConfig::default()
    };
    let mut run = UcsRun::new(&specimen.asm, &cfg).or_raise()?;
    let (mut stepper, mut seconds) = (Stepper::new(), 0.0);
    drive(py, &mut run, &mut stepper, &mut seconds, None, progress.as_ref(), |py, r: &UcsRun| {
        float(py, r.samples.last().map_or(0.0, |s| s.axial_stress))
    })?;
    to_dict(py, &run.finish(seconds).0)
}

/// The Brazilian test: a disk of `diameter` (m) cut from the middle of `specimen` (at least
/// as wide and high), compressed between flat platens at `platen_speed` (m/s each; their
/// friction `platen_friction` (-)) to the
/// first drop below `drop_fraction` (-) of the peak after the centre has cracked. Returns the
/// result as a dict: `tensile_strength` = 2 P / (pi D t) (Pa), `peak_load` (N),
/// `loading_line_share`, `centre_cracked`, the samples. `progress(load)` after each sample.
#[pyfunction]
#[pyo3(signature = (specimen, diameter, *, platen_speed=0.05, platen_friction=0.0, sample_every=100, drop_fraction=0.5, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn brazilian(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    diameter: f64,
    platen_speed: f64,
    platen_friction: f64,
    sample_every: u64,
    drop_fraction: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let d = disk(&specimen.asm, diameter).or_raise()?;
    let cfg = BrazilianConfig {
        platen_speed,
        platen_friction,
        sample_every,
        drop_fraction,
        ..BrazilianConfig::default()
    };
    let mut run = BrazilianRun::new(&d, &cfg).or_raise()?;
    let (mut stepper, mut seconds) = (Stepper::new(), 0.0);
    drive(py, &mut run, &mut stepper, &mut seconds, None, progress.as_ref(), |py, r: &BrazilianRun| {
        float(py, r.samples.last().map_or(0.0, |s| s.load))
    })?;
    let r = run.finish(seconds).0;
    let dict = to_dict(py, &r)?;
    dict.bind(py).set_item("split_through_centre", r.split_through_centre())?;
    Ok(dict)
}

/// Direct tension of `specimen` pulled apart by its end layers (`grip_fraction` (-) of
/// the height at each end, clamped) at `grip_speed` (m/s each) to the drop below
/// `drop_fraction` (-) of the peak. Returns the result as a dict: `tensile_strength` (Pa), `youngs_modulus` (Pa,
/// fitted over 10-50 % of the peak), the samples (strain over the gauge length between the
/// grips). `progress(stress)` after each sample.
#[pyfunction]
#[pyo3(signature = (specimen, *, grip_speed=0.05, grip_fraction=0.1, sample_every=100, drop_fraction=0.5, progress=None))]
pub fn tension(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    grip_speed: f64,
    grip_fraction: f64,
    sample_every: u64,
    drop_fraction: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let cfg =
        TensionConfig { grip_speed, grip_fraction, sample_every, drop_fraction, ..TensionConfig::default() };
    let mut run = TensionRun::new(&specimen.asm, &cfg).or_raise()?;
    let (mut stepper, mut seconds) = (Stepper::new(), 0.0);
    drive(py, &mut run, &mut stepper, &mut seconds, None, progress.as_ref(), |py, r: &TensionRun| {
        float(py, r.samples.last().map_or(0.0, |s| s.stress))
    })?;
    to_dict(py, &run.finish(seconds).0)
}
