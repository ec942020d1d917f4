//! Direct tension on a coarse bar with weak bonds: the dynamic modulus in tension against a
//! static solve of the same bar with the same grips, a brittle drop after the peak, and bad
//! settings.

use dem_core::{DVec2, Fixity};
use dem_pack::{pack, Assembly, PackSpec};
use dem_static::{Load, ParticleDisplacement, StaticOptions, StaticRun};
use dem_tests::tension::{run_tension, TensionConfig, TensionRun, TensionStop};
use std::sync::OnceLock;

/// 1 x 2 mm at resolution 4 with bonds of 100 MPa.
fn bar() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| {
        let mut a =
            pack(&PackSpec { width: 1e-3, height: 2e-3, resolution: 4.0, seed: 5, ..Default::default() })
                .unwrap();
        let mut m = *a.world.material();
        m.bond.tensile_strength = 1e8;
        m.bond.cohesion = 1e8;
        a.world.set_material(m).unwrap();
        a
    })
}

#[test]
fn the_tension_modulus_matches_a_static_solve_of_the_same_grips() {
    let cfg = TensionConfig { grip_speed: 0.02, sample_every: 20, ..TensionConfig::default() };
    let (r, _) = run_tension(bar(), &cfg).unwrap();
    assert_eq!(r.stop, TensionStop::Drop);
    let e_dynamic = r.youngs_modulus.unwrap();
    // Static: the same grips held and pulled apart by two small displacements; the modulus
    // from the difference of the two (the specimen's residual forces cancel).
    let run = TensionRun::new(bar(), &cfg).unwrap();
    let world = run.world;
    let (bottom, top) = run.grips;
    let (w, gauge) = run.size;
    let held: Vec<(usize, Fixity)> = bottom.iter().chain(&top).map(|&k| (k, Fixity::ALL)).collect();
    let stress_at = |delta: f64| {
        let options =
            StaticOptions { floating: dem_static::FloatingPolicy::Hold, ..StaticOptions::default() };
        let mut solve = StaticRun::new(&world, options, &held).unwrap();
        let moves = bottom
            .iter()
            .map(|&k| (k, -delta))
            .chain(top.iter().map(|&k| (k, delta)))
            .map(|(k, d)| ParticleDisplacement {
                particle: k,
                displacement: DVec2::new(0.0, d),
                rotation: 0.0,
            })
            .collect();
        solve.solve(&Load { particle_displacement: moves, ..Load::default() }).unwrap();
        let pull: f64 = top.iter().map(|&k| solve.internal_force(k).0.y).sum();
        -pull / (w * world.config().thickness)
    };
    // Strains 2e-5 and 6e-5, inside the dynamic fit window (10-50 % of a peak near 1.7e-4):
    // contacts that carried the residual compression open as the strain grows, so the
    // modulus softens along the curve and must be compared over the same strains.
    let (d1, d2) = (1e-5 * gauge, 3e-5 * gauge);
    let e_static = (stress_at(d2) - stress_at(d1)) / (2.0 * (d2 - d1) / gauge);
    let diff = e_dynamic / e_static - 1.0;
    assert!(
        diff.abs() < 0.03,
        "E in tension: dynamic {e_dynamic:e}, static {e_static:e} ({:.1} %)",
        100.0 * diff
    );
    assert!(r.tensile_strength > 1e6 && r.tensile_strength < 1e8, "{:e}", r.tensile_strength);
}

#[test]
fn bad_tension_settings_are_refused_naming_the_field() {
    for (cfg, field) in [
        (TensionConfig { grip_speed: 0.0, ..TensionConfig::default() }, "grip_speed"),
        (TensionConfig { grip_fraction: 0.5, ..TensionConfig::default() }, "grip_fraction"),
        (TensionConfig { drop_fraction: 1.0, ..TensionConfig::default() }, "drop_fraction"),
        (TensionConfig { strain_cap: f64::NAN, ..TensionConfig::default() }, "strain_cap"),
    ] {
        let e = TensionRun::new(bar(), &cfg).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
