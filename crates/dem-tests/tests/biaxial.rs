//! Biaxial (confined) compression on a coarse specimen with weak bonds: the servo walls hold
//! the confining stress up to the peak, no confinement reads the UCS test's peak, and
//! confinement strengthens the specimen.

use dem_pack::{pack, Assembly, PackSpec};
use dem_tests::ucs::{run_ucs, Confinement, UcsConfig, UcsResult, UcsStop};
use std::sync::OnceLock;

/// 1 x 2 mm at resolution 4 with weak bonds (tensile strength and cohesion 100 MPa): the
/// whole curve takes a few thousand steps.
fn weak() -> &'static Assembly {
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

fn loading(confinement: Option<Confinement>) -> UcsConfig {
    UcsConfig { platen_speed: 0.25, ramp_steps: 500, sample_every: 20, confinement, ..UcsConfig::default() }
}

fn peak_index(r: &UcsResult) -> usize {
    let peak = r.properties.peak_stress;
    r.samples.iter().position(|s| s.axial_stress == peak).unwrap()
}

#[test]
fn the_servo_walls_hold_the_confining_stress_up_to_the_peak() {
    let sigma3 = 20e6;
    let r = run_ucs(weak(), &loading(Some(Confinement::at(sigma3)))).unwrap();
    assert_eq!(r.stop, UcsStop::PostPeak);
    assert!(r.confining_steps > 0);
    assert_eq!(r.lateral_stress.len(), r.samples.len());
    let k = peak_index(&r);
    // After the start-up ramp, the sides stay within 1 % of sigma_3 up to the peak.
    let settled = r.samples.iter().position(|s| s.step > 2 * r.period_steps.max(500)).unwrap();
    assert!(settled < k, "the peak comes after the ramp ({settled} < {k})");
    for (i, &(left, right)) in r.lateral_stress.iter().enumerate().take(k + 1).skip(settled) {
        for s in [left, right] {
            assert!((s / sigma3 - 1.0).abs() < 0.01, "sample {i}: lateral stress {s:e} against {sigma3:e}");
        }
    }
    // The confined specimen is stronger than the unconfined one.
    let free = run_ucs(weak(), &loading(None)).unwrap();
    assert!(
        r.properties.peak_stress > free.properties.peak_stress + 0.5 * sigma3,
        "confined peak {:e} against unconfined {:e}",
        r.properties.peak_stress,
        free.properties.peak_stress
    );
}

#[test]
fn no_confinement_reads_the_ucs_peak() {
    let free = run_ucs(weak(), &loading(None)).unwrap();
    let zero = run_ucs(weak(), &loading(Some(Confinement::at(0.0)))).unwrap();
    let (a, b) = (free.properties.peak_stress, zero.properties.peak_stress);
    assert!((b / a - 1.0).abs() < 0.05, "sigma_3 = 0 peak {b:e} against UCS {a:e}");
    // The sides carry (almost) nothing.
    let k = peak_index(&zero);
    let most = zero.lateral_stress[..=k].iter().map(|s| s.0.max(s.1)).fold(0.0, f64::max);
    assert!(most < 0.02 * b, "side stress up to {most:e} Pa at a peak of {b:e}");
}

#[test]
fn bad_confinement_is_refused_naming_the_field() {
    for (c, field) in [
        (Confinement { stress: -1e6, ..Confinement::at(0.0) }, "confinement.stress"),
        (Confinement { stress: f64::INFINITY, ..Confinement::at(0.0) }, "confinement.stress"),
        (Confinement { relaxation: 1.5, ..Confinement::at(1e6) }, "confinement.relaxation"),
        (Confinement { max_speed: 0.0, ..Confinement::at(1e6) }, "confinement.max_speed"),
        (Confinement { tolerance: 0.0, ..Confinement::at(1e6) }, "confinement.tolerance"),
    ] {
        let e = run_ucs(weak(), &loading(Some(c))).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
}
