//! Three-point bending (3PB) and single-edge-notched beam (SENB) tests. The beam rests on two
//! supports at `x_c +- S/2` under its lower face and is loaded by a pin at mid-span on its
//! upper face, displacement-controlled. Supports and pin are short rigid wall segments
//! (length `4 r_max`, flat), an approximation of rollers documented in `docs/model.md`.
//! Bending strength `sigma_f = 3 P S / (2 B W^2)`; SENB toughness by ASTM E399 for S/W = 4:
//! `K_IC = P S / (B W^1.5) f(a/W)`.

use crate::error::{check, LabError, Result};
use crate::lab_run::{LabRun, Tick};
use crate::loading::{AdaptiveLoading, AdaptivePhase};
use crate::specimen::{extent, mean_density};
use dem_core::{BreakEvent, DVec2, DampingParams, Fire, Stepper, Wall, World};
use dem_pack::Assembly;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How the SENB notch is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NotchShape {
    /// A slot: the particles whose centres lie in the notch rectangle (`notch_width` by
    /// `notch_depth`, at mid-span on the lower face) are deleted. The paper's "incision".
    #[default]
    Slot,
    /// A sharp pre-crack of zero width: the bonds that cross the mid-span line from the lower
    /// face up to `notch_depth` are cut (`World::cut_bonds`); no particle is removed and the
    /// crack faces keep their contacts. `notch_width` is ignored. The limit of a fatigue
    /// pre-crack that ASTM E399 asks for.
    Crack,
}

impl NotchShape {
    /// True for the default, so that settings without a shape serialise as before.
    fn is_slot(&self) -> bool {
        *self == NotchShape::Slot
    }
}

/// Settings of a bending test (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BendConfig {
    /// Support span `S` (m); the paper: 3 mm.
    pub span: f64,
    /// Pin speed (m/s, downwards).
    pub pin_speed: f64,
    /// Steps over which the pin speed ramps up linearly.
    pub ramp_steps: u64,
    /// Faster loading until the first bond break ([`AdaptiveLoading::OFF`] = constant speed).
    pub adaptive: AdaptiveLoading,
    /// Friction of the pin and support contacts (-).
    pub contact_friction: f64,
    /// Damping of the particles.
    pub damping: DampingParams,
    /// Steps between samples.
    pub sample_every: u64,
    /// Stop when the load falls below this fraction of its peak (paper: 0.8).
    pub post_peak_fraction: f64,
    /// Stop at this pin displacement over the beam depth regardless (-).
    pub deflection_cap: f64,
    /// Notch depth `a` (m) for SENB; 0 for plain 3PB.
    pub notch_depth: f64,
    /// Notch width (m); 0 means two mean particle diameters.
    pub notch_width: f64,
    /// How the notch is made (default: a slot of deleted particles).
    #[serde(skip_serializing_if = "NotchShape::is_slot")]
    pub notch_shape: NotchShape,
    /// Hard cap on steps.
    pub max_steps: u64,
}

impl Default for BendConfig {
    fn default() -> Self {
        BendConfig {
            span: 3e-3,
            pin_speed: 0.05,
            ramp_steps: 1000,
            adaptive: AdaptiveLoading::OFF,
            contact_friction: 0.0,
            damping: DampingParams::QUASI_STATIC,
            sample_every: 100,
            post_peak_fraction: 0.8,
            deflection_cap: 0.05,
            notch_depth: 0.0,
            notch_width: 0.0,
            notch_shape: NotchShape::Slot,
            max_steps: 20_000_000,
        }
    }
}

impl BendConfig {
    /// The paper's SENB: a 0.375 mm notch (a/W = 0.5 for the 0.75 mm beam).
    pub fn senb() -> BendConfig {
        BendConfig { notch_depth: 0.375e-3, ..BendConfig::default() }
    }

    /// Checks every field on its own; [`BendRun::new`] also checks span and notch against
    /// the beam.
    pub fn validate(&self) -> Result<()> {
        check("pin_speed", self.pin_speed, self.pin_speed > 0.0, "> 0 m/s")?;
        check("span", self.span, self.span > 0.0, "> 0 m")?;
        check("contact_friction", self.contact_friction, self.contact_friction >= 0.0, ">= 0")?;
        check(
            "post_peak_fraction",
            self.post_peak_fraction,
            self.post_peak_fraction > 0.0 && self.post_peak_fraction < 1.0,
            "in (0, 1)",
        )?;
        check("deflection_cap", self.deflection_cap, self.deflection_cap > 0.0, "> 0")?;
        check("sample_every", self.sample_every as f64, self.sample_every >= 1, ">= 1")?;
        self.adaptive.validate()?;
        let d = self.adaptive.damage_allowance;
        check("adaptive.damage_allowance", d, d == 0.0, "0 in the bending tests (a UCS option)")?;
        check("notch_depth", self.notch_depth, self.notch_depth >= 0.0, ">= 0 m")?;
        check("notch_width", self.notch_width, self.notch_width >= 0.0, ">= 0 m")?;
        if self.notch_shape == NotchShape::Crack {
            check("notch_depth", self.notch_depth, self.notch_depth > 0.0, "> 0 m for a crack notch")?;
            check(
                "notch_width",
                self.notch_width,
                self.notch_width == 0.0,
                "0 for a crack notch (it has no width)",
            )?;
        }
        check("max_steps", self.max_steps as f64, self.max_steps >= 1, ">= 1")?;
        self.damping.validate()?;
        Ok(())
    }
}

/// One sample of a bending test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BendSample {
    /// Step counter.
    pub step: u64,
    /// Pin displacement (m, downwards positive).
    pub deflection: f64,
    /// Pin load `P` (N).
    pub load: f64,
    /// Sum of the support reactions (N).
    pub reaction: f64,
    /// Broken bonds so far (tensile, shear).
    pub cracks: (u64, u64),
}

/// Result of a bending test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BendResult {
    /// Settings.
    pub config: BendConfig,
    /// Particles after notching.
    pub particles: usize,
    /// Beam length and depth `W` (m).
    pub size: (f64, f64),
    /// Notch actually cut: depth, width (m), and particles removed (a slot; a crack has
    /// width and removed particles 0).
    pub notch: Option<(f64, f64, usize)>,
    /// Bonds cut by a [`NotchShape::Crack`] notch (0 for a slot).
    #[serde(default)]
    pub notch_bonds_cut: usize,
    /// Peak load `P` (N).
    pub peak_load: f64,
    /// Bending strength `3 P S / (2 B W^2)` (Pa) with `B` the thickness.
    pub bending_strength: f64,
    /// `K_IC` (Pa m^0.5) for a notched beam.
    pub fracture_toughness: Option<f64>,
    /// Steps of the recorded history.
    pub steps: u64,
    /// Steps computed and discarded by an adaptive-loading rewind (the cost is `steps` plus
    /// these).
    #[serde(default)]
    pub discarded_steps: u64,
    /// Steps with the pin held after a rewind while the beam settled (part of `steps`).
    #[serde(default)]
    pub settle_steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// True if the post-peak rule ended the run (false: deflection or step cap).
    pub post_peak_stop: bool,
    /// The curve.
    pub samples: Vec<BendSample>,
    /// Microcracks.
    pub cracks: Vec<BreakEvent>,
}

/// Bending strength of a beam: `sigma_f = 3 P S / (2 B W^2)`.
pub fn bending_strength(load: f64, span: f64, thickness: f64, depth: f64) -> f64 {
    3.0 * load * span / (2.0 * thickness * depth * depth)
}

/// ASTM E399 geometry factor of a single-edge-notched beam with S/W = 4:
/// `f(x) = 3 sqrt(x) [1.99 - x (1 - x)(2.15 - 3.93 x + 2.7 x^2)] / (2 (1 + 2x)(1 - x)^1.5)`.
pub fn senb_geometry_factor(x: f64) -> f64 {
    3.0 * x.sqrt() * (1.99 - x * (1.0 - x) * (2.15 - 3.93 * x + 2.7 * x * x))
        / (2.0 * (1.0 + 2.0 * x) * (1.0 - x).powf(1.5))
}

/// Mid-span compliance of a notched beam in three-point bending over that of the same beam
/// without the notch, `C / C0 = 1 + 8 (W / S) int_0^(a/W) f(x)^2 dx` with `f` the
/// [`senb_geometry_factor`]. From `G = (P^2 / 2B) dC/da = K^2 / E` (Irwin) with
/// `K = P S / (B W^1.5) f(a/W)`, integrated over the crack length, against the Euler-Bernoulli
/// compliance `C0 = S^3 / (4 E B W^3)`; e.g. Tada, Paris & Irwin, *The Stress Analysis of
/// Cracks Handbook*, 3rd ed., 2000, on compliance from the stress-intensity factor. Exact for
/// S/W = 4 (where `f` holds), 3.32 at a/W = 0.5; 1 without a notch.
pub fn notch_compliance_ratio(span: f64, depth: f64, notch: f64) -> f64 {
    let alpha = (notch / depth).clamp(0.0, 0.95);
    // Midpoint rule on 400 points: within 5e-6 of a 200,000-point sum at a/W = 0.5, 1e-4
    // relative at 0.9 (f^2 grows like x near 0 and like (1 - x)^-3 near 1).
    const POINTS: usize = 400;
    let h = alpha / POINTS as f64;
    let integral: f64 =
        (0..POINTS).map(|k| senb_geometry_factor((k as f64 + 0.5) * h).powi(2)).sum::<f64>() * h;
    1.0 + 8.0 * depth / span * integral
}

/// `K_IC = P S / (B W^1.5) f(a/W)` (ASTM E399, S/W = 4).
pub fn senb_toughness(load: f64, span: f64, thickness: f64, depth: f64, notch: f64) -> f64 {
    load * span / (thickness * depth.powf(1.5)) * senb_geometry_factor(notch / depth)
}

/// Runs a 3PB test (or SENB if `config.notch_depth > 0`) on a copy of the beam.
pub fn run_bend(assembly: &Assembly, config: &BendConfig) -> Result<BendResult> {
    let start = Instant::now();
    let mut run = BendRun::new(assembly, config)?;
    let mut stepper = Stepper::new();
    while !run.is_done() {
        run.step(&mut stepper)?;
    }
    Ok(run.finish(start.elapsed().as_secs_f64()))
}

/// Beam set-up revision in the ids of cached bending runs; bump it when a run's result changes.
pub const SETUP_REVISION: u32 = 6;

/// A bending test in progress: the (notched) beam on its supports under the pin and the
/// loop's state; serialises completely, so it can be checkpointed and resumed bit-identically.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BendRun {
    /// Settings.
    pub config: BendConfig,
    /// The beam with its supports and pin.
    pub world: World,
    /// Particle positions after notching (m), the reference of displacements.
    pub reference: Vec<DVec2>,
    /// Beam length and depth (m).
    pub size: (f64, f64),
    /// Notch cut: depth, width (m), particles removed (a crack notch: width and particles 0).
    pub notch: Option<(f64, f64, usize)>,
    /// Bonds cut by a crack notch.
    #[serde(default)]
    pub notch_bonds_cut: usize,
    /// Wall indices of the left support, right support and pin.
    pub walls: (usize, usize, usize),
    /// Steps taken.
    pub steps: u64,
    /// Samples so far.
    pub samples: Vec<BendSample>,
    /// Peak load so far (N), over samples in equilibrium ([`EQUILIBRIUM_TOLERANCE`]).
    pub peak: f64,
    /// Whether and how it stopped: `Some(true)` by the post-peak rule, `Some(false)` by a cap.
    pub stopped: Option<bool>,
    /// The adaptive loading phase (first break, saved states, discarded steps).
    #[serde(default)]
    pub phase: AdaptivePhase,
    /// Estimated period of the beam's first flexural mode (s), see [`flexural_period`]: the
    /// speed ramp lasts at least this long. 0 (checkpoints of set-up revision 1) ramps over
    /// `ramp_steps` alone.
    #[serde(default)]
    pub flexural_period: f64,
    /// The hold after a rewind, if one happened (see [`SETTLE_TOLERANCE`]).
    #[serde(default)]
    pub settling: Option<Settling>,
}

/// The pin's hold after a rewind: the saved state of the fast phase carries the beam's
/// oscillation in its flexural mode (at x16 the load there can be several times the static
/// one), so the pin stops until the beam is at rest, then loads at the nominal speed with a
/// ramp over the flexural period. The hold relaxes with FIRE ([`dem_core::Fire`]): only
/// the static state at the held deflection matters, and FIRE reaches it in fewer steps than
/// the local damping does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settling {
    /// Step count at which the pin stopped (that of the saved state).
    pub from: u64,
    /// Step count at which it started again, once the beam was at rest.
    pub resumed: Option<u64>,
    /// The relaxation's state during the hold.
    pub fire: Fire,
}

/// The beam counts as at rest when every sample over one flexural period (the ramp's
/// length) has the support reactions equal to the pin load within this fraction of it.
pub const SETTLE_TOLERANCE: f64 = 0.02;

/// The hold ends after this many flexural periods even if the beam is not yet at rest (the
/// run goes on; the peak still reads only samples in equilibrium).
pub const SETTLE_CAP_PERIODS: u64 = 8;

/// A sample counts for the peak load only if the support reactions equal the pin load to
/// within this fraction of it. The strength formulas assume a beam in static equilibrium;
/// a pin load the supports do not carry (an impact) or that differs from theirs (the beam
/// oscillating in its flexural mode, e.g. after a rewind) is partly the beam's inertia. 10 %
/// lies above the imbalance at the true peak of every bending run we examined (at most 9 %
/// in 34 runs at F = 2, where the first breaks already shake the beam: the rule leaves all
/// their peaks unchanged) and below the post-rewind transient it was made for (23 % at
/// F = 1, `docs/validation.md`).
pub const EQUILIBRIUM_TOLERANCE: f64 = 0.1;

/// Load of a sample as a peak candidate: the pin load if the beam is in equilibrium (see
/// [`EQUILIBRIUM_TOLERANCE`]), else 0.
fn equilibrium_load(s: &BendSample) -> f64 {
    if s.load > 0.0 && (s.reaction - s.load).abs() <= EQUILIBRIUM_TOLERANCE * s.load {
        s.load
    } else {
        0.0
    }
}

/// The post-peak stop rule on the samples so far (the last one just taken), with `window`
/// samples spanning at least one flexural period. The load has dropped below `fraction` of
/// `peak` after the first break either
/// - on a sample in equilibrium ([`EQUILIBRIUM_TOLERANCE`]): like the peak, the stop does
///   not read a beam swinging off its supports, whose pin load dips far below the static
///   one; or
/// - on every sample over the window: an oscillation about a static load above the
///   threshold rises above it within each period, so a drop sustained for a whole period is
///   real. This catches the beam broken through, whose halves carry nothing in equilibrium
///   (seed 2 of the calibrated 3PB at F = 1 fell from 91 kN/m to below 1 kN/m and, under
///   the first rule alone, would have loaded on to the deflection cap, millions of steps).
///
/// Samples without a broken bond never count: a rewind's hold starts before the first break.
pub fn post_peak_drop(samples: &[BendSample], peak: f64, fraction: f64, window: usize) -> bool {
    let below = |x: &BendSample| x.load < fraction * peak && x.cracks.0 + x.cracks.1 > 0;
    let Some(last) = samples.last() else { return false };
    peak > 0.0
        && ((equilibrium_load(last) > 0.0 && below(last))
            || (samples.len() >= window && samples.iter().rev().take(window).all(below)))
}

/// Period (s) of the first flexural mode of a simply supported Euler-Bernoulli beam of span
/// `span`, depth `depth`, Young's modulus `emod` and density `density`:
/// `omega_1 = (pi / S)^2 sqrt(E I / (rho A))` with `I / A = W^2 / 12` for a rectangular
/// section (e.g. Timoshenko, Young & Weaver, *Vibration Problems in Engineering*, 4th ed.,
/// 1974, section 5.3). A velocity ramp that lasts a whole period leaves this mode at rest.
pub fn flexural_period(span: f64, depth: f64, emod: f64, density: f64) -> f64 {
    let omega = (std::f64::consts::PI / span).powi(2) * (emod * depth * depth / (12.0 * density)).sqrt();
    2.0 * std::f64::consts::PI / omega
}

impl BendRun {
    /// Validates the settings, notches a copy of the beam and places supports and pin.
    pub fn new(assembly: &Assembly, config: &BendConfig) -> Result<BendRun> {
        config.validate()?;
        let mut world = crate::specimen::test_world(&assembly.world, config.damping, "the beam")?;
        let (lo, hi) = extent(&world);
        let (length, depth) = (hi.x - lo.x, hi.y - lo.y);
        if config.span >= length {
            return Err(LabError::InvalidParameter {
                field: "span",
                value: config.span,
                allowed: "< beam length",
            });
        }
        if config.notch_depth >= depth {
            return Err(LabError::InvalidParameter {
                field: "notch_depth",
                value: config.notch_depth,
                allowed: "< beam depth",
            });
        }
        let xc = 0.5 * (lo.x + hi.x);
        let p = world.particles();
        let rmax = p.max_radius();
        let r_mean = p.mean_radius();
        // Notch on the lower (tension) face at mid-span: delete particles whose centres lie in
        // it (a slot), or cut the bonds across the mid-span line (a crack).
        let mut bonds_cut = 0;
        let notch = if config.notch_depth > 0.0 && config.notch_shape == NotchShape::Crack {
            let top = DVec2::new(xc, lo.y + config.notch_depth);
            bonds_cut = world.cut_bonds(DVec2::new(xc, lo.y - rmax), top)?;
            Some((config.notch_depth, 0.0, 0))
        } else if config.notch_depth > 0.0 {
            let width = if config.notch_width > 0.0 { config.notch_width } else { 4.0 * r_mean };
            let mask: Vec<bool> = p
                .pos()
                .iter()
                .map(|x| (x.x - xc).abs() < 0.5 * width && x.y < lo.y + config.notch_depth)
                .collect();
            let removed = mask.iter().filter(|&&m| m).count();
            world.remove_particles(&mask)?;
            Some((config.notch_depth, width, removed))
        } else {
            None
        };
        let half = 2.0 * rmax;
        let seg = |a: DVec2, b: DVec2| -> Result<Wall> {
            Ok(Wall::segment(a, b)?.with_friction(config.contact_friction)?)
        };
        // Each support and the pin are seated on the beam's rough surface where they are (they
        // touch the disk that reaches furthest towards them, with zero overlap), so the pin
        // loads a supported beam from the first step instead of pushing it, free, into the
        // supports.
        let s2 = 0.5 * config.span;
        let p = world.particles();
        let (xl, xr) = (xc - s2, xc + s2);
        let yl = seat(p.pos(), p.radius(), xl - half, xl + half, Face::Lower);
        let yr = seat(p.pos(), p.radius(), xr - half, xr + half, Face::Lower);
        let yp = seat(p.pos(), p.radius(), xc - half, xc + half, Face::Upper);
        for (wall, y) in [("left support", yl), ("right support", yr), ("pin", yp)] {
            if !y.is_finite() {
                return Err(LabError::Specimen(format!("no disk within reach of the {wall}")));
            }
        }
        let left = world.add_wall(seg(DVec2::new(xl - half, yl), DVec2::new(xl + half, yl))?)?;
        let right = world.add_wall(seg(DVec2::new(xr - half, yr), DVec2::new(xr + half, yr))?)?;
        let pin = world.add_wall(seg(DVec2::new(xc + half, yp), DVec2::new(xc - half, yp))?)?;
        // The ramp period from the bond modulus (a lower bound of the beam's modulus: ours
        // is 1.5-2 times it, so the estimate errs long) and the beam's mean density; a notch
        // softens the beam, and the period grows with the square root of the compliance.
        let density = mean_density(&world, length, depth);
        let period = flexural_period(config.span, depth, world.material().bond.emod, density)
            * notch_compliance_ratio(config.span, depth, config.notch_depth).sqrt();
        Ok(BendRun {
            config: *config,
            reference: world.particles().pos().to_vec(),
            world,
            size: (length, depth),
            notch,
            notch_bonds_cut: bonds_cut,
            walls: (left, right, pin),
            steps: 0,
            samples: Vec::new(),
            peak: 0.0,
            stopped: None,
            phase: AdaptivePhase::default(),
            flexural_period: period,
            settling: None,
        })
    }

    /// Steps of the speed ramp: `config.ramp_steps`, or more if the beam's flexural period
    /// takes more steps at the current time step (known from the first step on).
    pub fn ramp_steps(&self) -> u64 {
        let dt = self.world.clock().dt;
        if dt > 0.0 && self.flexural_period > 0.0 {
            self.config.ramp_steps.max((self.flexural_period / dt).ceil() as u64)
        } else {
            self.config.ramp_steps
        }
    }

    /// True once the run has stopped.
    pub fn is_done(&self) -> bool {
        self.stopped.is_some()
    }

    /// Advances one step (a no-op once done), sampling and applying the stop rules.
    pub fn step(&mut self, stepper: &mut Stepper) -> Result<Tick> {
        let ramp_steps = self.ramp_steps();
        let config = &self.config;
        if self.stopped.is_some() {
            return Ok(Tick { done: true, ..Tick::default() });
        }
        if self.steps >= config.max_steps {
            self.stopped = Some(false);
            return Ok(Tick { done: true, ..Tick::default() });
        }
        let (left, right, pin) = self.walls;
        let step = self.steps;
        let speed = match self.settling {
            Some(Settling { resumed: None, .. }) => 0.0,
            Some(Settling { resumed: Some(r), .. }) => {
                config.pin_speed * ((step.saturating_sub(r) + 1) as f64 / ramp_steps.max(1) as f64).min(1.0)
            }
            None => config.pin_speed * self.phase.speed_factor(&config.adaptive, step, ramp_steps),
        };
        self.world.set_wall_velocity(pin, DVec2::new(0.0, -speed))?;
        match self.settling.as_mut() {
            Some(Settling { resumed: None, fire, .. }) => stepper.step_fire(&mut self.world, fire)?,
            _ => stepper.step(&mut self.world)?,
        }
        self.steps += 1;
        if self.phase.first_break_step.is_none() && self.world.broken_counts() != (0, 0) {
            let load = self.world.walls()[pin].force.y;
            if let Some(back) = self.phase.first_break(&config.adaptive, self.steps, load) {
                self.peak =
                    back.restore(&mut self.world, &mut self.steps, &mut self.samples, equilibrium_load);
                self.settling = Some(Settling { from: self.steps, resumed: None, fire: Fire::default() });
                return Ok(Tick::default());
            }
        }
        let mut tick = Tick::default();
        if self.steps % config.sample_every == 0 {
            let w = self.world.walls();
            let s = BendSample {
                step: self.steps,
                deflection: -w[pin].displacement.y,
                load: w[pin].force.y,
                reaction: -(w[left].force.y + w[right].force.y),
                cracks: self.world.broken_counts(),
            };
            self.samples.push(s);
            self.phase.after_sample(&config.adaptive, &self.world, self.steps, self.samples.len(), s.load);
            tick.sampled = true;
            if let Some(hold) = self.settling.as_mut().filter(|h| h.resumed.is_none()) {
                let window = (ramp_steps / config.sample_every).max(2) as usize;
                let held: Vec<&BendSample> =
                    self.samples.iter().rev().take_while(|x| x.step > hold.from).take(window).collect();
                let at_rest = held.len() == window
                    && held.iter().all(|x| (x.reaction - x.load).abs() <= SETTLE_TOLERANCE * x.load.abs());
                if at_rest || self.steps - hold.from >= SETTLE_CAP_PERIODS * ramp_steps {
                    hold.resumed = Some(self.steps);
                }
            }
            let candidate = equilibrium_load(&s);
            tick.new_peak = candidate > self.peak;
            self.peak = self.peak.max(candidate);
            // A whole flexural period from the window's first sample to its last.
            let window = (ramp_steps.div_ceil(config.sample_every) + 1) as usize;
            if post_peak_drop(&self.samples, self.peak, config.post_peak_fraction, window) {
                self.stopped = Some(true);
                tick.post_peak = true;
            } else if s.deflection > config.deflection_cap * self.size.1 {
                if self.peak == 0.0 {
                    // Loaded to the cap without a single sample in equilibrium: no strength
                    // can be read, and 0 would be a silently wrong one.
                    let worst = self
                        .samples
                        .iter()
                        .filter(|s| s.load > 0.0)
                        .map(|s| (s.reaction - s.load).abs() / s.load)
                        .fold(f64::NAN, f64::min);
                    let mut advice = format!("lower pin_speed ({} m/s)", config.pin_speed);
                    if config.adaptive.elastic_factor > 1.0 {
                        advice +=
                            &format!(" or adaptive.elastic_factor ({})", config.adaptive.elastic_factor);
                    }
                    advice += &format!(", or lengthen ramp_steps ({})", config.ramp_steps);
                    return Err(LabError::NotQuasiStatic(format!(
                        "the pin reached the deflection cap after {} steps and no sample had the \
                         support reactions within {:.0} % of the pin load (closest: {:.0} %), so \
                         there is no static peak to read a strength from; {advice}",
                        self.steps,
                        100.0 * EQUILIBRIUM_TOLERANCE,
                        100.0 * worst
                    )));
                }
                self.stopped = Some(false);
            }
        }
        if self.stopped.is_none() && self.steps >= config.max_steps {
            self.stopped = Some(false);
        }
        tick.done = self.stopped.is_some();
        Ok(tick)
    }

    /// The result, with `seconds` of wall-clock time.
    pub fn finish(self, seconds: f64) -> BendResult {
        let config = self.config;
        let t = self.world.config().thickness;
        let (length, depth) = self.size;
        let peak = self.peak;
        let fracture_toughness = self.notch.map(|(a, _, _)| senb_toughness(peak, config.span, t, depth, a));
        BendResult {
            config,
            particles: self.world.particles().len(),
            size: (length, depth),
            notch: self.notch,
            notch_bonds_cut: self.notch_bonds_cut,
            peak_load: peak,
            bending_strength: bending_strength(peak, config.span, t, depth),
            fracture_toughness,
            steps: self.steps,
            discarded_steps: self.phase.discarded_steps,
            settle_steps: self.settling.map_or(0, |s| s.resumed.unwrap_or(self.steps) - s.from),
            seconds,
            post_peak_stop: self.stopped == Some(true),
            samples: self.samples,
            cracks: self.world.cracks().to_vec(),
        }
    }
}

impl LabRun for BendRun {
    const KIND: &'static str = "bend";
    fn world(&self) -> &World {
        &self.world
    }
    fn reference(&self) -> &[DVec2] {
        &self.reference
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn is_done(&self) -> bool {
        BendRun::is_done(self)
    }
    fn step(&mut self, stepper: &mut Stepper) -> Result<Tick> {
        BendRun::step(self, stepper)
    }
}

/// Which face of the beam a horizontal segment is seated on.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Face {
    /// Below the beam (a support): the segment touches from underneath.
    Lower,
    /// Above the beam (the pin).
    Upper,
}

/// Height of a horizontal segment spanning `[x0, x1]` that touches the disks from below
/// (`Face::Lower`) or above without overlapping any: a disk with its centre over the segment
/// touches at `y -+ r`, one whose centre lies `dx < r` beyond an end touches that end at
/// `y -+ sqrt(r^2 - dx^2)`. Disks further away cannot touch it.
fn seat(pos: &[DVec2], radius: &[f64], x0: f64, x1: f64, face: Face) -> f64 {
    let mut best = match face {
        Face::Lower => f64::INFINITY,
        Face::Upper => f64::NEG_INFINITY,
    };
    for (c, &r) in pos.iter().zip(radius) {
        let dx = if c.x < x0 {
            x0 - c.x
        } else if c.x > x1 {
            c.x - x1
        } else {
            0.0
        };
        if dx >= r {
            continue;
        }
        let reach = (r * r - dx * dx).sqrt();
        best = match face {
            Face::Lower => best.min(c.y - reach),
            Face::Upper => best.max(c.y + reach),
        };
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(step: u64, load: f64, reaction: f64, cracks: u64) -> BendSample {
        BendSample { step, deflection: 0.0, load, reaction, cracks: (cracks, 0) }
    }

    #[test]
    fn the_post_peak_stop_reads_equilibrium_or_a_drop_sustained_over_the_window() {
        let (peak, f, window) = (100.0, 0.8, 4);
        // Below 80 % in equilibrium, after a break: stop.
        assert!(post_peak_drop(&[sample(1, 70.0, 71.0, 3)], peak, f, window));
        // The same before any break (a rewind's hold), or with no peak yet: no stop.
        assert!(!post_peak_drop(&[sample(1, 70.0, 71.0, 0)], peak, f, window));
        assert!(!post_peak_drop(&[sample(1, 70.0, 71.0, 3)], 0.0, f, window));
        // A swing: low pin loads out of equilibrium, but one sample of the window above the
        // threshold: no stop. All of the window below it: stop.
        let swing: Vec<BendSample> = [95.0, 60.0, 20.0, 60.0, 30.0]
            .iter()
            .enumerate()
            .map(|(k, &l)| sample(k as u64, l, 90.0, 5))
            .collect();
        assert!(!post_peak_drop(&swing[..4], peak, f, window));
        assert!(post_peak_drop(&swing, peak, f, window));
        // Fewer samples than the window: no stop on the sustained rule.
        assert!(!post_peak_drop(&swing[1..4], peak, f, window));
        // A sustained drop whose first sample has no break yet does not count.
        let mut fresh = swing.clone();
        fresh[1].cracks = (0, 0);
        assert!(!post_peak_drop(&fresh, peak, f, window));
    }

    #[test]
    fn astm_geometry_factor_at_half_depth_is_2_66() {
        // Hand value: x = 0.5: 1.99 - 0.25 (2.15 - 1.965 + 0.675) = 1.775;
        // 3 sqrt(0.5) 1.775 / (2 * 2 * 0.5^1.5) = 3.7654 / 1.4142 = 2.6625.
        assert!((senb_geometry_factor(0.5) - 2.6625).abs() < 1e-4);
    }

    #[test]
    fn notch_compliance_ratio_matches_its_limits_and_a_fine_simpson_sum() {
        let (span, depth) = (3e-3, 0.75e-3);
        assert_eq!(notch_compliance_ratio(span, depth, 0.0), 1.0);
        // Shallow notch, by hand from the series of f: f(x)^2 = 8.91 x (1 - 3.161 x + ...)
        // ((3 * 1.99 / 2)^2 = 8.91; -3.161 = 2 (-2.15 / 1.99 - 2 + 1.5)), so at S/W = 4
        // C / C0 - 1 = 2 * 8.91 (alpha^2 / 2 - 3.161 alpha^3 / 3) + O(alpha^4).
        let alpha: f64 = 0.01;
        let shallow = notch_compliance_ratio(span, depth, alpha * depth) - 1.0;
        let series = 2.0 * (1.5 * 1.99f64).powi(2) * (alpha.powi(2) / 2.0 - 3.161 * alpha.powi(3) / 3.0);
        assert!((shallow / series - 1.0).abs() < 2e-3, "{shallow} against {series}");
        // Half depth against Simpson's rule on 20,000 intervals (not the midpoint rule of the
        // function): 3.3174.
        let n = 20_000;
        let h = 0.5 / n as f64;
        let g = |x: f64| senb_geometry_factor(x).powi(2);
        let simpson: f64 = (0..n)
            .map(|k| {
                let x = k as f64 * h;
                h / 6.0 * (g(x) + 4.0 * g(x + 0.5 * h) + g(x + h))
            })
            .sum();
        let ratio = notch_compliance_ratio(span, depth, 0.5 * depth);
        assert!((ratio - (1.0 + 2.0 * simpson)).abs() < 1e-4, "{ratio} against {}", 1.0 + 2.0 * simpson);
        assert!((ratio - 3.3174).abs() < 1e-3, "{ratio}");
    }

    #[test]
    fn bending_and_toughness_formulas_match_hand_values() {
        // P = 320 N (per m), S = 3 mm, B = 1 m, W = 0.75 mm:
        // sigma_f = 3 * 320 * 3e-3 / (2 * 5.625e-7) = 2.56e6 Pa.
        assert!((bending_strength(320.0, 3e-3, 1.0, 0.75e-3) / 2.56e6 - 1.0).abs() < 1e-12);
        // K = 100 * 3e-3 / (0.75e-3)^1.5 * f(0.5) = 0.3 / 2.0540e-5 * 2.6625 = 3.8887e4.
        let k = senb_toughness(100.0, 3e-3, 1.0, 0.75e-3, 0.375e-3);
        assert!((k / 3.8887e4 - 1.0).abs() < 1e-3, "{k}");
    }

    #[test]
    fn only_samples_in_equilibrium_are_peak_candidates() {
        let sample = |load: f64, reaction: f64| BendSample {
            step: 1,
            deflection: 0.0,
            load,
            reaction,
            cracks: (0, 0),
        };
        // The F = 1 transient that was read as the peak: 9,645 N/m on the supports under 12,556.
        assert_eq!(equilibrium_load(&sample(12_556.0, 9_645.0)), 0.0);
        assert_eq!(equilibrium_load(&sample(11_913.0, 11_020.0)), 11_913.0);
        // An impact (no reaction) and a rebound (supports above the pin) are refused alike.
        assert_eq!(equilibrium_load(&sample(5_000.0, 0.0)), 0.0);
        assert_eq!(equilibrium_load(&sample(5_000.0, 5_600.0)), 0.0);
        assert_eq!(equilibrium_load(&sample(5_000.0, 5_400.0)), 5_000.0);
        assert_eq!(equilibrium_load(&sample(0.0, 0.0)), 0.0);
    }
}
