//! FIRE relaxation: it brings a perturbed bonded block to rest (forces and velocities vanish)
//! far faster than local damping does, and it is bit-identical at 1 and 2 threads.

mod common;

use dem_core::{DampingParams, Fire, Stepper, World, WorldConfig};

fn perturbed() -> World {
    let cfg = WorldConfig { damping: DampingParams::QUASI_STATIC, ..WorldConfig::default() };
    let mut w = common::lattice_world_with(12, 12, 11e-6, (0.9, 0.9), 0.02, 3, cfg);
    // Random velocities strain the bonds; equilibrium is the unstrained lattice.
    common::shake(&mut w, 0.5, 4);
    w
}

fn residual(w: &World) -> f64 {
    let p = w.particles();
    p.force().iter().map(|f| f.length()).fold(0.0, f64::max)
}

#[test]
fn fire_reaches_rest_faster_than_local_damping() {
    let mut probe = perturbed();
    Stepper::new().step(&mut probe).unwrap();
    let f0 = residual(&probe);
    // Steps until the largest particle force is below 1e-6 of its initial scale.
    let steps_to_rest = |use_fire: bool| {
        let mut w = perturbed();
        let mut s = Stepper::new();
        let mut fire = Fire::default();
        for k in 1..=20_000u32 {
            if use_fire {
                s.step_fire(&mut w, &mut fire).unwrap();
            } else {
                s.step(&mut w).unwrap();
            }
            if k > 10 && residual(&w) < 1e-6 * f0 {
                return (k, fire.restarts);
            }
        }
        (u32::MAX, fire.restarts)
    };
    let (fire_steps, restarts) = steps_to_rest(true);
    let (damped_steps, _) = steps_to_rest(false);
    assert!(fire_steps < 20_000, "FIRE did not reach rest");
    eprintln!("steps to rest: FIRE {fire_steps}, local damping {damped_steps}");
    assert!(2 * fire_steps < damped_steps, "FIRE {fire_steps} steps vs local damping {damped_steps}");
    assert!(restarts > 0, "the test should exercise the restart branch");
}

#[test]
fn fire_is_bit_identical_at_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut w = perturbed();
            let mut s = Stepper::new();
            let mut fire = Fire::default();
            for _ in 0..500 {
                s.step_fire(&mut w, &mut fire).unwrap();
            }
            (w.to_json().unwrap(), fire)
        })
    };
    assert_eq!(run(1), run(2));
}
