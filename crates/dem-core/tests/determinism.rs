//! Bit-identical results for any rayon thread count, checkpoint/reload continuity, and the
//! engine's arithmetic pinned by a digest of the state after a fixed run.

mod common;

use dem_core::{CoreError, DVec2, DampingParams, Fixity, Stepper, Wall, World, WorldConfig};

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

/// FNV-1a (64 bit) over the bit patterns of the dynamic state: particles, bonds, pair shear
/// forces, walls and the crack list. Independent of the serialised format.
fn state_digest(w: &World) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    let p = w.particles();
    for k in 0..p.len() {
        for x in [p.pos()[k].x, p.pos()[k].y, p.vel()[k].x, p.vel()[k].y, p.angle()[k], p.omega()[k]] {
            eat(x.to_bits());
        }
        for x in [p.force()[k].x, p.force()[k].y, p.moment()[k]] {
            eat(x.to_bits());
        }
    }
    for b in w.bonds() {
        for x in [b.normal, b.shear, b.moment] {
            eat(x.to_bits());
        }
        eat(u64::from(b.broken));
    }
    for c in w.pairs() {
        eat(u64::from(c.i()) << 32 | u64::from(c.j()));
        eat(c.shear().to_bits());
    }
    for wall in w.walls() {
        for x in [wall.force.x, wall.force.y, wall.displacement.y, wall.work] {
            eat(x.to_bits());
        }
    }
    for e in w.cracks() {
        eat(u64::from(e.bond) << 32 | e.step);
    }
    h
}

/// The engine's arithmetic, pinned. Every cached study run (`results/`) assumes that the same
/// inputs give the same bits as when it was computed, and a user who depends on `dem-core`
/// gets the same trajectories from one release to the next. A change that moves a single
/// rounding (reordered sums, a reciprocal instead of a division, FMA) changes this digest.
/// If such a change is intended: bump `RESULTS_REVISION` (`crates/dem-study/src/fingerprint.rs`) so
/// the study caches recompute, say so in `docs/model.md`, and pin the new digest here.
#[test]
fn state_digest_after_1000_steps_is_pinned() {
    let mut w = specimen();
    Stepper::new().run(&mut w, 1000).unwrap();
    assert!(w.cracks().len() > 10, "the run should break bonds: {}", w.cracks().len());
    assert!(w.contact_count() > 0, "the run should have contacts");
    let digest = state_digest(&w);
    assert_eq!(
        digest,
        0xa904_a2a8_7c6e_3fda,
        "state digest {digest:#018x} after 1000 steps ({} cracks)",
        w.cracks().len()
    );
}

/// The AVX2 pair loop and integration (taken where the CPU has AVX2, the contacts are
/// undamped and FIRE is off) and the scalar ones give the same bits, breaks of both modes
/// included.
#[test]
fn simd_and_scalar_pair_loops_agree_bit_for_bit() {
    let mut fast = specimen();
    let mut plain = specimen();
    Stepper::new().run(&mut fast, 1000).unwrap();
    Stepper::scalar().run(&mut plain, 1000).unwrap();
    let (tensile, shear) = plain.broken_counts();
    assert!(tensile > 0 && shear > 0, "both failure modes should occur: {tensile} tensile, {shear} shear");
    assert_eq!(state_digest(&fast), state_digest(&plain));
    assert_eq!(fast.to_json().unwrap(), plain.to_json().unwrap());
}

/// The same with viscous as well as local damping gravity, fixed particles (each fixity kind)
/// and a particle that runs away after 300 steps: the fault names the same step, particle and
/// quantity, and the states up to it are identical.
#[test]
fn simd_and_scalar_agree_with_fixities_viscous_damping_and_a_fault() {
    let build = || {
        let mut w = specimen();
        let mut config = *w.config();
        config.damping = DampingParams { local: 0.5, viscous: 2.0e4 };
        config.gravity = DVec2::new(0.0, -9.81e6);
        w.set_config(config).unwrap();
        for (k, f) in
            [(5, Fixity::X), (6, Fixity::Y), (7, Fixity::ROTATION), (1201, Fixity::ALL), (1202, Fixity::X)]
        {
            w.set_fixity(k, f).unwrap();
        }
        w
    };
    let (mut fast, mut plain) = (build(), build());
    let (mut sf, mut sp) = (Stepper::new(), Stepper::scalar());
    sf.run(&mut fast, 300).unwrap();
    sp.run(&mut plain, 300).unwrap();
    assert_eq!(fast.to_json().unwrap(), plain.to_json().unwrap());
    fast.set_velocity(1500, DVec2::new(3e4, 0.0)).unwrap();
    plain.set_velocity(1500, DVec2::new(3e4, 0.0)).unwrap();
    let ef = sf.run(&mut fast, 10).unwrap_err();
    let ep = sp.run(&mut plain, 10).unwrap_err();
    assert!(matches!(ef, CoreError::Runaway { particle: 1500, .. }), "{ef:?}");
    assert_eq!(format!("{ef:?}"), format!("{ep:?}"));
}

/// FIRE steps (specimen genesis) through the AVX2 and the scalar integration: same bits.
#[test]
fn simd_and_scalar_agree_under_fire() {
    let build = || {
        let mut w = specimen();
        for (k, f) in [(5, Fixity::X), (6, Fixity::Y), (1201, Fixity::ALL)] {
            w.set_fixity(k, f).unwrap();
        }
        w
    };
    let (mut fast, mut plain) = (build(), build());
    let (mut ff, mut fp) = (dem_core::Fire::default(), dem_core::Fire::default());
    let (mut sf, mut sp) = (Stepper::new(), Stepper::scalar());
    for _ in 0..400 {
        sf.step_fire(&mut fast, &mut ff).unwrap();
        sp.step_fire(&mut plain, &mut fp).unwrap();
    }
    assert!(ff.restarts > 0, "the run should restart FIRE at least once");
    assert_eq!(ff, fp);
    assert_eq!(fast.to_json().unwrap(), plain.to_json().unwrap());
}
