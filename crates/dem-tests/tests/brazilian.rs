//! The Brazilian test: the static stress at the centre of an intact elastic disk against
//! Hondros' solution, a dynamic run to the first drop that splits along the loading line,
//! and bad input.

use dem_pack::{pack, Assembly, PackSpec};
use dem_tests::brazilian::{disk, run_brazilian, static_centre_stress, BrazilianConfig};
use std::sync::OnceLock;

/// A 2 mm disk cut from a 2 x 2 mm specimen at resolution 4 (about 1,700 disks).
fn disk2mm() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| {
        let a = pack(&PackSpec { width: 2e-3, height: 2e-3, resolution: 4.0, seed: 3, ..Default::default() })
            .unwrap();
        disk(&a, 2e-3).unwrap()
    })
}

#[test]
fn the_static_stress_at_the_centre_is_hondros_value() {
    let d = disk2mm();
    // A central square 0.3 D wide, about twelve particles across: the Love-Weber average of
    // the bond and contact forces there against Hondros' field averaged over it (an
    // independent computation: about 0.87 x 2P/(pi D t)). Squares much smaller scatter by 10-20 %
    // with the local packing; larger ones average the field down further.
    let s = static_centre_stress(d, 1e4, 0.6e-3).unwrap();
    assert!(s.interactions > 500, "{} interactions in the square", s.interactions);
    assert!(s.hold_force < 1e-3 * s.load, "the held centre carries {:e} N", s.hold_force);
    let (hx, hy) = s.hondros_average;
    let ratio = s.sigma_xx / hx;
    assert!(
        (ratio - 1.0).abs() < 0.05,
        "sigma_xx {:e} Pa against Hondros' {hx:e} Pa over the square",
        s.sigma_xx
    );
    // The vertical stress: compressive, about three times as large.
    assert!((s.sigma_yy / hy - 1.0).abs() < 0.10, "sigma_yy {:e} Pa against {hy:e} Pa", s.sigma_yy);
}

#[test]
fn a_weak_disk_splits_along_its_loading_line() {
    let mut d = disk2mm().clone();
    let mut m = *d.world.material();
    m.bond.tensile_strength = 1e8;
    m.bond.cohesion = 1e8;
    d.world.set_material(m).unwrap();
    let cfg = BrazilianConfig { platen_speed: 0.1, sample_every: 20, ..BrazilianConfig::default() };
    let (r, _) = run_brazilian(&d, &cfg).unwrap();
    eprintln!(
        "peak {:e} N, sigma_t {:e} Pa, share {} centre {}",
        r.peak_load, r.tensile_strength, r.loading_line_share, r.centre_cracked
    );
    assert_eq!(r.stop, dem_tests::brazilian::BrazilianStop::Drop);
    assert!(r.tensile_strength > 0.0 && r.tensile_strength < 1e8, "{:e}", r.tensile_strength);
    assert!(r.split_through_centre(), "share {} centre {}", r.loading_line_share, r.centre_cracked);
}

#[test]
fn a_disk_too_small_or_too_large_is_refused_naming_the_field() {
    let a = pack(&PackSpec { width: 1e-3, height: 1e-3, resolution: 4.0, seed: 3, ..Default::default() })
        .unwrap();
    for bad in [-1.0, 0.0, f64::NAN, 2e-3, 1e-4] {
        let e = disk(&a, bad).unwrap_err().to_string();
        assert!(e.contains("diameter"), "{bad}: {e}");
    }
    let e = dem_tests::brazilian::BrazilianRun::new(
        &disk(&a, 1e-3).unwrap(),
        &BrazilianConfig { drop_fraction: 1.5, ..BrazilianConfig::default() },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("drop_fraction"), "{e}");
}
