//! Bit-identical results for any rayon thread count, and checkpoint/reload continuity.

mod common;

use dem_core::{DVec2, Stepper, Wall, World, WorldConfig};

/// A 3,000-disk bonded block, weak bonds, shaken and squeezed between two moving platens.
fn specimen() -> World {
    let s = 11.25e-6;
    let mut w = common::lattice_world(60, 50, s, 11, WorldConfig::default());
    let mut m = *w.material();
    m.bond.tensile_strength = 2e7;
    m.bond.cohesion = 2e7;
    w.set_material(m).unwrap();
    common::shake(&mut w, 2.0, 12);
    let top = 49.0 * s * 3f64.sqrt() / 2.0 + 0.5 * s;
    let bottom = -0.5 * s;
    let (x0, x1) = (-s, 61.0 * s);
    let wt = Wall::segment(DVec2::new(x0, top), DVec2::new(x1, top)).unwrap();
    let wb = Wall::segment(DVec2::new(x0, bottom), DVec2::new(x1, bottom)).unwrap();
    w.add_wall(wt.with_velocity(DVec2::new(0.0, -5.0))).unwrap();
    w.add_wall(wb.with_velocity(DVec2::new(0.0, 5.0))).unwrap();
    w
}

fn run(threads: usize, steps: u64) -> String {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut w = specimen();
        Stepper::new().run(&mut w, steps).unwrap();
        assert!(!w.cracks().is_empty(), "the run should break bonds");
        assert!(w.walls()[0].force.y > 0.0, "the top platen should be loaded");
        w.to_json().unwrap()
    })
}

#[test]
fn identical_state_at_1_2_and_4_threads() {
    let one = run(1, 1000);
    assert_eq!(one, run(2, 1000), "2 threads differ from 1");
    assert_eq!(one, run(4, 1000), "4 threads differ from 1");
}

#[test]
fn checkpoint_reload_continues_bit_identically() {
    let mut straight = specimen();
    Stepper::new().run(&mut straight, 1000).unwrap();

    let mut first = specimen();
    Stepper::new().run(&mut first, 400).unwrap();
    let dir = std::env::temp_dir().join(format!("dem-core-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    first.save(&path).unwrap();
    drop(first);
    let mut resumed = World::load(&path).unwrap();
    Stepper::new().run(&mut resumed, 600).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(resumed.clock().step, 1000);
    assert!(resumed == straight, "resumed run differs from the uninterrupted one");
    assert_eq!(resumed.to_json().unwrap(), straight.to_json().unwrap());
}
