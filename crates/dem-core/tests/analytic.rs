//! Analytic checks of the engine: a bonded pair's oscillation period, energy conservation of
//! an undamped bonded block, and the bending moment of a bonded column under end rotation.

mod common;

use dem_core::bond::BondSection;
use dem_core::{DVec2, DampingParams, Fixity, Material, Stepper, TimeStep, World, WorldConfig};

fn undamped(timestep: TimeStep) -> WorldConfig {
    WorldConfig { damping: DampingParams::NONE, timestep, ..WorldConfig::default() }
}

/// Times of upward zero crossings of a sampled signal, by linear interpolation.
fn upward_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    (1..y.len())
        .filter(|&k| y[k - 1] < 0.0 && y[k] >= 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (-y[k - 1]) / (y[k] - y[k - 1]))
        .collect()
}

#[test]
fn bonded_pair_oscillates_with_the_spring_mass_period() {
    let m = Material::table2();
    let r = 5e-6;
    let gap = 1e-7; // bonded (gap <= g) but never in contact at this amplitude
    let mass = m.density * std::f64::consts::PI * r * r;
    let s = BondSection::new(&m.bond, r, r, 1.0);
    let k = s.kn * s.area;
    let m_eff = 0.5 * mass;
    let period = 2.0 * std::f64::consts::PI * (m_eff / k).sqrt();
    // Leapfrog's period error is (w dt)^2 / 24: at dt = T/100 it is 1.6e-4, well inside 0.5 %.
    let dt = period / 100.0;
    let mut w = World::new(m, undamped(TimeStep::Fixed(dt))).unwrap();
    w.add_particle(DVec2::ZERO, r).unwrap();
    w.add_particle(DVec2::new(2.0 * r + gap, 0.0), r).unwrap();
    assert_eq!(w.install_bonds(), 1);
    w.set_velocity(1, DVec2::new(1e-3, 0.0)).unwrap();
    let mut st = Stepper::new();
    let d0 = 2.0 * r + gap;
    let (mut t, mut y) = (Vec::new(), Vec::new());
    for _ in 0..3000 {
        st.step(&mut w).unwrap();
        let p = w.particles().pos();
        t.push(w.clock().time);
        y.push(p[1].x - p[0].x - d0);
    }
    let c = upward_crossings(&t, &y);
    assert!(c.len() >= 20, "only {} crossings", c.len());
    let measured = (c[c.len() - 1] - c[0]) / (c.len() - 1) as f64;
    let err = (measured / period - 1.0).abs();
    assert!(err < 5e-3, "period {measured:e} vs analytic {period:e} ({:.3} %)", 100.0 * err);
}

#[test]
fn undamped_bonded_block_conserves_energy() {
    // Radii 0.45 s with 1 % jitter: gaps of ~0.08 s, so only bonds act (no friction).
    let mut w = common::lattice_world_with(12, 12, 11e-6, (0.9, 0.9), 0.01, 7, undamped(TimeStep::default()));
    common::shake(&mut w, 0.05, 8);
    let mut st = Stepper::new();
    let total = |w: &World| {
        let e = w.energies();
        e.kinetic + e.bond_strain + e.contact_strain
    };
    let mut series = Vec::new();
    for _ in 0..10_000 {
        st.step(&mut w).unwrap();
        series.push(total(&w));
    }
    assert_eq!(w.contact_count(), 0, "the test needs a contact-free block");
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (first, last) = (mean(&series[..1000]), mean(&series[9000..]));
    let drift = (last / first - 1.0).abs();
    assert!(drift < 1e-3, "energy drift {:.4} % over 10^4 steps", 100.0 * drift);
    // And the energy really moves between kinetic and strain (the test is not vacuous).
    assert!(w.energies().bond_strain > 0.1 * first);
}

#[test]
fn bonded_column_under_end_rotation_gives_kn_i_theta() {
    let m = Material::table2();
    let r = 5e-6;
    let n = 5;
    let gap = 1e-7;
    let cfg = WorldConfig { damping: DampingParams::QUASI_STATIC, ..WorldConfig::default() };
    let mut w = World::new(m, cfg).unwrap();
    for k in 0..n {
        w.add_particle(DVec2::new(k as f64 * (2.0 * r + gap), 0.0), r).unwrap();
    }
    assert_eq!(w.install_bonds(), n - 1);
    w.set_fixity(0, Fixity::ALL).unwrap();
    w.set_fixity(n - 1, Fixity::ROTATION).unwrap();
    let theta = 1e-4;
    let ramp = 2000u64;
    let mut st = Stepper::new();
    st.step(&mut w).unwrap(); // sets dt
    let dt = w.clock().dt;
    w.set_omega(n - 1, theta / (ramp as f64 * dt)).unwrap();
    st.run(&mut w, ramp).unwrap();
    w.set_omega(n - 1, 0.0).unwrap();
    st.run(&mut w, 60_000).unwrap();
    let rotated = w.particles().angle()[n - 1];
    approx::assert_relative_eq!(rotated, theta, max_relative = 1e-9);
    let s = BondSection::new(&m.bond, r, r, 1.0);
    let expected = s.kn * s.inertia * theta / (n - 1) as f64;
    for b in w.bonds() {
        let err = (b.moment.abs() / expected - 1.0).abs();
        assert!(err < 5e-3, "bond {}-{} moment {:e} vs kn I theta/(n-1) = {expected:e}", b.i, b.j, b.moment);
    }
    // The reaction at the clamped end is the same moment.
    let reaction = w.particles().moment()[0].abs();
    assert!((reaction / expected - 1.0).abs() < 5e-3, "reaction {reaction:e} vs {expected:e}");
}
