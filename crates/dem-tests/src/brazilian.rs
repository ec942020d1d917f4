//! The Brazilian test (diametral compression of a disk between two flat platens) and its
//! indirect tensile strength `sigma_t = 2 P / (pi D t)` (Hondros 1959; ISRM 1978, the
//! suggested method for the tensile strength of rock), with `P` the peak platen force, `D`
//! the diameter and `t` the thickness. The run stops at the first major drop of the load.
//! [`static_centre_stress`] solves the intact disk's elastic response statically, for the
//! analytic check of the stress at its centre.

use crate::error::{check, LabError, Result};
use crate::lab_run::{LabRun, Tick};
use crate::specimen::mean_density;
use crate::ucs::axial_period;
use dem_core::{BreakEvent, DVec2, DampingParams, Fixity, Rect, Stepper, Wall, World};
use dem_pack::Assembly;
use dem_static::{ContactMode, FloatingPolicy, Load, StaticOptions, StaticRun};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Fewest mean particle diameters across a disk.
pub const MIN_DIAMETERS_ACROSS: f64 = 10.0;

/// Settings of a Brazilian test (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrazilianConfig {
    /// Speed of each platen (m/s).
    pub platen_speed: f64,
    /// Steps of the linear speed ramp (stretched to one period of the disk's first
    /// diametral mode if that is longer, as the UCS test does).
    pub ramp_steps: u64,
    /// Steps between samples.
    pub sample_every: u64,
    /// Friction coefficient of the platen contacts.
    pub platen_friction: f64,
    /// Damping of the particles.
    pub damping: DampingParams,
    /// The run stops once the load after the peak falls below this fraction of the peak
    /// with a microcrack near the centre (the first major drop: the split through the
    /// centre; earlier drops from bonds crushed at a platen do not count).
    pub drop_fraction: f64,
    /// The run stops at this platen closure over the diameter regardless.
    pub closure_cap: f64,
    /// Hard cap on the number of steps.
    pub max_steps: u64,
}

impl Default for BrazilianConfig {
    fn default() -> Self {
        BrazilianConfig {
            platen_speed: 0.05,
            ramp_steps: 1000,
            sample_every: 100,
            platen_friction: 0.0,
            damping: DampingParams::QUASI_STATIC,
            drop_fraction: 0.5,
            closure_cap: 0.02,
            max_steps: 5_000_000,
        }
    }
}

impl BrazilianConfig {
    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        check("platen_speed", self.platen_speed, self.platen_speed > 0.0, "> 0 m/s")?;
        check("platen_friction", self.platen_friction, self.platen_friction >= 0.0, ">= 0")?;
        check("sample_every", self.sample_every as f64, self.sample_every >= 1, ">= 1")?;
        check(
            "drop_fraction",
            self.drop_fraction,
            self.drop_fraction > 0.0 && self.drop_fraction < 1.0,
            "in (0, 1)",
        )?;
        check(
            "closure_cap",
            self.closure_cap,
            self.closure_cap > 0.0 && self.closure_cap < 0.5,
            "in (0, 0.5)",
        )?;
        check("max_steps", self.max_steps as f64, self.max_steps >= 1, ">= 1")?;
        self.damping.validate()?;
        Ok(())
    }
}

/// A disk of diameter `diameter` (m) cut from the middle of `assembly`: the particles that
/// lie wholly inside the circle stay, with their bonds. The specimen must be at least as
/// wide and high as the disk, and the disk at least [`MIN_DIAMETERS_ACROSS`] mean particle
/// diameters across.
pub fn disk(assembly: &Assembly, diameter: f64) -> Result<Assembly> {
    let s = assembly.specimen;
    check("diameter", diameter, diameter > 0.0, "> 0 m")?;
    if diameter > s.width().min(s.height()) * (1.0 + 1e-12) {
        return Err(LabError::InvalidParameter {
            field: "diameter",
            value: diameter,
            allowed: "at most the packed specimen's width and height",
        });
    }
    let p = assembly.world.particles();
    let mean_r = p.radius().iter().sum::<f64>() / p.len().max(1) as f64;
    if diameter < MIN_DIAMETERS_ACROSS * 2.0 * mean_r {
        return Err(LabError::InvalidParameter {
            field: "diameter",
            value: diameter,
            allowed: "at least ten mean particle diameters",
        });
    }
    let centre = 0.5 * (s.min + s.max);
    let outside: Vec<bool> =
        p.pos().iter().zip(p.radius()).map(|(x, r)| (*x - centre).length() + r > 0.5 * diameter).collect();
    let mut out = assembly.clone();
    out.world.remove_particles(&outside)?;
    out.specimen = Rect::new(centre - DVec2::splat(0.5 * diameter), centre + DVec2::splat(0.5 * diameter));
    Ok(out)
}

/// One sample of a Brazilian test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BrazilianSample {
    /// Step counter.
    pub step: u64,
    /// Platen closure (m): the initial gap less the current one.
    pub closure: f64,
    /// Platen force, the mean of the two (N, compression positive).
    pub load: f64,
    /// The indirect tensile stress of this load, `2 P / (pi D t)` (Pa).
    pub tensile_stress: f64,
    /// Broken bonds so far, tensile and shear.
    pub cracks: (u64, u64),
}

/// Why a Brazilian test stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BrazilianStop {
    /// The load fell below the drop fraction of its peak.
    Drop,
    /// The closure cap was reached.
    ClosureCap,
    /// The step cap was reached.
    StepCap,
}

/// The result of a Brazilian test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BrazilianResult {
    /// The settings.
    pub config: BrazilianConfig,
    /// Disk diameter (m), the platen gap at the start.
    pub diameter: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Particles and intact bonds at the start.
    pub initial: (usize, usize),
    /// The recorded curve.
    pub samples: Vec<BrazilianSample>,
    /// Peak platen force (N).
    pub peak_load: f64,
    /// Indirect tensile strength `2 P_max / (pi D t)` (Pa).
    pub tensile_strength: f64,
    /// Every microcrack, in the order they formed.
    pub cracks: Vec<BreakEvent>,
    /// Share of the microcracks within a tenth of the diameter of the loading line.
    pub loading_line_share: f64,
    /// Whether a microcrack lies within a tenth of the diameter of the centre.
    pub centre_cracked: bool,
    /// Why it stopped.
    pub stop: BrazilianStop,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

impl BrazilianResult {
    /// Whether the disk split along its loading line through the centre, as a valid
    /// Brazilian test does: most microcracks within a tenth of the diameter of the loading
    /// line and some at the centre.
    pub fn split_through_centre(&self) -> bool {
        self.centre_cracked && self.loading_line_share > 0.5
    }
}

/// A Brazilian test in progress (serialisable, see [`LabRun`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BrazilianRun {
    /// The settings.
    pub config: BrazilianConfig,
    /// The disk between its platens.
    pub world: World,
    /// Particle positions at the start (m).
    pub reference: Vec<DVec2>,
    /// Centre (m) and diameter (m) of the disk.
    pub disk: (DVec2, f64),
    /// Platen gap at the start (m): the disk's height.
    pub initial_gap: f64,
    /// Particles and intact bonds at the start.
    pub initial: (usize, usize),
    /// Bottom and top platen walls.
    pub platens: (usize, usize),
    /// Steps taken.
    pub steps: u64,
    /// Samples so far.
    pub samples: Vec<BrazilianSample>,
    /// Peak load so far (N).
    pub peak: f64,
    /// Why it stopped, once it has.
    pub stop: Option<BrazilianStop>,
    /// Steps of the speed ramp (the longer of `ramp_steps` and one diametral period; 0
    /// until the first step).
    pub ramp: u64,
    /// Period of the disk's first diametral mode (s), estimated as a bar's.
    pub period: f64,
}

impl BrazilianRun {
    /// Prepares the test on a copy of `disk`'s world (a disk from [`disk`]): platens touching
    /// its top and bottom.
    pub fn new(disk: &Assembly, config: &BrazilianConfig) -> Result<BrazilianRun> {
        config.validate()?;
        let mut world = crate::specimen::test_world(&disk.world, config.damping, "the disk")?;
        let (lo, hi) = crate::specimen::extent(&world);
        let (centre, d) = (0.5 * (lo + hi), (hi.y - lo.y).max(hi.x - lo.x));
        // Platens a diameter to each side of the centre.
        let bottom = Wall::segment(DVec2::new(centre.x - d, lo.y), DVec2::new(centre.x + d, lo.y))?
            .with_friction(config.platen_friction)?;
        let top = Wall::segment(DVec2::new(centre.x + d, hi.y), DVec2::new(centre.x - d, hi.y))?
            .with_friction(config.platen_friction)?;
        let platens = (world.add_wall(bottom)?, world.add_wall(top)?);
        let area = std::f64::consts::PI * 0.25 * d * d;
        let period = axial_period(d, world.material().bond.emod, mean_density(&world, area / d, d));
        Ok(BrazilianRun {
            config: *config,
            reference: world.particles().pos().to_vec(),
            initial: (world.particles().len(), world.intact_bonds()),
            disk: (centre, d),
            initial_gap: hi.y - lo.y,
            world,
            platens,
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
        let ramp = self.ramp.max(1);
        let v = c.platen_speed * ((self.steps + 1) as f64 / ramp as f64).min(1.0);
        let (ib, it) = self.platens;
        self.world.set_wall_velocity(ib, DVec2::new(0.0, v))?;
        self.world.set_wall_velocity(it, DVec2::new(0.0, -v))?;
        stepper.step(&mut self.world)?;
        self.steps += 1;
        let mut tick = Tick::default();
        if self.steps % c.sample_every == 0 {
            let walls = self.world.walls();
            let load = 0.5 * (walls[it].force.y - walls[ib].force.y);
            let closure = self.initial_gap - (walls[it].p0.y - walls[ib].p0.y);
            let t = self.world.config().thickness;
            let s = BrazilianSample {
                step: self.steps,
                closure,
                load,
                tensile_stress: hondros(load, self.disk.1, t),
                cracks: self.world.broken_counts(),
            };
            self.samples.push(s);
            tick.sampled = true;
            tick.new_peak = load > self.peak;
            self.peak = self.peak.max(load);
            let (centre, d) = self.disk;
            let split = self.world.cracks().iter().any(|k| (k.midpoint - centre).length() < 0.1 * d);
            if self.peak > 0.0 && load < c.drop_fraction * self.peak && split {
                self.stop = Some(BrazilianStop::Drop);
                tick.post_peak = true;
            } else if closure >= c.closure_cap * self.disk.1 {
                self.stop = Some(BrazilianStop::ClosureCap);
            }
        }
        if self.stop.is_none() && self.steps >= c.max_steps {
            self.stop = Some(BrazilianStop::StepCap);
        }
        tick.done = self.stop.is_some();
        Ok(tick)
    }

    /// The result (with `seconds` of wall-clock time) and the final world.
    pub fn finish(self, seconds: f64) -> (BrazilianResult, World) {
        let (centre, d) = self.disk;
        let cracks = self.world.cracks().to_vec();
        let near_line = cracks.iter().filter(|c| (c.midpoint.x - centre.x).abs() < 0.1 * d).count();
        let result = BrazilianResult {
            config: self.config,
            diameter: d,
            thickness: self.world.config().thickness,
            initial: self.initial,
            peak_load: self.peak,
            tensile_strength: hondros(self.peak, d, self.world.config().thickness),
            loading_line_share: if cracks.is_empty() { 0.0 } else { near_line as f64 / cracks.len() as f64 },
            centre_cracked: cracks.iter().any(|c| (c.midpoint - centre).length() < 0.1 * d),
            cracks,
            samples: self.samples,
            stop: self.stop.unwrap_or(BrazilianStop::StepCap),
            steps: self.steps,
            seconds,
        };
        (result, self.world)
    }
}

impl LabRun for BrazilianRun {
    const KIND: &'static str = "brazilian";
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
        BrazilianRun::step(self, stepper)
    }
}

/// Runs a Brazilian test on `disk` (see [`disk`]); also returns the final world.
pub fn run_brazilian(disk: &Assembly, config: &BrazilianConfig) -> Result<(BrazilianResult, World)> {
    let start = Instant::now();
    let mut run = BrazilianRun::new(disk, config)?;
    let mut stepper = Stepper::new();
    while !run.is_done() {
        run.step(&mut stepper)?;
    }
    Ok(run.finish(start.elapsed().as_secs_f64()))
}

/// The Hondros / Hertz tensile stress at the centre of a disk of diameter `d` and thickness
/// `t` under the diametral line load `p` (N): `2 p / (pi d t)`.
pub fn hondros(p: f64, d: f64, t: f64) -> f64 {
    2.0 * p / (std::f64::consts::PI * d * t)
}

/// The stresses (Pa, tension positive) of Hondros' solution for a disk of diameter `d` and
/// thickness `t` under two opposite point loads `p` (N) at the ends of its vertical
/// diameter, at `(x, y)` from the centre: the superposition of two Flamant solutions and
/// an isotropic tension `2 p / (pi d t)` (Frocht, *Photoelasticity* vol. 2, 1948; Jaeger,
/// Cook & Zimmerman, *Fundamentals of Rock Mechanics*, 2007, section 10.5). Returns
/// `(sigma_xx, sigma_yy, sigma_xy)`.
pub fn hondros_field(p: f64, d: f64, t: f64, x: f64, y: f64) -> (f64, f64, f64) {
    let r = 0.5 * d;
    let (a, b) = (r - y, r + y);
    let (r1, r2) = ((x * x + a * a).powi(2), (x * x + b * b).powi(2));
    let k = 2.0 * p / (std::f64::consts::PI * t);
    (
        -k * (x * x * a / r1 + x * x * b / r2 - 1.0 / d),
        -k * (a.powi(3) / r1 + b.powi(3) / r2 - 1.0 / d),
        k * (x * a * a / r1 - x * b * b / r2),
    )
}

/// [`hondros_field`]'s `sigma_xx` and `sigma_yy` averaged over a central square of side
/// `side` (midpoint rule on a 100 x 100 grid).
pub fn hondros_square_average(p: f64, d: f64, t: f64, side: f64) -> (f64, f64) {
    const N: usize = 100;
    let (mut sxx, mut syy) = (0.0, 0.0);
    for i in 0..N {
        for j in 0..N {
            let x = side * ((i as f64 + 0.5) / N as f64 - 0.5);
            let y = side * ((j as f64 + 0.5) / N as f64 - 0.5);
            let (a, b, _) = hondros_field(p, d, t, x, y);
            sxx += a;
            syy += b;
        }
    }
    let n = (N * N) as f64;
    (sxx / n, syy / n)
}

/// The static elastic response of an intact disk under a diametral point load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticCentreStress {
    /// The diametral load (N).
    pub load: f64,
    /// Increment of the horizontal stress averaged over the central square (Pa, tension
    /// positive).
    pub sigma_xx: f64,
    /// Increment of the vertical stress there (Pa, tension positive).
    pub sigma_yy: f64,
    /// The Hondros value `2 P / (pi D t)` of the load at the centre (Pa), with `D` the
    /// distance between the two loaded particles' centres.
    pub hondros: f64,
    /// Hondros' `sigma_xx` and `sigma_yy` averaged over the same square (Pa).
    pub hondros_average: (f64, f64),
    /// Side of the central square (m).
    pub region: f64,
    /// Bonds and contacts whose contact point lies in the square.
    pub interactions: usize,
    /// Force on the particle held at the centre (N): small for a balanced load.
    pub hold_force: f64,
}

/// Solves the linear elastic response of `disk` (intact, contacts in their initial states:
/// [`ContactMode::InitialTangent`]) to two opposite forces `load` (N) on its top and bottom
/// particles along the vertical diameter, statically (dem-static), and averages the stress
/// increment of its bonds and contacts over a central square of side `region` (m,
/// Love-Weber). The centre particle is held. Hondros' solution for a diametral line load
/// gives `sigma_xx = 2 P / (pi D t)` at the centre and `sigma_yy = -6 P / (pi D t)`; over
/// a square of side 0.3 D its averages are 0.873 and -2.865 times `2 P / (pi D t)`
/// ([`hondros_square_average`]).
pub fn static_centre_stress(disk: &Assembly, load: f64, region: f64) -> Result<StaticCentreStress> {
    check("load", load, load > 0.0, "> 0 N")?;
    check("region", region, region > 0.0, "> 0 m")?;
    let mut world = disk.world.clone();
    world.clear_walls();
    if world.particles().is_empty() {
        return Err(LabError::Specimen("the disk has no particles".into()));
    }
    let (lo, hi) = crate::specimen::extent(&world);
    let (centre, d) = (0.5 * (lo + hi), (hi.y - lo.y).max(hi.x - lo.x));
    let pos = world.particles().pos().to_vec();
    let nearest = |target: DVec2| {
        (0..pos.len())
            .min_by(|&a, &b| pos[a].distance(target).total_cmp(&pos[b].distance(target)))
            .expect("particles")
    };
    let pin = nearest(centre);
    let options = StaticOptions {
        contacts: ContactMode::InitialTangent,
        floating: FloatingPolicy::Hold,
        ..StaticOptions::default()
    };
    let held = [(pin, Fixity::ALL)];
    let floating = StaticRun::new(&world, options, &held)?.floating_held().to_vec();
    // The load-bearing particles nearest the top and bottom of the vertical diameter.
    let along = |sign: f64| {
        (0..pos.len())
            .filter(|k| floating.binary_search(k).is_err() && (pos[*k].x - centre.x).abs() < 0.05 * d)
            .max_by(|&a, &b| (sign * pos[a].y).total_cmp(&(sign * pos[b].y)))
            .ok_or_else(|| LabError::Specimen("no load-bearing particle on the vertical diameter".into()))
    };
    let (top, bottom) = (along(1.0)?, along(-1.0)?);
    let span = pos[top].y - pos[bottom].y;
    let stress_of = |loads: Vec<dem_static::PointLoad>| -> Result<(f64, f64, usize, f64)> {
        let mut solve = StaticRun::new(&world, options, &held)?;
        solve.solve(&Load { point_loads: loads, ..Load::default() })?;
        let square = Rect::new(centre - DVec2::splat(0.5 * region), centre + DVec2::splat(0.5 * region));
        let p = world.particles();
        let (mut sxx, mut syy, mut n) = (0.0, 0.0, 0usize);
        let mut add = |i: usize, j: usize, normal_on_j: f64, shear_on_j: f64| {
            let frame =
                dem_core::kinematics::PairFrame::ball_ball(pos[i], pos[j], p.radius()[i], p.radius()[j]);
            if !square.contains(pos[i] + frame.arm_i * frame.normal) {
                return;
            }
            let force = normal_on_j * frame.normal + shear_on_j * frame.tangent;
            let l = pos[j] - pos[i];
            sxx += force.x * l.x;
            syy += force.y * l.y;
            n += 1;
        };
        for b in solve.bond_forces() {
            let bond = &world.bonds()[b.bond];
            // A bond's normal force is tension positive: on j it pulls towards i.
            add(bond.i as usize, bond.j as usize, -b.normal, b.shear);
        }
        for c in solve.contact_forces() {
            if let Some(i) = c.i {
                // A contact's normal force is compression positive: on j it pushes away from i.
                add(i, c.j, c.normal, c.shear);
            }
        }
        // Love-Weber, tension positive (dem_core::measure::average_stress).
        let scale = -1.0 / (region * region * world.config().thickness);
        Ok((sxx * scale, syy * scale, n, solve.internal_force(pin).0.length()))
    };
    let base = stress_of(Vec::new())?;
    let loaded = stress_of(vec![
        dem_static::PointLoad { particle: top, force: DVec2::new(0.0, -load), moment: 0.0 },
        dem_static::PointLoad { particle: bottom, force: DVec2::new(0.0, load), moment: 0.0 },
    ])?;
    let t = world.config().thickness;
    Ok(StaticCentreStress {
        load,
        sigma_xx: loaded.0 - base.0,
        sigma_yy: loaded.1 - base.1,
        hondros: hondros(load, span, t),
        hondros_average: hondros_square_average(load, span, t, region),
        region,
        interactions: loaded.2,
        hold_force: (loaded.3 - base.3).abs(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hondros_field_has_its_textbook_values_at_the_centre_and_its_average_over_a_square() {
        let (p, d, t) = (1e4, 2e-3, 1.0);
        let h = hondros(p, d, t);
        let (sxx, syy, sxy) = hondros_field(p, d, t, 0.0, 0.0);
        assert!((sxx / h - 1.0).abs() < 1e-12 && (syy / h + 3.0).abs() < 1e-12 && sxy.abs() < 1e-9 * h);
        // On the loaded diameter sigma_xx is uniform; on the horizontal one it falls as
        // ((D^2 - 4 x^2) / (D^2 + 4 x^2))^2 (Frocht).
        let (on_axis, _, _) = hondros_field(p, d, t, 0.0, 0.3 * d);
        assert!((on_axis / h - 1.0).abs() < 1e-12);
        let x = 0.2 * d;
        let (across, _, _) = hondros_field(p, d, t, x, 0.0);
        let expected = ((d * d - 4.0 * x * x) / (d * d + 4.0 * x * x)).powi(2);
        assert!((across / h - expected).abs() < 1e-12, "{} against {expected}", across / h);
        let (ax, ay) = hondros_square_average(p, d, t, 0.3 * d);
        assert!((ax / h - 0.8732).abs() < 5e-4 && (ay / h + 2.8646).abs() < 5e-4, "{} {}", ax / h, ay / h);
    }
}
