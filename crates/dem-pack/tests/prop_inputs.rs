//! Property tests of dem-pack's inputs: a [`PackSpec`] with wild values (NaN, infinities,
//! negatives, extremes) validates exactly when every field is in its documented range, else
//! the error names the field, value and range; an assembly file cut short or with one byte
//! changed is refused naming the file. Cases: proptest's default (256, or `PROPTEST_CASES`),
//! a quarter of it for the file property.

use dem_pack::{pack, Assembly, PackError, PackSpec};
use proptest::prelude::*;
use std::sync::OnceLock;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        (-12.0..2.0f64).prop_map(|e| 10f64.powf(e)),
        any::<f64>(),
    ]
}

/// A small valid request (0.5 x 0.5 mm at resolution 4) with each field replaced by a wild
/// value with probability 1/3.
fn spec() -> impl Strategy<Value = PackSpec> {
    let f = || prop_oneof![2 => Just(None), 1 => wild().prop_map(Some)];
    (proptest::collection::vec(f(), 14), any::<u8>()).prop_map(|(v, g)| {
        let mut s = PackSpec { width: 0.5e-3, height: 0.5e-3, resolution: 4.0, ..PackSpec::default() };
        let slots: [&mut f64; 14] = [
            &mut s.width,
            &mut s.height,
            &mut s.r_min,
            &mut s.radius_ratio,
            &mut s.resolution,
            &mut s.porosity,
            &mut s.isotropic_stress,
            &mut s.control.initial_fraction,
            &mut s.control.equilibrium_ratio,
            &mut s.control.stress_tolerance,
            &mut s.control.overcompression,
            &mut s.control.friction,
            &mut s.control.timestep_safety,
            &mut s.control.skin_fraction,
        ];
        for (slot, x) in slots.into_iter().zip(v) {
            if let Some(x) = x {
                *slot = x;
            }
        }
        s.control.growth_steps = g as u64;
        s
    })
}

fn fin(x: f64) -> bool {
    x.is_finite()
}

/// The first field out of its documented range, in check order.
fn first_bad_field(s: &PackSpec) -> Option<&'static str> {
    let c = &s.control;
    let d = 2.0 * (s.r_min * s.resolution * s.radius_ratio);
    let small = s.width.min(s.height);
    let count =
        s.width * s.height * (1.0 - s.porosity) / (std::f64::consts::PI * (s.r_min * s.resolution).powi(2));
    [
        ("width", fin(s.width) && s.width > 0.0),
        ("height", fin(s.height) && s.height > 0.0),
        ("r_min", fin(s.r_min) && s.r_min > 0.0),
        ("radius_ratio", fin(s.radius_ratio) && s.radius_ratio >= 1.0),
        ("resolution", fin(s.resolution) && s.resolution > 0.0),
        ("porosity", (0.1..0.6).contains(&s.porosity)),
        ("isotropic_stress", fin(s.isotropic_stress) && s.isotropic_stress >= 0.0),
        ("width/height", fin(small) && small >= 5.0 * d),
        ("particle_count", fin(count) && count <= dem_pack::spec::MAX_PARTICLES),
        ("control.initial_fraction", (0.05..=0.5).contains(&c.initial_fraction)),
        ("control.equilibrium_ratio", fin(c.equilibrium_ratio) && c.equilibrium_ratio > 0.0),
        ("control.stress_tolerance", fin(c.stress_tolerance) && c.stress_tolerance > 0.0),
        ("control.overcompression", (0.0..=0.15).contains(&c.overcompression)),
        ("control.friction", fin(c.friction) && c.friction >= 0.0),
        ("control.growth_steps", c.growth_steps >= 10),
        ("control.timestep_safety", c.timestep_safety > 0.0 && c.timestep_safety <= 1.0),
        ("control.skin_fraction", c.skin_fraction > 0.0 && c.skin_fraction <= 2.0),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f)
}

/// A packed 0.5 x 0.5 mm specimen, saved once: the file's bytes.
fn saved() -> &'static Vec<u8> {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let a = pack(&PackSpec { width: 0.5e-3, height: 0.5e-3, resolution: 4.0, ..PackSpec::default() })
            .unwrap();
        let path = std::env::temp_dir().join(format!("dem-pack-prop-{}.json", std::process::id()));
        a.save(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        bytes
    })
}

proptest! {
    #[test]
    fn pack_spec_validates_exactly_the_documented_ranges(s in spec()) {
        match (s.validate(), first_bad_field(&s)) {
            (Ok(()), None) => {}
            (Err(e @ PackError::InvalidParameter { .. }), Some(expected)) => {
                let PackError::InvalidParameter { field, ref allowed, .. } = e else { unreachable!() };
                prop_assert_eq!(field, expected);
                let text = e.to_string();
                prop_assert!(text.contains(field) && text.contains(allowed.as_str()), "{}", text);
            }
            (r, expected) => prop_assert!(false, "validate gave {:?}, expected bad field {:?}", r, expected),
        }
    }

    #[test]
    fn material_errors_of_a_pack_spec_name_the_material_field(x in wild()) {
        let mut s = PackSpec::default();
        s.material.bond.moment_factor = x;
        let ok = x.is_finite() && (0.0..=1.0).contains(&x);
        match s.validate() {
            Ok(()) => prop_assert!(ok),
            Err(e) => prop_assert!(!ok && e.to_string().contains("bond.moment_factor"), "{}", e),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: ProptestConfig::default().cases / 4, ..ProptestConfig::default() })]

    #[test]
    fn damaged_assembly_files_are_refused(at in any::<prop::sample::Index>(), byte in any::<u8>(), cut in any::<bool>()) {
        let mut bytes = saved().clone();
        let k = at.index(bytes.len());
        if cut {
            bytes.truncate(k);
        } else {
            prop_assume!(bytes[k] != byte);
            bytes[k] = byte;
        }
        let path = std::env::temp_dir().join(format!("dem-pack-prop-damaged-{}.json", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        match Assembly::load(&path) {
            Ok(_) => prop_assert!(false, "a damaged assembly file was read as complete"),
            Err(e) => prop_assert!(e.to_string().contains(&path.display().to_string()), "{}", e),
        }
    }
}
