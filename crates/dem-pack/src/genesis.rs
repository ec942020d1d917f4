//! The bonded-material genesis of Potyondy & Cundall (2004, IJRMMS 41:1329, section 3.1) as
//! PFC runs it: random placement at reduced size inside a rigid vessel, frictionless radius
//! expansion to the target porosity, relaxation, isotropic stress installed by servo-controlled
//! walls, floater elimination, parallel bonds for every pair within the bond gap, release from
//! the vessel and relaxation of the locked-in stress. Every stage has a step cap and reports
//! why it stopped.

use crate::assembly::{Assembly, GenesisReport, StageReport};
use crate::error::{engine, PackError, Result};
use crate::place::random_sequential;
use crate::spec::PackSpec;
use dem_core::measure::{average_stress, contacts_per_particle, fabric, unbalanced_force_ratio};
use dem_core::{DVec2, DampingParams, Fire, Rect, Stepper, TimeStep, Wall, World, WorldConfig};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use std::time::Instant;

/// Contact stiffness ratio `kn / ks` of the frictionless genesis stages: `ks` is then
/// negligible in the time-step estimate (and carries no force at zero friction anyway).
const FRICTIONLESS_KRATIO: f64 = 1e6;

/// Wall indices of the vessel.
const BOTTOM: usize = 0;
const TOP: usize = 1;
const LEFT: usize = 2;
const RIGHT: usize = 3;

/// Packs and bonds a specimen as requested; see the module docs for the stages.
pub fn pack(spec: &PackSpec) -> Result<Assembly> {
    pack_with_progress(spec, |_| {})
}

/// As [`pack`], calling `progress` after each stage.
pub fn pack_with_progress(spec: &PackSpec, mut progress: impl FnMut(&StageReport)) -> Result<Assembly> {
    spec.validate()?;
    let start = Instant::now();
    let rect = Rect::new(DVec2::ZERO, DVec2::new(spec.width, spec.height));
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    let (r_min, r_max) = (spec.r_min_scaled(), spec.r_max_scaled());

    // Radii: N from the target solid area, then scaled so that the porosity is exact.
    let solid = (1.0 - spec.porosity) * rect.area();
    let n = (solid / spec.distribution.mean_area(r_min, r_max)).round().max(1.0);
    if n > 5e7 {
        return Err(PackError::InvalidParameter {
            field: "resolution",
            value: spec.resolution,
            allowed: format!("large enough for at most 5e7 particles (this asks for {n:e})"),
        });
    }
    let mut radii: Vec<f64> =
        (0..n as usize).map(|_| spec.distribution.sample(&mut rng, r_min, r_max)).collect();
    let area: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    let exact = (solid / area).sqrt();
    radii.iter_mut().for_each(|r| *r *= exact);

    // Random placement at reduced radii.
    let shrink = (spec.control.initial_fraction / (1.0 - spec.porosity)).sqrt();
    let small: Vec<f64> = radii.iter().map(|r| r * shrink).collect();
    let pos = random_sequential(&small, &rect, &mut rng, 5000)?;

    // The bond gap scales with the particle size, so a coarse preview bonds like the paper.
    let bond_gap = spec.material.bond_gap * spec.resolution;
    let mut final_material = spec.material;
    final_material.bond_gap = bond_gap;
    let mut genesis_material = final_material;
    genesis_material.contact.friction = spec.control.friction;
    if spec.control.friction == 0.0 {
        // A frictionless contact's shear spring never carries force (the Coulomb cap is 0), so
        // it only lowers PFC's time-step estimate (which sums kn + ks); take it out.
        genesis_material.contact.kratio = FRICTIONLESS_KRATIO;
    }
    let config = WorldConfig {
        damping: DampingParams::QUASI_STATIC,
        timestep: TimeStep::Auto { safety: 0.8 },
        ..WorldConfig::default()
    };
    // The frictionless stages only seek equilibrium: they step at `control.timestep_safety`.
    let genesis_config = WorldConfig {
        timestep: TimeStep::Auto { safety: spec.control.timestep_safety },
        skin_fraction: spec.control.skin_fraction,
        ..config
    };
    let mut world = World::new(genesis_material, genesis_config).map_err(engine("setup"))?;
    for (p, r) in pos.iter().zip(&small) {
        world.add_particle(*p, *r).map_err(engine("setup"))?;
    }
    let e = 2.0 * r_max;
    let (w, h) = (spec.width, spec.height);
    for (a, b) in [
        (DVec2::new(-e, 0.0), DVec2::new(w + e, 0.0)),
        (DVec2::new(w + e, h), DVec2::new(-e, h)),
        (DVec2::new(0.0, h + e), DVec2::new(0.0, -e)),
        (DVec2::new(w, -e), DVec2::new(w, h + e)),
    ] {
        world.add_wall(Wall::segment(a, b).map_err(engine("setup"))?).map_err(engine("setup"))?;
    }
    world.sort_by_cell();

    let mut stepper = Stepper::new();
    let mut stages = Vec::new();
    let mut finish = |stages: &mut Vec<StageReport>, s: StageReport| {
        progress(&s);
        stages.push(s);
    };

    // Stage 1: frictionless radius expansion to the final size.
    let t0 = Instant::now();
    let steps = spec.control.growth_steps;
    let overgrow = ((1.0 - spec.porosity + spec.control.overcompression) / (1.0 - spec.porosity)).sqrt();
    let factor = (overgrow / shrink).powf(1.0 / steps as f64);
    for _ in 0..steps {
        world.grow_radii(factor).map_err(engine("expansion"))?;
        stepper.step(&mut world).map_err(engine("expansion"))?;
    }
    let now: f64 = world.particles().solid_area();
    let over = (1.0 - spec.porosity + spec.control.overcompression) * rect.area();
    world.scale_radii((over / now).sqrt()).map_err(engine("expansion"))?;
    relax_steps(&mut world, &mut stepper, spec, spec.control.hold_steps).map_err(engine("expansion"))?;
    let why =
        format!("radii at porosity {:.4}, held {} steps", 1.0 - over / rect.area(), spec.control.hold_steps);
    finish(&mut stages, stage("expansion", steps + spec.control.hold_steps, t0, why, &world));

    // Stage 3: isotropic stress by servo-controlled walls.
    let t0 = Instant::now();
    let (servo_steps, stop) = servo(&mut world, &mut stepper, spec)?;
    finish(&mut stages, stage("isotropic stress", servo_steps, t0, stop, &world));
    let vessel = vessel_rect(&world);
    let installed = {
        let (sx, sy) = wall_stresses(&world);
        0.5 * (sx + sy)
    };

    // Stage 4: floater elimination (enlarge floaters until they touch three neighbours).
    let t0 = Instant::now();
    let (rounds, floaters, floater_steps) = eliminate_floaters(&mut world, &mut stepper, spec, bond_gap)?;
    let n_particles = world.particles().len();
    finish(
        &mut stages,
        stage(
            "floaters",
            floater_steps,
            t0,
            format!("{rounds} rounds, {floaters} floaters left of {n_particles}"),
            &world,
        ),
    );
    let contact_counts = contacts_per_particle(&world);
    let contacts: u32 = contact_counts.iter().sum();

    // Stage 5: bonds with the real material (friction back on), then release and relax.
    let t0 = Instant::now();
    world.set_material(final_material).map_err(engine("bonding"))?;
    world.set_config(config).map_err(engine("bonding"))?;
    let bonds = world.install_bonds();
    world.clear_walls();
    world.zero_velocities();
    let goal = 0.05 * spec.isotropic_stress.max(1e-4 * spec.material.contact.emod);
    let s = relax(&mut world, &mut stepper, spec, "release", Some(goal))?;
    let release = StageReport { seconds: t0.elapsed().as_secs_f64(), ..s };
    finish(&mut stages, release);
    world.zero_velocities();
    world.reset_history();

    let solid_now = world.particles().solid_area();
    let report = GenesisReport {
        particles: n_particles,
        bonds,
        porosity: 1.0 - solid_now / vessel.area(),
        coordination_contacts: contacts as f64 / n_particles as f64,
        bonds_per_particle: 2.0 * world.intact_bonds() as f64 / n_particles as f64,
        floater_fraction: floaters as f64 / n_particles as f64,
        fabric_anisotropy: fabric(&world, true).anisotropy,
        installed_stress_pa: installed,
        residual_mean_stress_pa: average_stress(&world, &vessel).mean(),
        radius_range: (world.particles().min_radius(), world.particles().max_radius()),
        seconds: start.elapsed().as_secs_f64(),
        seed: spec.seed,
        resolution: spec.resolution,
        stages,
    };
    Ok(Assembly { world, specimen: vessel, report })
}

/// `n` relaxation steps of the frictionless stages: FIRE (fresh state each call) when
/// `control.fire` is set, otherwise plain damped steps.
fn relax_steps(world: &mut World, stepper: &mut Stepper, spec: &PackSpec, n: u64) -> dem_core::Result<()> {
    if spec.control.fire {
        let mut fire = Fire::default();
        for _ in 0..n {
            stepper.step_fire(world, &mut fire)?;
        }
        Ok(())
    } else {
        stepper.run(world, n)
    }
}

fn stage(name: &str, steps: u64, t0: Instant, stop: String, world: &World) -> StageReport {
    StageReport {
        name: name.into(),
        steps,
        seconds: t0.elapsed().as_secs_f64(),
        stop,
        unbalanced_ratio: unbalanced_force_ratio(world),
    }
}

/// Steps until the unbalanced-force ratio is below the tolerance (checked every 50 steps)
/// and, when `stress_goal` is given, the specimen's mean stress is below it in magnitude
/// (a released specimen can sit in a uniformly stressed, slowly breathing state whose
/// interior forces balance, so the force ratio alone would stop it too early).
fn relax(
    world: &mut World,
    stepper: &mut Stepper,
    spec: &PackSpec,
    name: &'static str,
    stress_goal: Option<f64>,
) -> Result<StageReport> {
    let t0 = Instant::now();
    let mut steps = 0;
    while steps < spec.control.max_relax_steps {
        // Release relaxes with damped dynamics: with bonds and friction FIRE's global restarts
        // slowed the breathing mode down (9,600 vs 3,500 steps at 67k disks).
        stepper.run(world, 50).map_err(engine(name))?;
        steps += 50;
        let ratio = unbalanced_force_ratio(world);
        if ratio >= spec.control.equilibrium_ratio {
            continue;
        }
        match stress_goal {
            None => return Ok(stage(name, steps, t0, format!("equilibrium (ratio {ratio:.2e})"), world)),
            Some(goal) => {
                let mean = average_stress(world, &particle_box(world)).mean();
                if mean.abs() < goal {
                    let why = format!("equilibrium (ratio {ratio:.2e}, mean stress {mean:.2e} Pa)");
                    return Ok(stage(name, steps, t0, why, world));
                }
            }
        }
    }
    Ok(stage(name, steps, t0, format!("step cap {} reached", spec.control.max_relax_steps), world))
}

/// Horizontal and vertical wall stresses (Pa, compression positive), from the mean force
/// of each pair of opposite walls over the current wall spacing.
fn wall_stresses(world: &World) -> (f64, f64) {
    let w = world.walls();
    let t = world.config().thickness;
    let r = vessel_rect(world);
    let sx = 0.5 * (w[RIGHT].force.x - w[LEFT].force.x) / (r.height() * t);
    let sy = 0.5 * (w[TOP].force.y - w[BOTTOM].force.y) / (r.width() * t);
    (sx, sy)
}

/// Bounding box of the particle centres.
fn particle_box(world: &World) -> Rect {
    let p = world.particles().pos();
    let lo = p.iter().fold(DVec2::splat(f64::INFINITY), |a, &b| a.min(b));
    let hi = p.iter().fold(DVec2::splat(f64::NEG_INFINITY), |a, &b| a.max(b));
    Rect::new(lo, hi)
}

/// The rectangle bounded by the four vessel walls.
fn vessel_rect(world: &World) -> Rect {
    let w = world.walls();
    Rect::new(DVec2::new(w[LEFT].p0.x, w[BOTTOM].p0.y), DVec2::new(w[RIGHT].p0.x, w[TOP].p0.y))
}

/// Installs the isotropic stress as PFC's bonded-material genesis does: all radii change
/// uniformly inside the vessel (no wave delay), every 50 steps. Stops when the mean wall
/// stress has been within the tolerance for three checks in a row.
///
/// The radius step is a secant (Newton) step on the measured stress-radius relation (ours):
/// `d ln R = (sigma_aim - sigma) / K`, with `K = d sigma / d ln R` the secant modulus of the
/// packing measured over the last shrinking step (bounded to `[1e-3, 4] E*`, starting at
/// `4 E*`, the fixed gain of earlier versions), `sigma_aim = max(sigma0, sigma / 2)` while the
/// stress is above the target (the overcompressed packing unloads in halvings, so it does not
/// overshoot into the unjammed state) and `sigma0` below it; each step is clamped to
/// `[-1 %, +0.1 %]`. (The horizontal and vertical stresses can stay apart: at
/// `sigma0 / E* ~ 1e-4` the frictionless packing sits just above jamming and its sparse force
/// network holds a deviator; waiting 10^4 more steps did not remove it at 16,700 disks.)
fn servo(world: &mut World, stepper: &mut Stepper, spec: &PackSpec) -> Result<(u64, String)> {
    let target = spec.isotropic_stress;
    let emod = spec.material.contact.emod;
    let tol = spec.control.stress_tolerance;
    let mut steps = 0;
    let cap = spec.control.max_servo_steps;
    let tol_abs = (tol * target).max(1e-6 * emod);
    let mut settled = 0;
    let stage = "isotropic stress";
    let (k_min, k_max) = (1e-3 * emod, 4.0 * emod);
    let mut modulus = k_max;
    // Mean stress and log radius scale at the previous check.
    let mut last: Option<(f64, f64)> = None;
    let mut log_scale = 0.0;
    while steps < cap {
        relax_steps(world, stepper, spec, 50).map_err(engine(stage))?;
        steps += 50;
        let (sx, sy) = wall_stresses(world);
        let mean = 0.5 * (sx + sy);
        let ok = (mean - target).abs() < tol_abs;
        settled = if ok { settled + 1 } else { 0 };
        if settled >= 3 {
            for k in 0..4 {
                world.set_wall_velocity(k, DVec2::ZERO).map_err(engine(stage))?;
            }
            return Ok((steps, format!("mean stress {mean:.3e} Pa (sx {sx:.3e}, sy {sy:.3e})")));
        }
        if let Some((m0, l0)) = last {
            let dl = log_scale - l0;
            let k = (mean - m0) / dl;
            // Only unloading steps measure the modulus cleanly: after a growth the packing
            // also rearranges, which hides most of the stress rise.
            if dl < -1e-6 && mean > target && k > 0.0 {
                modulus = k.clamp(k_min, k_max);
            }
        }
        last = Some((mean, log_scale));
        let aim = if mean > target { target.max(0.5 * mean) } else { target };
        // Shrinking is fast (it only unloads contacts), growing is gentle.
        let factor = (1.0 + (aim - mean) / modulus).clamp(0.99, 1.001);
        log_scale += factor.ln();
        let grown = if factor >= 1.0 { world.grow_radii(factor) } else { world.scale_radii(factor) };
        grown.map_err(engine(stage))?;
    }
    for k in 0..4 {
        world.set_wall_velocity(k, DVec2::ZERO).map_err(engine(stage))?;
    }
    let (sx, sy) = wall_stresses(world);
    Ok((steps, format!("step cap {cap} reached (sx {sx:.3e}, sy {sy:.3e} Pa)")))
}

/// Number of neighbours of each particle within the bond gap `g` (the pairs that will be
/// bonded).
fn bondable_neighbours(world: &World, gap: f64) -> Vec<u32> {
    let p = world.particles();
    let mut n = vec![0u32; p.len()];
    for c in world.pairs() {
        let (i, j) = (c.i() as usize, c.j() as usize);
        if p.pos()[i].distance(p.pos()[j]) - p.radius()[i] - p.radius()[j] <= gap {
            n[i] += 1;
            n[j] += 1;
        }
    }
    // A vessel wall holds a boundary particle as a neighbour does (PFC counts wall contacts).
    for (w, wall) in world.walls().iter().enumerate() {
        for c in world.wall_contacts(w) {
            let q = c.particle as usize;
            if wall.distance(p.pos()[q]) - p.radius()[q] <= gap {
                n[q] += 1;
            }
        }
    }
    n
}

/// Floater elimination: a particle that would get fewer than three bonds (neighbours or
/// walls within the bond gap) is enlarged towards its third-nearest neighbour, by at most
/// 0.5 % of its radius per round so that its contacts load gently, then the assembly relaxes
/// for 25 steps; repeated while floaters remain, up to the round cap.
/// Returns (rounds, floaters left, steps).
fn eliminate_floaters(
    world: &mut World,
    stepper: &mut Stepper,
    spec: &PackSpec,
    gap: f64,
) -> Result<(u32, usize, u64)> {
    let mut steps = 0;
    for round in 0..spec.control.max_floater_rounds {
        let counts = bondable_neighbours(world, gap);
        let floaters: Vec<usize> = (0..counts.len()).filter(|&k| counts[k] < 3).collect();
        if floaters.is_empty() {
            return Ok((round, 0, steps));
        }
        let p = world.particles();
        // Gaps to the listed neighbours, gathered for the floaters only.
        const NONE: u32 = u32::MAX;
        let mut slot = vec![NONE; p.len()];
        for (s, &k) in floaters.iter().enumerate() {
            slot[k] = s as u32;
        }
        let mut gaps: Vec<Vec<f64>> = vec![Vec::new(); floaters.len()];
        for c in world.pairs() {
            let (i, j) = (c.i() as usize, c.j() as usize);
            if slot[i] == NONE && slot[j] == NONE {
                continue;
            }
            let g = p.pos()[i].distance(p.pos()[j]) - p.radius()[i] - p.radius()[j];
            for q in [i, j] {
                if slot[q] != NONE {
                    gaps[slot[q] as usize].push(g);
                }
            }
        }
        let mut grow = Vec::with_capacity(floaters.len());
        for (s, &k) in floaters.iter().enumerate() {
            let r = p.radius()[k];
            let g = &mut gaps[s];
            g.sort_by(f64::total_cmp);
            let step = match g.get(2) {
                Some(&g3) => (g3 - 0.5 * gap).max(0.0),
                None => f64::INFINITY,
            };
            grow.push((k, r + step.min(0.005 * r)));
        }
        for (k, r) in grow {
            world.set_radius(k, r).map_err(engine("floaters"))?;
        }
        relax_steps(world, stepper, spec, 25).map_err(engine("floaters"))?;
        steps += 25;
    }
    let left = bondable_neighbours(world, gap).iter().filter(|&&c| c < 3).count();
    Ok((spec.control.max_floater_rounds, left, steps))
}
