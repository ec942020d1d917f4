//! Systems without one equilibrium and bad input are errors that name the cause.

use dem_core::{bonded_lattice, DVec2, Fixity, LatticeSpec, Wall, WorldConfig};
use dem_static::{solve_ramped, Load, ParticleDisplacement, StaticError, StaticOptions, StaticRun};

fn block() -> dem_core::World {
    bonded_lattice(&LatticeSpec { nx: 6, ny: 5, ..LatticeSpec::default() }, WorldConfig::default()).unwrap()
}

fn clamp_bottom(world: &dem_core::World) -> Vec<(usize, Fixity)> {
    let p = world.particles();
    let ymin = p.pos().iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
    (0..p.len()).filter(|&k| p.pos()[k].y < ymin + 0.3 * p.radius()[k]).map(|k| (k, Fixity::ALL)).collect()
}

#[test]
fn a_floating_particle_is_named() {
    let mut world = block();
    let far = world.add_particle(DVec2::new(1e-3, 1e-3), 5e-6).unwrap() as usize;
    let held = clamp_bottom(&world);
    let err = solve_ramped(&world, &Load::default(), 1, StaticOptions::default(), &held).unwrap_err();
    match &err {
        StaticError::FloatingParticles { count: 1, first, dof: "translation" } => {
            assert_eq!(first, &vec![far])
        }
        other => panic!("expected a floating particle, got {other}"),
    }
    assert!(err.to_string().contains(&far.to_string()), "{err}");
}

#[test]
fn an_unheld_body_is_a_rigid_body_motion() {
    let world = block();
    let err = solve_ramped(&world, &Load::default(), 1, StaticOptions::default(), &[]).unwrap_err();
    assert!(matches!(err, StaticError::RigidBodyMotion { count: 30, .. }), "{err}");
}

#[test]
fn frictionless_platens_leave_the_sideways_translation_free() {
    // A regular block, so that whole rows touch the platens (with one disk touching each, a
    // displaced platen only tilts the block).
    let spec =
        LatticeSpec { nx: 6, ny: 5, jitter: 0.0, radius_fraction: (1.0, 1.0), ..LatticeSpec::default() };
    let mut world = bonded_lattice(&spec, WorldConfig::default()).unwrap();
    let p = world.particles();
    let (lo, hi) = p
        .pos()
        .iter()
        .zip(p.radius())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (x, r)| (lo.min(x.y - r), hi.max(x.y + r)));
    let floor =
        Wall::segment(DVec2::new(-1e-4, lo), DVec2::new(1e-4, lo)).unwrap().with_friction(0.0).unwrap();
    let platen =
        Wall::segment(DVec2::new(1e-4, hi), DVec2::new(-1e-4, hi)).unwrap().with_friction(0.0).unwrap();
    world.add_wall(floor).unwrap();
    world.add_wall(platen).unwrap();
    let load = Load { wall_displacement: vec![DVec2::ZERO, DVec2::new(0.0, -1e-9)], ..Load::default() };
    let err = solve_ramped(&world, &load, 1, StaticOptions::default(), &[]).unwrap_err();
    assert!(matches!(err, StaticError::RigidBodyMotion { motion: "x translation", .. }), "{err}");
    // Holding one particle sideways removes it; the platen then squeezes the block.
    let run = solve_ramped(&world, &load, 2, StaticOptions::default(), &[(0, Fixity::X)]).unwrap();
    let f = run.wall_forces();
    assert!(f[1].y > 0.0 && f[0].y < 0.0, "the block pushes the platens apart: {f:?}");
    assert!((f[0].y + f[1].y).abs() < 1e-9 * f[1].y, "and they balance: {f:?}");
    assert_eq!(run.steps().len(), 2);
}

#[test]
fn bad_input_names_the_field() {
    let world = block();
    let bad = StaticOptions { contact_range: -1.0, ..StaticOptions::default() };
    let err = StaticRun::new(&world, bad, &[]).expect_err("rejected");
    assert!(err.to_string().contains("contact_range"), "{err}");
    let err = StaticRun::new(&world, StaticOptions::default(), &[(999, Fixity::ALL)]).expect_err("rejected");
    assert!(matches!(err, StaticError::IndexOutOfRange { index: 999, .. }), "{err}");
    let held = clamp_bottom(&world);
    let free = (0..world.particles().len()).find(|k| !held.iter().any(|h| h.0 == *k)).unwrap();
    let load = Load {
        particle_displacement: vec![ParticleDisplacement {
            particle: free,
            displacement: DVec2::X * 1e-9,
            rotation: 0.0,
        }],
        ..Load::default()
    };
    let err = solve_ramped(&world, &load, 1, StaticOptions::default(), &held).unwrap_err();
    assert!(matches!(err, StaticError::NotHeld { dof: "x", .. }), "{err}");
    let load = Load { wall_displacement: vec![DVec2::ZERO], ..Load::default() };
    let err = solve_ramped(&world, &load, 1, StaticOptions::default(), &held).unwrap_err();
    assert!(err.to_string().contains("wall displacement"), "{err}");
    let err = solve_ramped(&world, &Load::default(), 0, StaticOptions::default(), &held).unwrap_err();
    assert!(err.to_string().contains("load_steps"), "{err}");
}
