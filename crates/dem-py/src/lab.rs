//! Virtual lab tests from Python: uniaxial compression (`ucs`, `UcsTest`), three-point
//! bending and SENB (`three_point_bend`, `senb`, `BendTest`), stepped in chunks with the GIL
//! released, a progress callback per sample and Ctrl-C checked between chunks; results with
//! numpy curves and the derived properties in SI units.

use crate::arrays::to_python;
use crate::arrays::{f64s, i64s, strs, vec2s};
use crate::errors::{invalid, OrRaise};
use crate::specimen::PySpecimen;
use crate::stepping::{crack_modes, STEP_CHUNK};
use crate::world::PyWorld;
use dem_core::{BreakEvent, DVec2, DampingParams, Rect, Stepper};
use dem_defects::Ellipse;
use dem_tests::bending::{BendConfig, BendResult, BendRun, NotchShape};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::modes::{analyse, ModeConfig};
use dem_tests::ucs::{ModulusWindow, StopRule, UcsConfig, UcsResult, UcsRun};
use dem_tests::LabRun;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use std::time::Instant;

/// Steps `run` until it is done or `max_steps` more steps were taken, releasing the GIL for
/// chunks of at most [`STEP_CHUNK`], calling `progress(sample)` after each chunk that
/// recorded a sample and checking for signals after each chunk. Adds the wall-clock time to
/// `seconds`. Returns whether the run is done.
pub(crate) fn drive<R: LabRun + Send>(
    py: Python<'_>,
    run: &mut R,
    stepper: &mut Stepper,
    seconds: &mut f64,
    max_steps: Option<u64>,
    progress: Option<&Bound<'_, PyAny>>,
    sample: impl Fn(Python<'_>, &R) -> PyResult<Py<PyAny>>,
) -> PyResult<bool> {
    let limit = max_steps.unwrap_or(u64::MAX);
    let mut taken = 0u64;
    while !run.is_done() && taken < limit {
        let t0 = Instant::now();
        let r = py.detach(|| loop {
            let tick = run.step(stepper)?;
            taken += 1;
            if tick.sampled || tick.done || taken >= limit || t0.elapsed() > STEP_CHUNK {
                return Ok::<_, dem_tests::LabError>(tick);
            }
        });
        *seconds += t0.elapsed().as_secs_f64();
        let tick = r.or_raise()?;
        if tick.sampled {
            if let Some(cb) = progress {
                cb.call1((sample(py, run)?,))?;
            }
        }
        py.check_signals()?;
    }
    Ok(run.is_done())
}

/// What the failure analysis of a finished test needs from its specimen.
#[derive(Clone)]
struct Context {
    region: Rect,
    pores: Vec<Ellipse>,
    mean_radius: f64,
}

impl Context {
    fn of(s: &PySpecimen) -> Context {
        Context {
            region: s.asm.specimen,
            pores: s.pores.clone(),
            mean_radius: s.asm.world.particles().mean_radius(),
        }
    }
}

/// One sample of a UCS run, as passed to a `progress` callback (SI units, compression
/// positive).
#[pyclass(module = "ceramdem", name = "UcsSample", frozen, get_all)]
#[derive(Clone)]
pub struct PyUcsSample {
    /// Step counter.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Axial strain from the platen gap (-).
    pub axial_strain: f64,
    /// Mean platen stress (Pa).
    pub axial_stress: f64,
    /// Lateral strain (-, expansion positive).
    pub lateral_strain: f64,
    /// Bonds broken so far.
    pub cracks: u64,
}

#[pymethods]
impl PyUcsSample {
    fn __repr__(&self) -> String {
        format!(
            "UcsSample(step={}, axial_strain={:.6}, axial_stress={:.4e}, cracks={})",
            self.step, self.axial_strain, self.axial_stress, self.cracks
        )
    }
}

fn ucs_sample(py: Python<'_>, run: &UcsRun) -> PyResult<Py<PyAny>> {
    let s = match run.samples.last() {
        Some(s) => s,
        None => return Ok(py.None()),
    };
    let o = PyUcsSample {
        step: s.step,
        time: s.time,
        axial_strain: s.axial_strain,
        axial_stress: s.axial_stress,
        lateral_strain: s.lateral_strain,
        cracks: s.cracks(),
    };
    Ok(Py::new(py, o)?.into_any())
}

/// The UCS settings from the Python options (see `UcsTest`).
#[allow(clippy::too_many_arguments)]
fn ucs_config(
    has_pores: bool,
    platen_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    platen_friction: f64,
    post_peak_fraction: f64,
    strain_cap: f64,
    stop_strain: Option<f64>,
    modulus_window: Option<(String, f64, f64)>,
    damage_allowance: f64,
    max_steps: u64,
    local_damping: f64,
) -> PyResult<UcsConfig> {
    let schedule = AdaptiveLoading::recommended_ucs(has_pores);
    let mut adaptive = schedule.with_elastic_factor(elastic_factor);
    adaptive.damage_allowance = damage_allowance;
    let modulus_window = match modulus_window {
        None => UcsConfig::default().modulus_window,
        Some((kind, lo, hi)) => match kind.as_str() {
            "peak_fraction" => ModulusWindow::PeakFraction(lo, hi),
            "strain" => ModulusWindow::Strain(lo, hi),
            other => {
                return Err(invalid("modulus_window[0]", format!("'{other}'"), "'peak_fraction' or 'strain'"))
            }
        },
    };
    let cfg = UcsConfig {
        platen_speed,
        ramp_steps,
        adaptive,
        platen_friction,
        damping: DampingParams { local: local_damping, ..DampingParams::QUASI_STATIC },
        sample_every,
        stop: match stop_strain {
            Some(e) => StopRule::Strain(e),
            None => StopRule::PostPeak { fraction: post_peak_fraction, strain_cap },
        },
        modulus_window,
        max_steps,
        ..UcsConfig::default()
    };
    cfg.validate().or_raise()?;
    Ok(cfg)
}

/// A uniaxial compression test in progress, between two rigid frictionless (by default)
/// platens closing at `platen_speed` each (m/s). It can be run in parts (`run(max_steps)`),
/// interrupted (Ctrl-C or an exception from `progress`) and continued: the state stays
/// consistent after every step.
///
/// Options (SI units): `platen_speed` (m/s, each platen), `elastic_factor` (-, the speed
/// multiplier until the first bond break; default the validated 8, or 4 for a specimen with
/// pores; 1 = constant speed), `ramp_steps` (steps of the start-up ramp), `sample_every`
/// (steps between samples), `platen_friction` (-, the platens' friction coefficient),
/// `post_peak_fraction` (-, stop below this fraction of the peak; paper 0.8), `strain_cap`
/// (-, stop at this axial strain at the latest), `stop_strain` (-, stop at this strain
/// instead: elastic runs), `modulus_window` (-, `("peak_fraction", lo, hi)` with lo, hi as
/// fractions of the peak, default (0.1, 0.5), or `("strain", lo, hi)` with axial strains
/// (-): where E and nu are fitted), `damage_allowance` (-, the share of bonds that may break
/// before the fit window ends), `max_steps` (steps at most), `local_damping` (-, PFC's local
/// damping alpha in [0, 1)). Raises `ValueError` naming a bad option.
#[pyclass(module = "ceramdem", name = "UcsTest")]
pub struct PyUcsTest {
    run: UcsRun,
    stepper: Stepper,
    seconds: f64,
    ctx: Context,
}

#[pymethods]
impl PyUcsTest {
    #[new]
    #[pyo3(signature = (specimen, *, platen_speed=0.25, elastic_factor=None, ramp_steps=1000, sample_every=100, platen_friction=0.0, post_peak_fraction=0.8, strain_cap=0.02, stop_strain=None, modulus_window=None, damage_allowance=0.0, max_steps=5_000_000, local_damping=0.7))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        specimen: PyRef<'_, PySpecimen>,
        platen_speed: f64,
        elastic_factor: Option<f64>,
        ramp_steps: u64,
        sample_every: u64,
        platen_friction: f64,
        post_peak_fraction: f64,
        strain_cap: f64,
        stop_strain: Option<f64>,
        modulus_window: Option<(String, f64, f64)>,
        damage_allowance: f64,
        max_steps: u64,
        local_damping: f64,
    ) -> PyResult<Self> {
        let cfg = ucs_config(
            specimen.has_pores(),
            platen_speed,
            elastic_factor,
            ramp_steps,
            sample_every,
            platen_friction,
            post_peak_fraction,
            strain_cap,
            stop_strain,
            modulus_window,
            damage_allowance,
            max_steps,
            local_damping,
        )?;
        let run = UcsRun::new(&specimen.asm, &cfg).or_raise()?;
        Ok(PyUcsTest { run, stepper: Stepper::new(), seconds: 0.0, ctx: Context::of(&specimen) })
    }

    /// Steps until the test ends (or `max_steps` more steps), calling `progress(UcsSample)`
    /// after samples. The GIL is released while stepping; Ctrl-C raises `KeyboardInterrupt`
    /// after a whole step (call `run()` again to continue). Returns True once done.
    #[pyo3(signature = (max_steps=None, progress=None))]
    fn run(
        &mut self,
        py: Python<'_>,
        max_steps: Option<u64>,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        drive(
            py,
            &mut self.run,
            &mut self.stepper,
            &mut self.seconds,
            max_steps,
            progress.as_ref(),
            ucs_sample,
        )
    }

    /// Steps taken (of the recorded history).
    #[getter]
    fn steps(&self) -> u64 {
        self.run.steps
    }
    /// True once the test has ended.
    #[getter]
    fn done(&self) -> bool {
        self.run.is_done()
    }
    /// Samples recorded so far.
    #[getter]
    fn samples(&self) -> usize {
        self.run.samples.len()
    }
    /// A copy of the world in its current state (specimen and platens).
    #[getter]
    fn world(&self) -> PyWorld {
        PyWorld::wrap(self.run.world.clone())
    }
    /// The result so far (final once `done`).
    fn result(&self) -> UcsResultPy {
        UcsResultPy::new(self.run.clone().finish(self.seconds).0, self.ctx.clone())
    }
}

/// Runs a UCS test of `specimen` to its end (the specimen is not changed) and returns the
/// `UcsResult`; `progress(UcsSample)` is called after every sample. The GIL is released
/// while stepping; Ctrl-C raises `KeyboardInterrupt` (use `UcsTest` to continue an
/// interrupted run).
///
/// Options (SI units): `platen_speed` (m/s, each platen), `elastic_factor` (-, the speed
/// multiplier until the first bond break; default the validated 8, or 4 for a specimen with
/// pores; 1 = constant speed), `ramp_steps` (steps of the start-up ramp), `sample_every`
/// (steps between samples), `platen_friction` (-, the platens' friction coefficient),
/// `post_peak_fraction` (-, stop below this fraction of the peak; paper 0.8), `strain_cap`
/// (-, stop at this axial strain at the latest), `stop_strain` (-, stop at this strain
/// instead: elastic runs), `modulus_window` (-, `("peak_fraction", lo, hi)` with lo, hi as
/// fractions of the peak, default (0.1, 0.5), or `("strain", lo, hi)` with axial strains
/// (-): where E and nu are fitted), `damage_allowance` (-, the share of bonds that may break
/// before the fit window ends), `max_steps` (steps at most), `local_damping` (-, PFC's local
/// damping alpha in [0, 1)).
#[pyfunction]
#[pyo3(signature = (specimen, *, platen_speed=0.25, elastic_factor=None, ramp_steps=1000, sample_every=100, platen_friction=0.0, post_peak_fraction=0.8, strain_cap=0.02, stop_strain=None, modulus_window=None, damage_allowance=0.0, max_steps=5_000_000, local_damping=0.7, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn ucs(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    platen_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    platen_friction: f64,
    post_peak_fraction: f64,
    strain_cap: f64,
    stop_strain: Option<f64>,
    modulus_window: Option<(String, f64, f64)>,
    damage_allowance: f64,
    max_steps: u64,
    local_damping: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<UcsResultPy> {
    let mut t = PyUcsTest::new(
        specimen,
        platen_speed,
        elastic_factor,
        ramp_steps,
        sample_every,
        platen_friction,
        post_peak_fraction,
        strain_cap,
        stop_strain,
        modulus_window,
        damage_allowance,
        max_steps,
        local_damping,
    )?;
    t.run(py, None, progress)?;
    Ok(UcsResultPy::new(t.run.finish(t.seconds).0, t.ctx))
}

/// Parses the JSON of a result's `to_json()`; a `ValueError` naming `what` otherwise.
fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| {
        invalid(
            "text",
            format!("<{} characters>", text.len()),
            &format!("the JSON of {what}.to_json() ({e})"),
        )
    })
}

/// Failure mode of a finished compression test: label, region letter, axial fraction.
type Mode = Option<(&'static str, &'static str, Option<f64>)>;

fn failure_mode(cracks: &[BreakEvent], ctx: &Context) -> Mode {
    if cracks.is_empty() || ctx.mean_radius <= 0.0 {
        return None;
    }
    analyse(cracks, &ctx.region, &ctx.pores, ctx.mean_radius, &ModeConfig::default())
        .ok()
        .map(|a| (a.mode.label(), a.mode.letter(), a.features.axial_fraction))
}

/// The result of a UCS test. Properties in SI units (Pa, -), compression positive; curves as
/// numpy arrays, one entry per sample; microcracks as arrays, one entry per broken bond.
#[pyclass(module = "ceramdem", name = "UcsResult", frozen)]
pub struct UcsResultPy {
    r: UcsResult,
    mode: Mode,
}

impl UcsResultPy {
    fn new(r: UcsResult, ctx: Context) -> UcsResultPy {
        let mode = failure_mode(&r.cracks, &ctx);
        UcsResultPy { r, mode }
    }
}

#[pymethods]
impl UcsResultPy {
    /// Young's modulus E (Pa) fitted in the modulus window; None with fewer than 3 samples.
    #[getter]
    fn youngs_modulus(&self) -> Option<f64> {
        self.r.properties.youngs_modulus
    }
    /// Poisson's ratio nu (-) from the same window.
    #[getter]
    fn poisson_ratio(&self) -> Option<f64> {
        self.r.properties.poisson_ratio
    }
    /// E (Pa) with the gauge-band axial strain (free of platen bedding).
    #[getter]
    fn youngs_modulus_gauge(&self) -> Option<f64> {
        self.r.properties.youngs_modulus_gauge
    }
    /// nu (-) with the gauge-band axial strain.
    #[getter]
    fn poisson_ratio_gauge(&self) -> Option<f64> {
        self.r.properties.poisson_ratio_gauge
    }
    /// Compressive strength: the peak axial stress (Pa).
    #[getter]
    fn ucs(&self) -> f64 {
        self.r.properties.peak_stress
    }
    /// Axial strain at the peak (-).
    #[getter]
    fn strain_at_peak(&self) -> f64 {
        self.r.properties.strain_at_peak
    }
    /// Crack-initiation stress (Pa): stress when the crack count first reached 1 % of its
    /// value at the peak; None if no bond broke before the peak.
    #[getter]
    fn crack_initiation_stress(&self) -> Option<f64> {
        self.r.properties.crack_initiation_stress
    }
    /// Stress at the first bond break (Pa).
    #[getter]
    fn first_break_stress(&self) -> Option<f64> {
        self.r.properties.first_break_stress
    }
    /// Why the run stopped: 'PostPeak', 'StrainCap', 'Strain' or 'StepCap'.
    #[getter]
    fn stop(&self) -> String {
        format!("{:?}", self.r.stop)
    }
    /// Steps of the recorded history.
    #[getter]
    fn steps(&self) -> u64 {
        self.r.steps
    }
    /// Wall-clock seconds of stepping.
    #[getter]
    fn seconds(&self) -> f64 {
        self.r.seconds
    }
    /// Particles and intact bonds at the start.
    #[getter]
    fn particles(&self) -> usize {
        self.r.particles
    }
    /// Intact bonds at the start.
    #[getter]
    fn bonds(&self) -> usize {
        self.r.bonds
    }
    /// Failure mode (docs/modes.md): 'brittle fracture', 'tensile-shear mix', 'axial
    /// splitting' or 'undetermined'; None without cracks.
    #[getter]
    fn failure_mode(&self) -> Option<&'static str> {
        self.mode.map(|m| m.0)
    }
    /// The paper's region letter of the failure mode (A, B, C or '-').
    #[getter]
    fn failure_letter(&self) -> Option<&'static str> {
        self.mode.map(|m| m.1)
    }
    /// Axial share of the directed macrocrack length (-), the measure the mode is read from.
    #[getter]
    fn axial_fraction(&self) -> Option<f64> {
        self.mode.and_then(|m| m.2)
    }

    /// Step of each sample (int64).
    #[getter]
    fn step<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.r.samples.iter().map(|s| s.step as i64))
    }
    /// Simulated time of each sample (s).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.samples.iter().map(|s| s.time))
    }
    /// Axial strain (-, platen gap).
    #[getter]
    fn strain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.samples.iter().map(|s| s.axial_strain))
    }
    /// Axial stress (Pa, mean of the platens).
    #[getter]
    fn stress<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.samples.iter().map(|s| s.axial_stress))
    }
    /// Lateral strain (-, expansion positive).
    #[getter]
    fn lateral_strain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.samples.iter().map(|s| s.lateral_strain))
    }
    /// Axial strain of the inner gauge bands (-).
    #[getter]
    fn gauge_strain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.samples.iter().map(|s| s.gauge_axial_strain))
    }
    /// Bonds broken in tension so far, per sample (int64).
    #[getter]
    fn cracks_tensile<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.r.samples.iter().map(|s| s.cracks_tensile as i64))
    }
    /// Bonds broken in shear so far, per sample (int64).
    #[getter]
    fn cracks_shear<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.r.samples.iter().map(|s| s.cracks_shear as i64))
    }
    /// Total bonds broken so far, per sample (int64): the crack-count curve.
    #[getter]
    fn crack_count<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.r.samples.iter().map(|s| s.cracks() as i64))
    }
    /// Microcrack midpoints (c, 2) (m).
    #[getter]
    fn crack_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.r.cracks.iter().map(|c| c.midpoint))
    }
    /// Microcrack orientations (c,) (rad, crack line from +x, in (-pi/2, pi/2]).
    #[getter]
    fn crack_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.cracks.iter().map(|c| c.orientation))
    }
    /// Microcrack lengths (c,) (m, the bond diameter 2 Rbar).
    #[getter]
    fn crack_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.r.cracks.iter().map(|c| c.length))
    }
    /// Microcrack failure modes (c,) as str: 'tensile' or 'shear'.
    #[getter]
    fn crack_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        strs(py, crack_modes(&self.r.cracks))
    }
    /// Step at which each microcrack formed (c,) (int64).
    #[getter]
    fn crack_steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.r.cracks.iter().map(|c| c.step as i64))
    }
    /// The full result as JSON text (the Rust `UcsResult`: settings, samples, cracks,
    /// properties).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.r).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    }
    /// A result from the text of `to_json()` (every float exact). The failure mode needs
    /// the specimen's geometry and pores, which the text does not hold: pass the `specimen`
    /// the test ran on to have `failure_mode` again, otherwise it is `None`. Raises
    /// `ValueError` for text that is not a `UcsResult`.
    #[staticmethod]
    #[pyo3(signature = (text, specimen=None))]
    fn from_json(text: &str, specimen: Option<PyRef<'_, PySpecimen>>) -> PyResult<Self> {
        let r: UcsResult = parse_json(text, "UcsResult")?;
        let ctx = match specimen {
            Some(s) => Context::of(&s),
            None => {
                Context { region: Rect::new(DVec2::ZERO, DVec2::ONE), pores: Vec::new(), mean_radius: 0.0 }
            }
        };
        Ok(UcsResultPy::new(r, ctx))
    }
    /// The derived properties as a dict (SI units).
    fn properties<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.r.properties)
    }
    fn __repr__(&self) -> String {
        let p = &self.r.properties;
        let opt =
            |v: Option<f64>, s: f64| v.map(|v| format!("{:.4}", v / s)).unwrap_or_else(|| "None".into());
        format!(
            "UcsResult(E={} GPa, nu={}, UCS={:.2} MPa, sigma_ci={} MPa, cracks={}, stop={:?})",
            opt(p.youngs_modulus, 1e9),
            opt(p.poisson_ratio, 1.0),
            p.peak_stress / 1e6,
            opt(p.crack_initiation_stress, 1e6),
            self.r.cracks.len(),
            self.r.stop
        )
    }
}

/// One sample of a bending test, as passed to a `progress` callback.
#[pyclass(module = "ceramdem", name = "BendSample", frozen, get_all)]
#[derive(Clone)]
pub struct PyBendSample {
    /// Step counter.
    pub step: u64,
    /// Pin displacement (m, downwards positive).
    pub deflection: f64,
    /// Pin load (N; per metre of thickness at the default 1 m).
    pub load: f64,
    /// Bonds broken so far.
    pub cracks: u64,
}

#[pymethods]
impl PyBendSample {
    fn __repr__(&self) -> String {
        format!(
            "BendSample(step={}, deflection={:.4e}, load={:.4e}, cracks={})",
            self.step, self.deflection, self.load, self.cracks
        )
    }
}

fn bend_sample(py: Python<'_>, run: &BendRun) -> PyResult<Py<PyAny>> {
    let s = match run.samples.last() {
        Some(s) => s,
        None => return Ok(py.None()),
    };
    let o = PyBendSample {
        step: s.step,
        deflection: s.deflection,
        load: s.load,
        cracks: s.cracks.0 + s.cracks.1,
    };
    Ok(Py::new(py, o)?.into_any())
}

#[allow(clippy::too_many_arguments)]
fn bend_config(
    notch_depth: f64,
    notch_width: f64,
    notch_shape: &str,
    span: f64,
    pin_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    contact_friction: f64,
    post_peak_fraction: f64,
    deflection_cap: f64,
    max_steps: u64,
    local_damping: f64,
) -> PyResult<BendConfig> {
    let notch_shape = match notch_shape {
        "slot" => NotchShape::Slot,
        "crack" => NotchShape::Crack,
        other => return Err(invalid("notch_shape", format!("'{other}'"), "'slot' or 'crack'")),
    };
    let cfg = BendConfig {
        span,
        pin_speed,
        ramp_steps,
        adaptive: AdaptiveLoading::RECOMMENDED_BENDING.with_elastic_factor(elastic_factor),
        contact_friction,
        damping: DampingParams { local: local_damping, ..DampingParams::QUASI_STATIC },
        sample_every,
        post_peak_fraction,
        deflection_cap,
        notch_depth,
        notch_width,
        notch_shape,
        max_steps,
    };
    cfg.validate().or_raise()?;
    Ok(cfg)
}

/// A three-point bending test in progress (SENB with `notch_depth > 0`): the beam (pack it
/// e.g. 3.6 x 0.75 mm) on two supports `span` apart, loaded at mid-span by a pin moving down
/// at `pin_speed` (m/s). Run in parts with `run()`, like `UcsTest`.
///
/// Options (SI units): `notch_depth` (m, 0 = plain 3PB), `notch_width` (m, 0 = two mean
/// particle diameters), `notch_shape` ('slot': particles deleted; 'crack': bonds cut along
/// the mid-span line), `span` (m), `pin_speed` (m/s), `elastic_factor` (-, the speed
/// multiplier until the first break; default the validated 16 with a rewind; 1 = constant
/// speed), `ramp_steps` (steps of the start-up ramp), `sample_every` (steps between
/// samples), `contact_friction` (-, friction coefficient of the pin and supports),
/// `post_peak_fraction` (-, stop below this fraction of the peak load), `deflection_cap`
/// (-, pin travel over the beam depth at the latest), `max_steps` (steps at most),
/// `local_damping` (-, PFC's local damping alpha in [0, 1)).
#[pyclass(module = "ceramdem", name = "BendTest")]
pub struct PyBendTest {
    run: BendRun,
    stepper: Stepper,
    seconds: f64,
}

#[pymethods]
impl PyBendTest {
    #[new]
    #[pyo3(signature = (specimen, *, notch_depth=0.0, notch_width=0.0, notch_shape="slot", span=3e-3, pin_speed=0.05, elastic_factor=None, ramp_steps=1000, sample_every=100, contact_friction=0.0, post_peak_fraction=0.8, deflection_cap=0.05, max_steps=20_000_000, local_damping=0.7))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        specimen: PyRef<'_, PySpecimen>,
        notch_depth: f64,
        notch_width: f64,
        notch_shape: &str,
        span: f64,
        pin_speed: f64,
        elastic_factor: Option<f64>,
        ramp_steps: u64,
        sample_every: u64,
        contact_friction: f64,
        post_peak_fraction: f64,
        deflection_cap: f64,
        max_steps: u64,
        local_damping: f64,
    ) -> PyResult<Self> {
        let cfg = bend_config(
            notch_depth,
            notch_width,
            notch_shape,
            span,
            pin_speed,
            elastic_factor,
            ramp_steps,
            sample_every,
            contact_friction,
            post_peak_fraction,
            deflection_cap,
            max_steps,
            local_damping,
        )?;
        let run = BendRun::new(&specimen.asm, &cfg).or_raise()?;
        Ok(PyBendTest { run, stepper: Stepper::new(), seconds: 0.0 })
    }

    /// Steps until the test ends (or `max_steps` more steps), calling `progress(BendSample)`
    /// after samples; GIL released, Ctrl-C raises `KeyboardInterrupt`. Returns True once
    /// done.
    #[pyo3(signature = (max_steps=None, progress=None))]
    fn run(
        &mut self,
        py: Python<'_>,
        max_steps: Option<u64>,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        drive(
            py,
            &mut self.run,
            &mut self.stepper,
            &mut self.seconds,
            max_steps,
            progress.as_ref(),
            bend_sample,
        )
    }
    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.run.steps
    }
    /// True once the test has ended.
    #[getter]
    fn done(&self) -> bool {
        self.run.is_done()
    }
    /// A copy of the world in its current state (beam, supports and pin).
    #[getter]
    fn world(&self) -> PyWorld {
        PyWorld::wrap(self.run.world.clone())
    }
    /// The result so far (final once `done`).
    fn result(&self) -> BendResultPy {
        BendResultPy(self.run.clone().finish(self.seconds))
    }
}

#[allow(clippy::too_many_arguments)]
fn run_bend(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    notch_depth: f64,
    notch_width: f64,
    notch_shape: &str,
    span: f64,
    pin_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    contact_friction: f64,
    post_peak_fraction: f64,
    deflection_cap: f64,
    max_steps: u64,
    local_damping: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<BendResultPy> {
    let mut t = PyBendTest::new(
        specimen,
        notch_depth,
        notch_width,
        notch_shape,
        span,
        pin_speed,
        elastic_factor,
        ramp_steps,
        sample_every,
        contact_friction,
        post_peak_fraction,
        deflection_cap,
        max_steps,
        local_damping,
    )?;
    t.run(py, None, progress)?;
    Ok(BendResultPy(t.run.finish(t.seconds)))
}

/// Runs a three-point bending test of the beam `specimen` to its end and returns the
/// `BendResult` (bending strength). Options (SI units) as `BendTest`, without the notch:
/// `span` (m, between the supports), `pin_speed` (m/s), `elastic_factor` (-, the speed
/// multiplier until the first break; default 16 with a rewind), `ramp_steps`,
/// `sample_every` (steps), `contact_friction` (-, pin and supports), `post_peak_fraction`
/// (-, of the peak load), `deflection_cap` (-, pin travel over the depth), `max_steps`,
/// `local_damping` (-, alpha in [0, 1)).
#[pyfunction]
#[pyo3(signature = (specimen, *, span=3e-3, pin_speed=0.05, elastic_factor=None, ramp_steps=1000, sample_every=100, contact_friction=0.0, post_peak_fraction=0.8, deflection_cap=0.05, max_steps=20_000_000, local_damping=0.7, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn three_point_bend(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    span: f64,
    pin_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    contact_friction: f64,
    post_peak_fraction: f64,
    deflection_cap: f64,
    max_steps: u64,
    local_damping: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<BendResultPy> {
    run_bend(
        py,
        specimen,
        0.0,
        0.0,
        "slot",
        span,
        pin_speed,
        elastic_factor,
        ramp_steps,
        sample_every,
        contact_friction,
        post_peak_fraction,
        deflection_cap,
        max_steps,
        local_damping,
        progress,
    )
}

/// Runs a single-edge-notched-beam test and returns the `BendResult` with the fracture
/// toughness K_IC (ASTM E399). Options (SI units) as `BendTest`: `notch_depth` (m, at
/// mid-span; the paper's 0.375 mm by default), `notch_width` (m, 0 = two mean particle
/// diameters), `notch_shape` ('slot' or 'crack'), `span` (m), `pin_speed` (m/s),
/// `elastic_factor` (-, the speed multiplier until the first break), `ramp_steps`,
/// `sample_every` (steps), `contact_friction` (-, pin and supports), `post_peak_fraction`
/// (-, of the peak load), `deflection_cap` (-, pin travel over the depth), `max_steps`,
/// `local_damping` (-, alpha in [0, 1)).
#[pyfunction]
#[pyo3(signature = (specimen, *, notch_depth=0.375e-3, notch_width=0.0, notch_shape="slot", span=3e-3, pin_speed=0.05, elastic_factor=None, ramp_steps=1000, sample_every=100, contact_friction=0.0, post_peak_fraction=0.8, deflection_cap=0.05, max_steps=20_000_000, local_damping=0.7, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn senb(
    py: Python<'_>,
    specimen: PyRef<'_, PySpecimen>,
    notch_depth: f64,
    notch_width: f64,
    notch_shape: &str,
    span: f64,
    pin_speed: f64,
    elastic_factor: Option<f64>,
    ramp_steps: u64,
    sample_every: u64,
    contact_friction: f64,
    post_peak_fraction: f64,
    deflection_cap: f64,
    max_steps: u64,
    local_damping: f64,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<BendResultPy> {
    run_bend(
        py,
        specimen,
        notch_depth,
        notch_width,
        notch_shape,
        span,
        pin_speed,
        elastic_factor,
        ramp_steps,
        sample_every,
        contact_friction,
        post_peak_fraction,
        deflection_cap,
        max_steps,
        local_damping,
        progress,
    )
}

/// The result of a bending test: peak load, bending strength, SENB fracture toughness, the
/// load-deflection curve and the microcracks (SI units; loads per metre of thickness at the
/// default 1 m).
#[pyclass(module = "ceramdem", name = "BendResult", frozen)]
pub struct BendResultPy(BendResult);

#[pymethods]
impl BendResultPy {
    /// Peak pin load P (N).
    #[getter]
    fn peak_load(&self) -> f64 {
        self.0.peak_load
    }
    /// Bending strength 3 P S / (2 B W^2) (Pa).
    #[getter]
    fn bending_strength(&self) -> f64 {
        self.0.bending_strength
    }
    /// Fracture toughness K_IC (Pa m^0.5) of a notched beam; None without a notch.
    #[getter]
    fn fracture_toughness(&self) -> Option<f64> {
        self.0.fracture_toughness
    }
    /// The notch as cut: (depth m, width m, particles removed), or None.
    #[getter]
    fn notch(&self) -> Option<(f64, f64, usize)> {
        self.0.notch
    }
    /// True if the post-peak rule ended the run (False: deflection or step cap).
    #[getter]
    fn post_peak_stop(&self) -> bool {
        self.0.post_peak_stop
    }
    /// Steps of the recorded history.
    #[getter]
    fn steps(&self) -> u64 {
        self.0.steps
    }
    /// Wall-clock seconds of stepping.
    #[getter]
    fn seconds(&self) -> f64 {
        self.0.seconds
    }
    /// Particles after notching.
    #[getter]
    fn particles(&self) -> usize {
        self.0.particles
    }
    /// Step of each sample (int64).
    #[getter]
    fn step<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.0.samples.iter().map(|s| s.step as i64))
    }
    /// Pin displacement per sample (m, downwards positive).
    #[getter]
    fn deflection<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.0.samples.iter().map(|s| s.deflection))
    }
    /// Pin load per sample (N).
    #[getter]
    fn load<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.0.samples.iter().map(|s| s.load))
    }
    /// Sum of the support reactions per sample (N).
    #[getter]
    fn reaction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.0.samples.iter().map(|s| s.reaction))
    }
    /// Total bonds broken so far, per sample (int64).
    #[getter]
    fn crack_count<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        i64s(py, self.0.samples.iter().map(|s| (s.cracks.0 + s.cracks.1) as i64))
    }
    /// Microcrack midpoints (c, 2) (m).
    #[getter]
    fn crack_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.0.cracks.iter().map(|c| c.midpoint))
    }
    /// Microcrack orientations (c,) (rad).
    #[getter]
    fn crack_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.0.cracks.iter().map(|c| c.orientation))
    }
    /// Microcrack failure modes (c,) as str: 'tensile' or 'shear'.
    #[getter]
    fn crack_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        strs(py, crack_modes(&self.0.cracks))
    }
    /// The full result as JSON text (the Rust `BendResult`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.0).map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
    }
    /// A result from the text of `to_json()` (every float exact). Raises `ValueError` for
    /// text that is not one.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(BendResultPy(parse_json(text, "BendResult")?))
    }
    fn __repr__(&self) -> String {
        format!(
            "BendResult(peak_load={:.4e} N, bending_strength={:.2} MPa, K_IC={}, cracks={})",
            self.0.peak_load,
            self.0.bending_strength / 1e6,
            self.0
                .fracture_toughness
                .map(|k| format!("{:.3} MPa m^0.5", k / 1e6))
                .unwrap_or_else(|| "None".into()),
            self.0.cracks.len()
        )
    }
}
