//! Direct tension: a bar pulled apart by clamped end layers (grips). The particles whose
//! centres lie within the grip depth of the top and bottom move rigidly at the pulling
//! speed; the load is what the rest of the specimen pulls back on them. The tensile
//! strength is the peak load over the cross-section, the modulus the slope of the curve
//! between 10 % and 50 % of the peak, strains over the gauge length between the grips.

use crate::error::{check, LabError, Result};
use crate::fit::slope;
use crate::lab_run::{LabRun, Tick};
use crate::specimen::{extent, mean_density};
use crate::ucs::axial_period;
use dem_core::{BreakEvent, DVec2, DampingParams, Fixity, Stepper, World};
use dem_pack::Assembly;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Settings of a direct tension test (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TensionConfig {
    /// Speed of each grip (m/s), pulling outwards.
    pub grip_speed: f64,
    /// Grip depth as a share of the specimen's height, at each end.
    pub grip_fraction: f64,
    /// Steps of the speed ramp (stretched to one axial period if that is longer).
    pub ramp_steps: u64,
    /// Steps between samples.
    pub sample_every: u64,
    /// Damping of the particles.
    pub damping: DampingParams,
    /// Stop once the stress after the peak falls below this fraction of it.
    pub drop_fraction: f64,
    /// Stop at this strain regardless.
    pub strain_cap: f64,
    /// Hard cap on the number of steps.
    pub max_steps: u64,
}

impl Default for TensionConfig {
    fn default() -> Self {
        TensionConfig {
            grip_speed: 0.05,
            grip_fraction: 0.1,
            ramp_steps: 1000,
            sample_every: 100,
            damping: DampingParams::QUASI_STATIC,
            drop_fraction: 0.5,
            strain_cap: 0.01,
            max_steps: 5_000_000,
        }
    }
}

impl TensionConfig {
    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        check("grip_speed", self.grip_speed, self.grip_speed > 0.0, "> 0 m/s")?;
        check(
            "grip_fraction",
            self.grip_fraction,
            self.grip_fraction > 0.0 && self.grip_fraction < 0.4,
            "in (0, 0.4)",
        )?;
        check("sample_every", self.sample_every as f64, self.sample_every >= 1, ">= 1")?;
        check(
            "drop_fraction",
            self.drop_fraction,
            self.drop_fraction > 0.0 && self.drop_fraction < 1.0,
            "in (0, 1)",
        )?;
        check("strain_cap", self.strain_cap, self.strain_cap > 0.0 && self.strain_cap < 0.5, "in (0, 0.5)")?;
        check("max_steps", self.max_steps as f64, self.max_steps >= 1, ">= 1")?;
        self.damping.validate()?;
        Ok(())
    }
}

/// One sample of a tension test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TensionSample {
    /// Step counter.
    pub step: u64,
    /// Strain over the gauge length (tension positive).
    pub strain: f64,
    /// Tensile stress, the mean of the two grips' loads over the cross-section (Pa).
    pub stress: f64,
    /// Broken bonds so far, tensile and shear.
    pub cracks: (u64, u64),
}

/// Why a tension test stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TensionStop {
    /// The stress fell below the drop fraction of its peak.
    Drop,
    /// The strain cap was reached.
    StrainCap,
    /// The step cap was reached.
    StepCap,
}

/// The result of a direct tension test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TensionResult {
    /// The settings.
    pub config: TensionConfig,
    /// Width (m) and gauge length between the grips (m).
    pub size: (f64, f64),
    /// Particles, grip particles and intact bonds at the start.
    pub initial: (usize, usize, usize),
    /// The curve.
    pub samples: Vec<TensionSample>,
    /// Tensile strength, the peak stress (Pa).
    pub tensile_strength: f64,
    /// Young's modulus in tension, fitted between 10 % and 50 % of the peak (Pa).
    pub youngs_modulus: Option<f64>,
    /// Every microcrack, in the order they formed.
    pub cracks: Vec<BreakEvent>,
    /// Why it stopped.
    pub stop: TensionStop,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// A tension test in progress (serialisable, see [`LabRun`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TensionRun {
    /// The settings.
    pub config: TensionConfig,
    /// The bar.
    pub world: World,
    /// Particle positions at the start (m).
    pub reference: Vec<DVec2>,
    /// Bottom and top grip particles.
    pub grips: (Vec<usize>, Vec<usize>),
    /// Width and gauge length (m).
    pub size: (f64, f64),
    /// Intact bonds at the start.
    pub bonds: usize,
    /// Steps taken.
    pub steps: u64,
    /// Samples so far.
    pub samples: Vec<TensionSample>,
    /// Peak stress so far (Pa).
    pub peak: f64,
    /// Why it stopped, once it has.
    pub stop: Option<TensionStop>,
    /// Steps of the ramp (0 until the first step).
    pub ramp: u64,
    /// Period of the bar's first axial mode (s).
    pub period: f64,
}

impl TensionRun {
    /// Prepares the test on a copy of `assembly`'s world: grips clamped, at rest.
    pub fn new(assembly: &Assembly, config: &TensionConfig) -> Result<TensionRun> {
        config.validate()?;
        let mut world = crate::specimen::test_world(&assembly.world, config.damping, "the specimen")?;
        let (lo, hi) = extent(&world);
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let depth = config.grip_fraction * h;
        let pos = world.particles().pos().to_vec();
        let bottom: Vec<usize> = (0..pos.len()).filter(|&k| pos[k].y < lo.y + depth).collect();
        let top: Vec<usize> = (0..pos.len()).filter(|&k| pos[k].y > hi.y - depth).collect();
        if bottom.is_empty() || top.is_empty() {
            return Err(LabError::Specimen("no particles in a grip".into()));
        }
        for &k in bottom.iter().chain(&top) {
            world.set_fixity(k, Fixity::ALL)?;
            world.set_velocity(k, DVec2::ZERO)?;
            world.set_omega(k, 0.0)?;
        }
        let gauge = h - 2.0 * depth;
        let period = axial_period(h, world.material().bond.emod, mean_density(&world, w, h));
        Ok(TensionRun {
            config: *config,
            reference: pos,
            bonds: world.intact_bonds(),
            world,
            grips: (bottom, top),
            size: (w, gauge),
            steps: 0,
            samples: Vec::new(),
            peak: 0.0,
            stop: None,
            ramp: 0,
            period,
        })
    }

    /// Advances one step (a no-op once done).
    pub fn step(&mut self, stepper: &mut Stepper) -> Result<Tick> {
        if self.stop.is_some() {
            return Ok(Tick { done: true, ..Tick::default() });
        }
        let c = self.config;
        let dt = self.world.clock().dt;
        if self.ramp == 0 && dt > 0.0 {
            self.ramp = c.ramp_steps.max((self.period / dt).ceil() as u64).max(1);
        }
        let v = c.grip_speed * ((self.steps + 1) as f64 / self.ramp.max(1) as f64).min(1.0);
        let (bottom, top) = &self.grips;
        for &k in bottom {
            self.world.set_velocity(k, DVec2::new(0.0, -v))?;
        }
        for &k in top {
            self.world.set_velocity(k, DVec2::new(0.0, v))?;
        }
        stepper.step(&mut self.world)?;
        self.steps += 1;
        let mut tick = Tick::default();
        if self.steps % c.sample_every == 0 {
            let p = self.world.particles();
            let (pos, force) = (p.pos(), p.force());
            let sum_y = |set: &[usize]| set.iter().map(|&k| force[k].y).sum::<f64>();
            let mean_y =
                |set: &[usize], at: &[DVec2]| set.iter().map(|&k| at[k].y).sum::<f64>() / set.len() as f64;
            let (w, gauge) = self.size;
            let t = self.world.config().thickness;
            // The specimen pulls the top grip down and the bottom grip up.
            let load = 0.5 * (sum_y(bottom) - sum_y(top));
            let opening = (mean_y(top, pos) - mean_y(bottom, pos))
                - (mean_y(top, &self.reference) - mean_y(bottom, &self.reference));
            let s = TensionSample {
                step: self.steps,
                strain: opening / gauge,
                stress: load / (w * t),
                cracks: self.world.broken_counts(),
            };
            self.samples.push(s);
            tick.sampled = true;
            tick.new_peak = s.stress > self.peak;
            self.peak = self.peak.max(s.stress);
            if self.peak > 0.0 && s.stress < c.drop_fraction * self.peak && s.cracks.0 + s.cracks.1 > 0 {
                self.stop = Some(TensionStop::Drop);
                tick.post_peak = true;
            } else if s.strain >= c.strain_cap {
                self.stop = Some(TensionStop::StrainCap);
            }
        }
        if self.stop.is_none() && self.steps >= c.max_steps {
            self.stop = Some(TensionStop::StepCap);
        }
        tick.done = self.stop.is_some();
        Ok(tick)
    }

    /// The result (with `seconds` of wall-clock time) and the final world.
    pub fn finish(self, seconds: f64) -> (TensionResult, World) {
        let peak_at = self.samples.iter().position(|s| s.stress == self.peak).unwrap_or(0);
        let window: Vec<&TensionSample> = self.samples[..=peak_at.min(self.samples.len().saturating_sub(1))]
            .iter()
            .filter(|s| s.stress >= 0.1 * self.peak && s.stress <= 0.5 * self.peak)
            .collect();
        let (x, y): (Vec<f64>, Vec<f64>) = window.iter().map(|s| (s.strain, s.stress)).unzip();
        let result = TensionResult {
            config: self.config,
            size: self.size,
            initial: (self.world.particles().len(), self.grips.0.len() + self.grips.1.len(), self.bonds),
            tensile_strength: self.peak,
            youngs_modulus: slope(&x, &y),
            cracks: self.world.cracks().to_vec(),
            samples: self.samples,
            stop: self.stop.unwrap_or(TensionStop::StepCap),
            steps: self.steps,
            seconds,
        };
        (result, self.world)
    }
}

impl LabRun for TensionRun {
    const KIND: &'static str = "tension";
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
        self.stop.is_some()
    }
    fn step(&mut self, stepper: &mut Stepper) -> Result<Tick> {
        TensionRun::step(self, stepper)
    }
}

/// Runs a direct tension test on a copy of `assembly`; also returns the final world.
pub fn run_tension(assembly: &Assembly, config: &TensionConfig) -> Result<(TensionResult, World)> {
    let start = Instant::now();
    let mut run = TensionRun::new(assembly, config)?;
    let mut stepper = Stepper::new();
    while !run.is_done() {
        run.step(&mut stepper)?;
    }
    Ok(run.finish(start.elapsed().as_secs_f64()))
}
