//! Property tests of the lab tests' settings and the calibration inputs over wild values
//! (NaN, infinities, negatives, extremes): `UcsConfig` and `BendConfig` validate exactly when
//! every field is in range, else name the field, value and range; calibration targets and
//! free variables are accepted only when usable and their errors name the key or variable
//! and the bound; a targets or free-variable document of any shape parses or is refused,
//! never a panic. Cases: proptest's default (256, or `PROPTEST_CASES`).

use dem_core::Material;
use dem_tests::bending::BendConfig;
use dem_tests::calibrate::{FreeVariable, MacroProperty, MicroParam, Target, TargetSpec};
use dem_tests::ucs::{ModulusWindow, StopRule, UcsConfig};
use dem_tests::LabError;
use proptest::prelude::*;
use std::collections::BTreeMap;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(1.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        0.0..1.0f64,
        (-12.0..13.0f64).prop_map(|e| 10f64.powf(e)),
        any::<f64>(),
    ]
}

/// Replaces each slot by a wild value with probability 1/3.
fn spoil<const N: usize>(slots: [&mut f64; N], with: &[Option<f64>]) {
    for (slot, x) in slots.into_iter().zip(with) {
        if let Some(x) = x {
            *slot = *x;
        }
    }
}

fn maybe() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![2 => Just(None), 1 => wild().prop_map(Some)]
}

/// The field of an `InvalidParameter` error (with the field and range in its text), or
/// `"engine"` for a damping error passed on from dem-core.
fn field_of(e: &LabError) -> &'static str {
    let text = e.to_string();
    match e {
        LabError::InvalidParameter { field, allowed, .. } => {
            assert!(text.contains(field) && text.contains(allowed), "{text}");
            field
        }
        LabError::Engine(dem_core::CoreError::InvalidParameter { field, .. }) => {
            assert!(text.contains(field) && text.contains("allowed"), "{text}");
            field
        }
        other => panic!("unexpected {other:?}"),
    }
}

fn fin(x: f64) -> bool {
    x.is_finite()
}

fn first_bad_ucs_field(c: &UcsConfig) -> Option<&'static str> {
    let (stop_a, stop_b) = match c.stop {
        StopRule::PostPeak { fraction, strain_cap } => (
            ("stop.fraction", fraction > 0.0 && fraction < 1.0),
            ("stop.strain_cap", strain_cap > 0.0 && strain_cap < 0.5),
        ),
        StopRule::Strain(e) => (("stop.strain", e > 0.0 && e < 0.5), ("stop.strain", true)),
    };
    let (lo, hi) = match c.modulus_window {
        ModulusWindow::PeakFraction(lo, hi) | ModulusWindow::Strain(lo, hi) => (lo, hi),
    };
    let d = c.damping;
    [
        ("platen_speed", fin(c.platen_speed) && c.platen_speed > 0.0),
        ("platen_friction", fin(c.platen_friction) && c.platen_friction >= 0.0),
        (
            "crack_initiation_fraction",
            c.crack_initiation_fraction > 0.0 && c.crack_initiation_fraction <= 1.0,
        ),
        ("damping.local", fin(d.local) && d.local >= 0.0 && d.local <= 1.0 - 1e-12),
        ("damping.viscous", fin(d.viscous) && d.viscous >= 0.0),
        stop_a,
        stop_b,
        ("modulus_window.lo", fin(lo) && lo >= 0.0),
        ("modulus_window.hi", fin(hi) && hi > lo),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f)
}

fn first_bad_bend_field(c: &BendConfig) -> Option<&'static str> {
    let d = c.damping;
    [
        ("pin_speed", fin(c.pin_speed) && c.pin_speed > 0.0),
        ("span", fin(c.span) && c.span > 0.0),
        ("contact_friction", fin(c.contact_friction) && c.contact_friction >= 0.0),
        ("post_peak_fraction", c.post_peak_fraction > 0.0 && c.post_peak_fraction < 1.0),
        ("deflection_cap", fin(c.deflection_cap) && c.deflection_cap > 0.0),
        ("notch_depth", fin(c.notch_depth) && c.notch_depth >= 0.0),
        ("notch_width", fin(c.notch_width) && c.notch_width >= 0.0),
        ("damping.local", fin(d.local) && d.local >= 0.0 && d.local <= 1.0 - 1e-12),
        ("damping.viscous", fin(d.viscous) && d.viscous >= 0.0),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f)
}

const PARAMS: [MicroParam; 9] = [
    MicroParam::ContactModulus,
    MicroParam::ContactStiffnessRatio,
    MicroParam::ContactFriction,
    MicroParam::BondModulus,
    MicroParam::BondStiffnessRatio,
    MicroParam::TensileStrength,
    MicroParam::Cohesion,
    MicroParam::FrictionAngle,
    MicroParam::RadiusMultiplier,
];

/// A short JSON-ish text: fragments of the real documents glued at random.
fn jsonish() -> impl Strategy<Value = String> {
    let piece = prop_oneof![
        Just("{".to_string()),
        Just("}".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just(",".to_string()),
        Just(":".to_string()),
        Just("\"E_GPa\"".to_string()),
        Just("\"nu\"".to_string()),
        Just("\"value\"".to_string()),
        Just("\"rel_tol\"".to_string()),
        Just("\"abs_tol\"".to_string()),
        Just("\"name\"".to_string()),
        Just("\"params\"".to_string()),
        Just("\"bond.emod\"".to_string()),
        Just("\"min\"".to_string()),
        Just("\"max\"".to_string()),
        Just("1e999".to_string()),
        Just("-0".to_string()),
        Just("null".to_string()),
        "[ -~]{0,6}",
        any::<i64>().prop_map(|x| x.to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
    ];
    proptest::collection::vec(piece, 0..24).prop_map(|v| v.concat())
}

proptest! {
    #[test]
    fn ucs_config_validates_exactly_the_documented_ranges(
        v in proptest::collection::vec(maybe(), 8), strain_rule in any::<bool>(), by_strain in any::<bool>()
    ) {
        let mut c = UcsConfig::default();
        let (mut a, mut b) = (0.8, 0.02);
        let (mut lo, mut hi) = (0.1, 0.5);
        spoil(
            [&mut c.platen_speed, &mut c.platen_friction, &mut c.crack_initiation_fraction,
             &mut c.damping.local, &mut c.damping.viscous, &mut a, &mut b, &mut lo],
            &v,
        );
        if v[7].is_some() {
            hi = v[7].unwrap() + v[0].unwrap_or(0.2);
        }
        c.stop = if strain_rule { StopRule::Strain(a) } else { StopRule::PostPeak { fraction: a, strain_cap: b } };
        c.modulus_window = if by_strain { ModulusWindow::Strain(lo, hi) } else { ModulusWindow::PeakFraction(lo, hi) };
        match (c.validate(), first_bad_ucs_field(&c)) {
            (Ok(()), None) => {}
            (Err(e), Some(f)) => prop_assert_eq!(field_of(&e), f),
            (r, f) => prop_assert!(false, "validate gave {:?}, expected bad field {:?}", r, f),
        }
    }

    #[test]
    fn bend_config_validates_exactly_the_documented_ranges(v in proptest::collection::vec(maybe(), 9)) {
        let mut c = BendConfig::default();
        spoil(
            [&mut c.pin_speed, &mut c.span, &mut c.contact_friction, &mut c.post_peak_fraction,
             &mut c.deflection_cap, &mut c.notch_depth, &mut c.notch_width, &mut c.damping.local,
             &mut c.damping.viscous],
            &v,
        );
        match (c.validate(), first_bad_bend_field(&c)) {
            (Ok(()), None) => {}
            (Err(e), Some(f)) => prop_assert_eq!(field_of(&e), f),
            (r, f) => prop_assert!(false, "validate gave {:?}, expected bad field {:?}", r, f),
        }
    }

    #[test]
    fn targets_are_accepted_only_when_usable(
        k in 0usize..5, value in wild(), rel in prop::option::of(wild()), abs in prop::option::of(wild())
    ) {
        let props = [MacroProperty::YoungsModulus, MacroProperty::PoissonRatio, MacroProperty::CompressiveStrength,
                     MacroProperty::BendingStrength, MacroProperty::Toughness];
        let p = props[k];
        match Target::from_spec(p, &TargetSpec { value, rel_tol: rel, abs_tol: abs }) {
            Ok(t) => {
                prop_assert!(t.value.is_finite() && t.tolerance.is_finite() && t.tolerance > 0.0);
                prop_assert!(!p.logarithmic() || t.value > 0.0);
                // Residuals of a target are finite for a finite positive measurement.
                prop_assert!(t.residual(t.value).abs() < 1e-9);
            }
            Err(e) => prop_assert!(e.to_string().contains(p.key()), "{}", e),
        }
    }

    #[test]
    fn free_variables_are_accepted_only_with_valid_bounds(
        picks in proptest::collection::vec(0usize..9, 0..3), min in wild(), max in wild()
    ) {
        let start = Material::table2();
        let v = FreeVariable { name: "v".into(), params: picks.iter().map(|&k| PARAMS[k]).collect(), min, max };
        match v.validate(&start) {
            Ok(()) => {
                prop_assert!(min.is_finite() && max.is_finite() && min < max);
                for bound in [min, max] {
                    let mut m = start;
                    v.apply(&mut m, &start, bound);
                    prop_assert!(m.validate().is_ok(), "bound {} gives {:?}", bound, m.validate());
                    let z = v.to_coordinate(bound);
                    prop_assert!(z.is_finite(), "coordinate of {} is {}", bound, z);
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("free variable 'v'"), "{}", e),
        }
    }

    #[test]
    fn target_and_free_variable_documents_parse_or_are_refused(text in jsonish()) {
        if let Ok(specs) = serde_json::from_str::<BTreeMap<MacroProperty, TargetSpec>>(&text) {
            let _ = dem_tests::calibrate::targets_from_specs(&specs);
        }
        if let Ok(vars) = serde_json::from_str::<Vec<FreeVariable>>(&text) {
            for v in vars {
                let _ = v.validate(&Material::table2());
            }
        }
    }
}
