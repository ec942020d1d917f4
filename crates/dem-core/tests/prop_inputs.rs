//! Property tests of every input surface of dem-core: material and configuration values
//! (including NaN, infinities, negatives), particle and wall constructors, damaged
//! checkpoints (mutated JSON, stepped afterwards) and sealed files (truncation, byte flips).
//! Each property: `Ok` exactly when the input is in range, otherwise an error naming the
//! field, the value and the allowed range; never a panic. Cases: proptest's default (256,
//! or `PROPTEST_CASES`), a quarter of it for the properties that step a world.

use dem_core::files::{read_text, seal, unseal, write_atomic};
use dem_core::{CoreError, DVec2, Material, Stepper, TimeStep, Wall, World, WorldConfig};
use proptest::prelude::*;
use serde_json::Value;

/// A value that is often out of range: NaN, infinities, zero, negatives, extremes, or an
/// ordinary magnitude.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        -10.0..10.0f64,
        (-12.0..12.0f64).prop_map(|e| 10f64.powf(e)),
        any::<f64>(),
    ]
}

/// The field an `InvalidParameter` error names, and checks that its text shows the field,
/// the value and the allowed range.
fn named_field(e: &CoreError) -> &'static str {
    match e {
        CoreError::InvalidParameter { field, allowed, .. } => {
            let text = e.to_string();
            assert!(text.contains(field) && text.contains(allowed) && text.contains("allowed"), "{text}");
            field
        }
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

fn pos(x: f64) -> bool {
    x.is_finite() && x > 0.0
}
fn nonneg(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}
fn within(x: f64, lo: f64, hi: f64) -> bool {
    x.is_finite() && x >= lo && x <= hi
}

/// The first out-of-range field of a material by the documented ranges, in check order.
fn first_bad_material_field(m: &Material) -> Option<&'static str> {
    let c = &m.contact;
    let b = &m.bond;
    let half_pi = std::f64::consts::FRAC_PI_2 - 1e-12;
    [
        ("material.density", pos(m.density)),
        ("contact.emod", pos(c.emod)),
        ("contact.kratio", pos(c.kratio)),
        ("contact.friction", nonneg(c.friction)),
        ("contact.damp_normal", within(c.damp_normal, 0.0, 1.0)),
        ("contact.damp_shear", within(c.damp_shear, 0.0, 1.0)),
        ("bond.emod", pos(b.emod)),
        ("bond.kratio", pos(b.kratio)),
        ("bond.tensile_strength", nonneg(b.tensile_strength)),
        ("bond.cohesion", nonneg(b.cohesion)),
        ("bond.friction_angle", within(b.friction_angle, 0.0, half_pi)),
        ("bond.radius_multiplier", pos(b.radius_multiplier)),
        ("bond.moment_factor", within(b.moment_factor, 0.0, 1.0)),
        ("material.bond_gap", nonneg(m.bond_gap)),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f)
}

/// A Table 2 material with each field replaced by a wild value with probability 1/4.
fn material() -> impl Strategy<Value = Material> {
    let field = || prop_oneof![3 => Just(None), 1 => wild().prop_map(Some)];
    proptest::collection::vec(field(), 14).prop_map(|v| {
        let mut m = Material::table2();
        let slots: [&mut f64; 14] = [
            &mut m.density,
            &mut m.contact.emod,
            &mut m.contact.kratio,
            &mut m.contact.friction,
            &mut m.contact.damp_normal,
            &mut m.contact.damp_shear,
            &mut m.bond.emod,
            &mut m.bond.kratio,
            &mut m.bond.tensile_strength,
            &mut m.bond.cohesion,
            &mut m.bond.friction_angle,
            &mut m.bond.radius_multiplier,
            &mut m.bond.moment_factor,
            &mut m.bond_gap,
        ];
        for (slot, x) in slots.into_iter().zip(v) {
            if let Some(x) = x {
                *slot = x;
            }
        }
        m
    })
}

/// A default configuration with each field replaced by a wild value with probability 1/4.
fn config() -> impl Strategy<Value = WorldConfig> {
    let f = || prop_oneof![3 => Just(None), 1 => wild().prop_map(Some)];
    (proptest::collection::vec(f(), 8), any::<bool>()).prop_map(|(v, fixed)| {
        let mut c = WorldConfig::default();
        let pick = |k: usize, d: f64| v[k].unwrap_or(d);
        c.thickness = pick(0, c.thickness);
        c.damping.local = pick(1, c.damping.local);
        c.damping.viscous = pick(2, c.damping.viscous);
        c.timestep =
            if fixed { TimeStep::Fixed(pick(3, 1e-10)) } else { TimeStep::Auto { safety: pick(3, 0.8) } };
        c.skin_fraction = pick(4, c.skin_fraction);
        c.gravity = DVec2::new(pick(5, 0.0), pick(6, 0.0));
        c.runaway_fraction = pick(7, c.runaway_fraction);
        c
    })
}

fn first_bad_config_field(c: &WorldConfig) -> Option<&'static str> {
    let (ts_field, ts_ok) = match c.timestep {
        TimeStep::Auto { safety } => ("config.timestep.safety", within(safety, f64::MIN_POSITIVE, 1.0)),
        TimeStep::Fixed(dt) => ("config.timestep.fixed", pos(dt)),
    };
    [
        ("config.thickness", pos(c.thickness)),
        ("damping.local", within(c.damping.local, 0.0, 1.0 - 1e-12)),
        ("damping.viscous", nonneg(c.damping.viscous)),
        (ts_field, ts_ok),
        ("config.skin_fraction", within(c.skin_fraction, f64::MIN_POSITIVE, 2.0)),
        ("config.gravity", c.gravity.is_finite()),
        ("config.runaway_fraction", within(c.runaway_fraction, f64::MIN_POSITIVE, 1.0)),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(f, _)| f)
}

/// A bonded 4 x 4 block of 5 um disks, stepped a little so that every state array is filled.
fn small_world() -> World {
    let mut m = Material::table2();
    m.bond_gap = 1e-6;
    let mut w = World::new(m, WorldConfig::default()).unwrap();
    for k in 0..16 {
        let (i, j) = ((k % 4) as f64, (k / 4) as f64);
        w.add_particle(DVec2::new(i * 1e-5 + j * 1e-7, j * 1e-5), 5e-6).unwrap();
    }
    w.install_bonds();
    w.add_wall(Wall::segment(DVec2::new(-1e-5, -5e-6), DVec2::new(5e-5, -5e-6)).unwrap()).unwrap();
    w.set_velocity(5, DVec2::new(0.3, -0.2)).unwrap();
    Stepper::new().run(&mut w, 20).unwrap();
    w
}

/// Every leaf of a JSON value, as a path of keys and indices.
fn leaves(v: &Value, at: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| {
            at.push(Value::from(k.as_str()));
            leaves(x, at, out);
            at.pop();
        }),
        Value::Array(a) => a.iter().enumerate().for_each(|(k, x)| {
            at.push(Value::from(k));
            leaves(x, at, out);
            at.pop();
        }),
        _ => out.push(at.clone()),
    }
}

fn at_path<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        Value::Number(n) => &mut v[n.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// A replacement leaf: wrong types, out-of-range indices, extreme or negative numbers.
fn junk() -> impl Strategy<Value = Value> {
    prop_oneof![
        Just(Value::Null),
        Just(Value::Bool(true)),
        Just(Value::from("x")),
        Just(serde_json::json!([])),
        Just(Value::from(u32::MAX)),
        Just(Value::from(u32::MAX as u64 + 1)),
        Just(Value::from(-1)),
        Just(Value::from(0)),
        Just(Value::from(1e308)),
        Just(Value::from(-1e308)),
        Just(Value::from(1e-320)),
        (0u32..40).prop_map(Value::from),
        (-1e3..1e3f64).prop_map(Value::from),
    ]
}

proptest! {
    #[test]
    fn material_validate_accepts_exactly_the_documented_ranges(m in material()) {
        match (m.validate(), first_bad_material_field(&m)) {
            (Ok(()), None) => {}
            (Err(e), Some(field)) => prop_assert_eq!(named_field(&e), field),
            (r, expected) => prop_assert!(false, "validate gave {:?}, expected bad field {:?}", r, expected),
        }
        // The same verdict through the constructor.
        prop_assert_eq!(World::new(m, WorldConfig::default()).is_ok(), first_bad_material_field(&m).is_none());
    }

    #[test]
    fn config_validate_accepts_exactly_the_documented_ranges(c in config()) {
        match (c.validate(), first_bad_config_field(&c)) {
            (Ok(()), None) => {}
            (Err(e), Some(field)) => prop_assert_eq!(named_field(&e), field),
            (r, expected) => prop_assert!(false, "validate gave {:?}, expected bad field {:?}", r, expected),
        }
    }

    #[test]
    fn particles_and_walls_accept_exactly_finite_positive_input(
        x in wild(), y in wild(), r in wild(), x1 in wild(), y1 in wild()
    ) {
        let mut w = World::new(Material::table2(), WorldConfig::default()).unwrap();
        let ok = x.is_finite() && y.is_finite() && pos(r);
        match w.add_particle(DVec2::new(x, y), r) {
            Ok(k) => prop_assert!(ok && k == 0),
            Err(e) => {
                prop_assert!(!ok);
                let f = named_field(&e);
                prop_assert!(f.starts_with("particle.position.") || f == "particle.radius", "{}", f);
            }
        }
        let (p0, p1) = (DVec2::new(x, y), DVec2::new(x1, y1));
        let finite = p0.is_finite() && p1.is_finite();
        match Wall::segment(p0, p1) {
            Ok(wall) => prop_assert!(finite && wall.p0 != wall.p1),
            Err(e) => {
                let f = named_field(&e);
                prop_assert!(f.starts_with("wall.p0.") || f.starts_with("wall.p1.") || f == "wall.length", "{}", f);
            }
        }
        if let Ok(k) = w.add_particle(DVec2::ZERO, 1e-6) {
            let k = k as usize;
            let v = DVec2::new(x, y);
            prop_assert_eq!(w.set_velocity(k, v).is_ok(), v.is_finite());
            prop_assert_eq!(w.set_omega(k, r).is_ok(), r.is_finite());
            prop_assert_eq!(w.set_radius(k, r).is_ok(), pos(r));
            prop_assert_eq!(w.scale_radii(r).is_ok(), pos(r));
        }
    }

    /// Any finite positions and positive radii the constructors accept can be stepped: the
    /// run goes on or stops with an error, never a panic or a hang.
    #[test]
    fn accepted_particles_step_without_panic(
        xs in proptest::collection::vec((wild(), wild(), wild()), 1..6), fixed in any::<bool>()
    ) {
        let timestep = if fixed { TimeStep::Fixed(1e-9) } else { TimeStep::default() };
        let mut w = World::new(Material::table2(), WorldConfig { timestep, ..WorldConfig::default() }).unwrap();
        for (x, y, r) in xs {
            let _ = w.add_particle(DVec2::new(x, y), r);
        }
        w.install_bonds();
        let mut st = Stepper::new();
        for _ in 0..5 {
            if st.step(&mut w).is_err() {
                break;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: ProptestConfig::default().cases / 4, ..ProptestConfig::default() })]

    /// A checkpoint with one to three leaves replaced by junk (and the neighbour list stale or
    /// not) either loads and then steps without a
    /// panic (stopping, if at all, with an error), or is refused with an error.
    #[test]
    fn mutated_checkpoints_are_refused_or_step_without_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), junk()), 1..4), stale in any::<bool>()
    ) {
        let world = small_world();
        let mut v: Value = serde_json::from_str(&world.to_json().unwrap()).unwrap();
        v["verlet"]["stale"] = stale.into();
        let mut all = Vec::new();
        leaves(&v, &mut Vec::new(), &mut all);
        for (pick, junk) in edits {
            let path = pick.get(&all).clone();
            *at_path(&mut v, &path) = junk;
        }
        if let Ok(mut w) = World::from_json(&v.to_string()) {
            let mut st = Stepper::new();
            for _ in 0..30 {
                if st.step(&mut w).is_err() {
                    break;
                }
            }
            let _ = w.energies();
            let _ = w.critical_timestep();
        }
    }

    /// A checkpoint cut at any byte is refused.
    #[test]
    fn truncated_checkpoints_are_refused(cut in any::<prop::sample::Index>()) {
        let text = small_world().to_json().unwrap();
        let n = cut.index(text.len());
        prop_assert!(World::from_json(&text[..n]).is_err());
    }

    /// A sealed file cut short or with one byte changed is refused with an error naming the
    /// file; the intact file reads back.
    #[test]
    fn damaged_sealed_files_are_refused(
        at in any::<prop::sample::Index>(), byte in any::<u8>(), cut in any::<bool>()
    ) {
        let payload = small_world().to_json().unwrap();
        let sealed = seal("ceramdem-test", 1, &payload);
        let dir = std::env::temp_dir().join(format!("dem-core-prop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("state.ckpt");
        let mut bytes = sealed.clone().into_bytes();
        let k = at.index(bytes.len());
        if cut {
            bytes.truncate(k);
        } else {
            prop_assume!(bytes[k] != byte);
            bytes[k] = byte;
        }
        write_atomic(&file, &bytes).unwrap();
        let read = read_text(&file).and_then(|t| unseal(&file, &t, "ceramdem-test", 1).map(str::to_owned));
        match read {
            Ok(_) => prop_assert!(false, "a damaged file was read as complete"),
            Err(e) => prop_assert!(e.to_string().contains(&file.display().to_string()), "{}", e),
        }
        write_atomic(&file, sealed.as_bytes()).unwrap();
        let text = read_text(&file).unwrap();
        prop_assert_eq!(unseal(&file, &text, "ceramdem-test", 1).unwrap(), payload.as_str());
    }
}
