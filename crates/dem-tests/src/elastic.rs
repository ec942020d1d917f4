//! The UCS test's elastic response without time stepping: the same specimen, platens and
//! gauges as [`crate::ucs`], loaded by prescribed platen displacements in a few static load
//! steps ([`dem_static`]), with E and nu fitted over a strain window as the dynamic test does.

use crate::error::{check, Result};
use crate::fit::slope;
use crate::ucs::{UcsConfig, UcsResult, UcsRun};
use dem_core::{DVec2, Fixity};
use dem_pack::Assembly;
use dem_static::{ContactMode, FloatingPolicy, Load, StaticOptions, StaticRun};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The static solver's revision ([`dem_static::SOLVER_REVISION`]), for the fingerprints of
/// static results.
pub use dem_static::SOLVER_REVISION;

/// Settings of a static UCS solve (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StaticUcsConfig {
    /// Axial strain added by the load steps after seating (-).
    pub strain: f64,
    /// Load steps over `strain` (the platens seated first); the first step also settles
    /// the specimen's own forces.
    pub load_steps: usize,
    /// Axial strain added by the first load step (-); the others then run evenly from it to
    /// `strain`. `None`: even steps from zero (`strain / load_steps` each). Set it to the
    /// lower end of a fit window to fit the same strain range as a dynamic test.
    #[serde(default)]
    pub first_strain: Option<f64>,
    /// Axial strain window of the fit of E and nu (-), in strain from the initial gap
    /// (seating included); the default takes every step.
    pub window: (f64, f64),
    /// Friction coefficient of the platen contacts (-), as [`UcsConfig::platen_friction`].
    pub platen_friction: f64,
    /// How the contacts follow the load.
    pub contacts: ContactMode,
}

impl Default for StaticUcsConfig {
    /// Strain 1e-3 in 4 steps, fitted over all of them, frictionless platens, active set.
    fn default() -> Self {
        StaticUcsConfig {
            strain: 1e-3,
            load_steps: 4,
            first_strain: None,
            window: (0.0, 1.0),
            platen_friction: 0.0,
            contacts: ContactMode::ActiveSet,
        }
    }
}

impl StaticUcsConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        check("strain", self.strain, self.strain > 0.0 && self.strain < 0.1, "in (0, 0.1)")?;
        check("load_steps", self.load_steps as f64, self.load_steps >= 3, ">= 3 (a fit needs three points)")?;
        if let Some(first) = self.first_strain {
            check("first_strain", first, first > 0.0 && first < self.strain, "in (0, strain)")?;
        }
        check("window.lo", self.window.0, self.window.0 >= 0.0, ">= 0")?;
        check("window.hi", self.window.1, self.window.1 > self.window.0, "> window.lo")?;
        check("platen_friction", self.platen_friction, self.platen_friction >= 0.0, ">= 0")?;
        Ok(())
    }
}

/// One load step of a static UCS solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticUcsPoint {
    /// Axial strain (platen gap change over the initial gap, seating included; compression
    /// positive).
    pub axial_strain: f64,
    /// Mean of the two platen stresses (Pa, compression positive).
    pub axial_stress: f64,
    /// Lateral strain from the gauge particles (expansion positive).
    pub lateral_strain: f64,
    /// Axial strain from the gauge bands inside the specimen, as
    /// [`crate::ucs::UcsSample::gauge_axial_strain`] (compression positive).
    pub gauge_axial_strain: f64,
    /// Active-set iterations (linear solves) of the step.
    pub iterations: usize,
    /// Numeric factorisations of the step (an iteration with no contact state changed
    /// reuses the previous one).
    #[serde(default)]
    pub factorisations: usize,
    /// Contacts open, sticking and sliding after the step.
    pub contacts: (usize, usize, usize),
}

/// The result of a static UCS solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticUcsResult {
    /// The settings.
    pub config: StaticUcsConfig,
    /// Particles in the specimen.
    pub particles: usize,
    /// Intact bonds.
    pub bonds: usize,
    /// Free degrees of freedom of the solve.
    pub dofs: usize,
    /// Young's modulus (Pa): slope of stress over axial strain in the window.
    pub youngs_modulus: f64,
    /// Poisson's ratio: slope of lateral over axial strain in the window.
    pub poisson_ratio: f64,
    /// Young's modulus with the gauge-band axial strain (Pa), same window.
    pub youngs_modulus_gauge: f64,
    /// Floating particles (rattlers) held in place.
    pub floating_held: usize,
    /// Rigid motions of bodies cut off from the platens (islands between pores) held by one
    /// degree of freedom each.
    pub pinned_bodies: usize,
    /// Contact-step pairs that cycled between two states and kept the last one.
    pub cycling_contacts: usize,
    /// Axial strain of the seated platens (the first step), from the initial gap.
    pub seated_strain: f64,
    /// The load steps.
    pub curve: Vec<StaticUcsPoint>,
    /// Linear solves in all (the sum of the steps' active-set iterations).
    pub active_set_iterations: usize,
    /// Strain energy of the bonds and contacts at the last step (J).
    pub strain_energy: f64,
    /// Sideways force of the specimen on the two particles held sideways (N), at the last
    /// step; compare with the platen force to see how much the holds carry.
    pub hold_force: (f64, f64),
    /// Wall-clock seconds of the solves (without building the specimen).
    pub solve_seconds: f64,
}

/// The displacement field of a static UCS solve at its last load step, one entry per
/// particle in the specimen's order (m, rad; from the positions before seating).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticUcsField {
    /// Displacement of every particle (m).
    pub displacement: Vec<DVec2>,
    /// Rotation of every particle (rad, counter-clockwise positive).
    pub rotation: Vec<f64>,
}

/// Solves the UCS test's elastic response of `assembly` statically: platens at the
/// specimen's extent as in [`UcsRun::new`], moved towards each other by half the gap change
/// each, two particles on the vertical axis held sideways (see the code for why).
pub fn run_static_ucs(assembly: &Assembly, config: &StaticUcsConfig) -> Result<StaticUcsResult> {
    run_static_ucs_field(assembly, config).map(|(result, _)| result)
}

/// [`run_static_ucs`], also returning the displacement field of the last load step (the
/// same solve: the result is identical).
pub fn run_static_ucs_field(
    assembly: &Assembly,
    config: &StaticUcsConfig,
) -> Result<(StaticUcsResult, StaticUcsField)> {
    config.validate()?;
    let ucs = UcsRun::new(
        assembly,
        &UcsConfig { platen_friction: config.platen_friction, ..UcsConfig::default() },
    )?;
    let mut world = ucs.world.clone();
    let (w0, h0) = ucs.size;
    let (ib, it) = ucs.platens;
    let t = world.config().thickness;
    let pos = world.particles().pos().to_vec();
    let radius = world.particles().radius().to_vec();
    let centre = pos.iter().copied().sum::<DVec2>() / pos.len() as f64;
    let nearest = |target: DVec2| {
        (0..pos.len())
            .min_by(|&a, &b| pos[a].distance(target).total_cmp(&pos[b].distance(target)))
            .expect("particles")
    };
    // Frictionless platens leave the sideways translation free, and with one disk touching
    // each platen the tilt too until more gaps close: two particles on the vertical axis
    // (the centre and a quarter height above it) are held sideways. Their forces are
    // reported; they are small when the specimen has no tendency to shift or turn.
    let pins = [nearest(centre), nearest(centre + DVec2::new(0.0, 0.25 * h0))];
    let held = [(pins[0], Fixity::X), (pins[1], Fixity::X)];
    // Rattlers carry no load: held in place (and counted) rather than an error.
    let options = StaticOptions {
        contacts: config.contacts,
        floating: FloatingPolicy::Hold,
        ..StaticOptions::default()
    };
    let start = Instant::now();
    let floating = StaticRun::new(&world, options, &held)?.floating_held().to_vec();
    // Seating: each platen first moves onto the nearest load-bearing disk (a rattler at the
    // surface would otherwise be the only disk it touches), as the dynamic test's platens
    // push such a disk aside at almost no force. Strains count from the initial gap h0.
    let seat = |w: usize| {
        let wall = &world.walls()[w];
        (0..pos.len())
            .filter(|k| floating.binary_search(k).is_err())
            .map(|k| wall.distance(pos[k]) - radius[k])
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    };
    let (seat_bottom, seat_top) = (seat(ib), seat(it));
    world.translate_wall(ib, DVec2::new(0.0, seat_bottom))?;
    world.translate_wall(it, DVec2::new(0.0, -seat_top))?;
    let seated = (seat_bottom + seat_top) / h0;
    let world = world;
    let mut run = StaticRun::new(&world, options, &held)?;
    let (left, right, x0_left, x0_right) = &ucs.lateral_gauges;
    let mean_dx = |run: &StaticRun, set: &[usize], x0: &[f64]| {
        set.iter().zip(x0).map(|(&k, x)| pos[k].x + run.displacement(k).x - x).sum::<f64>() / set.len() as f64
    };
    let (lower, upper, gauge0) = &ucs.axial_gauges;
    let mean_y = |run: &StaticRun, set: &[usize]| {
        set.iter().map(|&k| pos[k].y + run.displacement(k).y).sum::<f64>() / set.len() as f64
    };
    // No step at zero strain: the specimen's own forces relax there and may lift it off a
    // platen, which leaves it free to move; the first step relaxes and loads together.
    let mut curve = Vec::with_capacity(config.load_steps);
    for s in 1..=config.load_steps {
        let added = match config.first_strain {
            None => config.strain * s as f64 / config.load_steps as f64,
            Some(first) => first + (config.strain - first) * (s - 1) as f64 / (config.load_steps - 1) as f64,
        };
        let strain = seated + added;
        let extra = 0.5 * added * h0;
        let mut walls = vec![DVec2::ZERO; world.walls().len()];
        walls[ib] = DVec2::new(0.0, extra);
        walls[it] = DVec2::new(0.0, -extra);
        let report = run.solve(&Load { wall_displacement: walls, ..Load::default() })?;
        let f = run.wall_forces();
        let top = f[it].y / (w0 * t);
        let bottom = -f[ib].y / (w0 * t);
        curve.push(StaticUcsPoint {
            axial_strain: strain,
            axial_stress: 0.5 * (top + bottom),
            lateral_strain: (mean_dx(&run, right, x0_right) - mean_dx(&run, left, x0_left)) / w0,
            gauge_axial_strain: (gauge0 - (mean_y(&run, upper) - mean_y(&run, lower))) / gauge0,
            iterations: report.iterations,
            factorisations: report.factorisations,
            contacts: report.contacts,
        });
    }
    let solve_seconds = start.elapsed().as_secs_f64();
    let (lo, hi) = config.window;
    let window: Vec<&StaticUcsPoint> = curve
        .iter()
        .filter(|p| p.axial_strain >= lo * (1.0 - 1e-12) && p.axial_strain <= hi * (1.0 + 1e-12))
        .collect();
    let ex: Vec<f64> = window.iter().map(|p| p.axial_strain).collect();
    let sy: Vec<f64> = window.iter().map(|p| p.axial_stress).collect();
    let lat: Vec<f64> = window.iter().map(|p| p.lateral_strain).collect();
    let eg: Vec<f64> = window.iter().map(|p| p.gauge_axial_strain).collect();
    let (youngs_modulus, poisson_ratio, youngs_modulus_gauge) =
        match (slope(&ex, &sy), slope(&ex, &lat), slope(&eg, &sy)) {
            (Some(e), Some(nu), Some(e_gauge)) => (e, nu, e_gauge),
            _ => {
                return Err(crate::LabError::InvalidParameter {
                    field: "window",
                    value: hi,
                    allowed: "a strain window holding at least three load steps",
                })
            }
        };
    let field = StaticUcsField {
        displacement: (0..pos.len()).map(|k| run.displacement(k)).collect(),
        rotation: (0..pos.len()).map(|k| run.rotation(k)).collect(),
    };
    let result = StaticUcsResult {
        config: *config,
        particles: world.particles().len(),
        bonds: world.intact_bonds(),
        dofs: run.free_dofs(),
        youngs_modulus,
        poisson_ratio,
        youngs_modulus_gauge,
        floating_held: run.floating_held().len(),
        pinned_bodies: run.pinned_bodies(),
        cycling_contacts: run.steps().iter().map(|s| s.cycling).sum(),
        seated_strain: seated,
        active_set_iterations: run.steps().iter().map(|s| s.iterations).sum(),
        curve,
        strain_energy: run.strain_energy(),
        hold_force: (run.internal_force(pins[0]).0.x, run.internal_force(pins[1]).0.x),
        solve_seconds,
    };
    Ok((result, field))
}

/// Load steps of [`static_config_over_dynamic_window`].
pub const DYNAMIC_WINDOW_STEPS: usize = 6;

/// The static counterpart of a dynamic UCS test's fit of E and nu: six load steps evenly
/// over the strain range of the samples that fit used (pre-peak, inside its stress window),
/// fitted over all of them, with the dynamic test's platen friction. Also returns that
/// strain range. An error if the dynamic fit had no window.
pub fn static_config_over_dynamic_window(
    dynamic: &UcsResult,
    contacts: ContactMode,
) -> Result<(StaticUcsConfig, (f64, f64))> {
    let p = &dynamic.properties;
    let (lo, hi) = dynamic
        .samples
        .iter()
        .filter(|s| s.axial_strain <= p.strain_at_peak)
        .filter(|s| s.axial_stress >= p.window_stress.0 && s.axial_stress <= p.window_stress.1)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.axial_strain), hi.max(s.axial_strain))
        });
    check(
        "dynamic fit window (strain span)",
        hi - lo,
        lo.is_finite() && hi > lo,
        "> 0 (a fit window of at least two samples)",
    )?;
    let config = StaticUcsConfig {
        strain: hi,
        load_steps: DYNAMIC_WINDOW_STEPS,
        first_strain: Some(lo),
        window: (lo, 1.0),
        platen_friction: dynamic.config.platen_friction,
        contacts,
    };
    config.validate()?;
    Ok((config, (lo, hi)))
}

/// A dynamic UCS test's E and nu beside the static solve of the same specimen over the same
/// strain range ([`static_config_over_dynamic_window`]), contacts following the load and as
/// the initial tangent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticCheck {
    /// Strain range of the dynamic fit, solved in [`DYNAMIC_WINDOW_STEPS`] load steps (-).
    pub window_strain: (f64, f64),
    /// The dynamic test's Young's modulus (Pa).
    pub dynamic_youngs_modulus: f64,
    /// The dynamic test's Poisson's ratio.
    pub dynamic_poisson_ratio: f64,
    /// Static Young's modulus, contacts following the load (Pa).
    pub youngs_modulus: f64,
    /// Static Poisson's ratio, contacts following the load.
    pub poisson_ratio: f64,
    /// Static Young's modulus of the initial tangent (every contact in compression sticking).
    pub tangent_youngs_modulus: f64,
    /// Static Poisson's ratio of the initial tangent.
    pub tangent_poisson_ratio: f64,
    /// Linear solves of the active-set solve.
    pub active_set_iterations: usize,
    /// Wall-clock seconds of both static solves.
    pub solve_seconds: f64,
    /// [`dem_static::SOLVER_REVISION`] of the solves.
    pub solver_revision: u32,
}

impl StaticCheck {
    /// Static E over dynamic E, minus one, in per cent.
    pub fn youngs_modulus_difference_percent(&self) -> f64 {
        100.0 * (self.youngs_modulus / self.dynamic_youngs_modulus - 1.0)
    }

    /// Static nu minus dynamic nu.
    pub fn poisson_ratio_difference(&self) -> f64 {
        self.poisson_ratio - self.dynamic_poisson_ratio
    }
}

/// Solves `assembly` (the specimen before `dynamic` loaded it) statically over the strain
/// range of `dynamic`'s fit, as the active set and as the initial tangent. An error if the
/// dynamic test has no E or nu, or its fit no window.
pub fn static_check(assembly: &Assembly, dynamic: &UcsResult) -> Result<StaticCheck> {
    let p = &dynamic.properties;
    let (Some(e_dyn), Some(nu_dyn)) = (p.youngs_modulus, p.poisson_ratio) else {
        return Err(crate::LabError::InvalidParameter {
            field: "dynamic fit",
            value: p.peak_stress,
            allowed: "a UCS test with a fitted E and nu (a peak above the fit window)",
        });
    };
    let (config, window_strain) = static_config_over_dynamic_window(dynamic, ContactMode::ActiveSet)?;
    let active = run_static_ucs(assembly, &config)?;
    let tangent =
        run_static_ucs(assembly, &StaticUcsConfig { contacts: ContactMode::InitialTangent, ..config })?;
    Ok(StaticCheck {
        window_strain,
        dynamic_youngs_modulus: e_dyn,
        dynamic_poisson_ratio: nu_dyn,
        youngs_modulus: active.youngs_modulus,
        poisson_ratio: active.poisson_ratio,
        tangent_youngs_modulus: tangent.youngs_modulus,
        tangent_poisson_ratio: tangent.poisson_ratio,
        active_set_iterations: active.active_set_iterations,
        solve_seconds: active.solve_seconds + tangent.solve_seconds,
        solver_revision: SOLVER_REVISION,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_step_must_lie_inside_the_strain() {
        let ok = StaticUcsConfig { first_strain: Some(5e-4), ..StaticUcsConfig::default() };
        assert!(ok.validate().is_ok());
        for bad in [0.0, 1e-3, 2e-3, f64::NAN] {
            let c = StaticUcsConfig { first_strain: Some(bad), ..StaticUcsConfig::default() };
            let e = c.validate().expect_err("outside (0, strain)").to_string();
            assert!(e.contains("first_strain"), "{e}");
        }
    }
}
