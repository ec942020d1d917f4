//! Every error kind of dem-core, provoked once: the error names the field (or step and
//! particle), the value and the allowed range.

use dem_core::{CoreError, DVec2, DampingParams, Material, Stepper, TimeStep, Wall, World, WorldConfig};

fn field_of(e: CoreError) -> &'static str {
    match e {
        CoreError::InvalidParameter { field, .. } => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

fn world() -> World {
    World::new(Material::table2(), WorldConfig::default()).unwrap()
}

#[test]
fn invalid_material_fields_are_named() {
    type Spoil = Box<dyn Fn(&mut Material)>;
    let cases: Vec<(&str, Spoil)> = vec![
        ("material.density", Box::new(|m| m.density = 0.0)),
        ("contact.emod", Box::new(|m| m.contact.emod = -1.0)),
        ("contact.kratio", Box::new(|m| m.contact.kratio = 0.0)),
        ("contact.friction", Box::new(|m| m.contact.friction = f64::NAN)),
        ("contact.damp_normal", Box::new(|m| m.contact.damp_normal = 1.5)),
        ("bond.kratio", Box::new(|m| m.bond.kratio = -2.0)),
        ("bond.tensile_strength", Box::new(|m| m.bond.tensile_strength = -1.0)),
        ("bond.cohesion", Box::new(|m| m.bond.cohesion = f64::INFINITY)),
        ("bond.friction_angle", Box::new(|m| m.bond.friction_angle = 2.0)),
        ("bond.radius_multiplier", Box::new(|m| m.bond.radius_multiplier = 0.0)),
        ("bond.moment_factor", Box::new(|m| m.bond.moment_factor = 1.1)),
        ("material.bond_gap", Box::new(|m| m.bond_gap = -1e-9)),
    ];
    for (field, spoil) in cases {
        let mut m = Material::table2();
        spoil(&mut m);
        let e = World::new(m, WorldConfig::default()).unwrap_err();
        let text = e.to_string();
        assert_eq!(field_of(e), field);
        assert!(text.contains(field) && text.contains("allowed"), "{text}");
    }
}

#[test]
fn invalid_config_fields_are_named() {
    let cases: Vec<(&str, WorldConfig)> = vec![
        ("config.thickness", WorldConfig { thickness: 0.0, ..Default::default() }),
        (
            "damping.local",
            WorldConfig { damping: DampingParams { local: 1.0, viscous: 0.0 }, ..Default::default() },
        ),
        (
            "damping.viscous",
            WorldConfig { damping: DampingParams { local: 0.0, viscous: -1.0 }, ..Default::default() },
        ),
        ("config.timestep.fixed", WorldConfig { timestep: TimeStep::Fixed(0.0), ..Default::default() }),
        (
            "config.timestep.safety",
            WorldConfig { timestep: TimeStep::Auto { safety: 1.5 }, ..Default::default() },
        ),
        ("config.skin_fraction", WorldConfig { skin_fraction: 0.0, ..Default::default() }),
        ("config.gravity", WorldConfig { gravity: DVec2::new(f64::NAN, 0.0), ..Default::default() }),
        ("config.runaway_fraction", WorldConfig { runaway_fraction: 0.0, ..Default::default() }),
    ];
    for (field, cfg) in cases {
        assert_eq!(field_of(World::new(Material::table2(), cfg).unwrap_err()), field);
    }
}

#[test]
fn invalid_particles_and_walls_are_refused() {
    let mut w = world();
    assert_eq!(field_of(w.add_particle(DVec2::ZERO, -1e-6).unwrap_err()), "particle.radius");
    assert_eq!(field_of(w.add_particle(DVec2::ZERO, f64::NAN).unwrap_err()), "particle.radius");
    assert_eq!(field_of(w.add_particle(DVec2::new(f64::NAN, 0.0), 1e-6).unwrap_err()), "particle.position.x");
    assert_eq!(field_of(Wall::segment(DVec2::ZERO, DVec2::ZERO).unwrap_err()), "wall.length");
    assert_eq!(
        field_of(Wall::segment(DVec2::ZERO, DVec2::new(f64::INFINITY, 0.0)).unwrap_err()),
        "wall.p1.x"
    );
    // The bad component is named with its own value, not a sum of both.
    w.add_particle(DVec2::ZERO, 1e-6).unwrap();
    match w.set_velocity(0, DVec2::new(1.0, f64::NAN)).unwrap_err() {
        CoreError::InvalidParameter { field, value, .. } => {
            assert_eq!(field, "particle.velocity.y");
            assert!(value.is_nan());
        }
        other => panic!("unexpected {other:?}"),
    }
    // Wall fields are public: a wall changed by hand is checked when it is added.
    let good = Wall::segment(DVec2::ZERO, DVec2::new(1e-5, 0.0)).unwrap();
    let fast = good.clone().with_velocity(DVec2::new(f64::NAN, 0.0));
    assert_eq!(field_of(w.add_wall(fast).unwrap_err()), "wall.velocity.x");
    let sticky = Wall { friction: Some(-0.1), ..good.clone() };
    assert_eq!(field_of(w.add_wall(sticky).unwrap_err()), "wall.friction");
    assert!(w.walls().is_empty(), "a refused wall is not added");
    let k = w.add_wall(good).unwrap();
    assert_eq!(field_of(w.translate_wall(k, DVec2::new(0.0, f64::INFINITY)).unwrap_err()), "wall.offset.y");
    assert_eq!(field_of(w.scale_radii(0.0).unwrap_err()), "scale_radii.factor");
}

#[test]
fn out_of_range_indices_and_self_bonds() {
    let mut w = world();
    w.add_particle(DVec2::ZERO, 5e-6).unwrap();
    assert_eq!(
        w.set_velocity(3, DVec2::ZERO).unwrap_err(),
        CoreError::IndexOutOfRange { what: "particle", index: 3, len: 1 }
    );
    assert_eq!(
        w.set_wall_velocity(0, DVec2::ZERO).unwrap_err(),
        CoreError::IndexOutOfRange { what: "wall", index: 0, len: 0 }
    );
    assert_eq!(w.add_bond(0, 0).unwrap_err(), CoreError::SelfBond(0));
    assert_eq!(
        w.remove_particles(&[true, false]).unwrap_err(),
        CoreError::LengthMismatch { what: "removal mask", len: 2, expected: 1 }
    );
}

#[test]
fn stepping_an_empty_world_is_an_error() {
    assert_eq!(Stepper::new().step(&mut world()).unwrap_err(), CoreError::Empty);
}

#[test]
fn a_time_step_above_critical_is_refused() {
    let cfg = WorldConfig { timestep: TimeStep::Fixed(1e-6), ..Default::default() };
    let mut w = World::new(Material::table2(), cfg).unwrap();
    w.add_particle(DVec2::ZERO, 5e-6).unwrap();
    w.add_particle(DVec2::new(1e-5, 0.0), 5e-6).unwrap();
    match Stepper::new().step(&mut w).unwrap_err() {
        CoreError::TimeStepTooLarge { dt, critical, step } => {
            assert_eq!((dt, step), (1e-6, 0));
            assert!(critical < 1e-9);
        }
        e => panic!("unexpected {e:?}"),
    }
}

#[test]
fn nan_velocity_stops_the_run_naming_step_and_particle() {
    // set_velocity refuses NaN, so poison the state the way a corrupted checkpoint would.
    let mut w = world();
    for k in 0..4 {
        w.add_particle(DVec2::new(k as f64 * 1e-5, 0.0), 5e-6).unwrap();
    }
    w.install_bonds();
    let mut st = Stepper::new();
    st.run(&mut w, 5).unwrap();
    let json = w.to_json().unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["particles"]["vel"][2] = serde_json::json!([1e308, 1e308]);
    let mut w = World::from_json(&v.to_string()).unwrap();
    let mut st = Stepper::new();
    let e = (0..10).find_map(|_| st.step(&mut w).err()).expect("the fault must be caught");
    match e {
        CoreError::NonFinite { step, particle, .. } | CoreError::Runaway { step, particle, .. } => {
            assert_eq!(step, 5);
            assert_eq!(particle, 2);
        }
        e => panic!("unexpected {e:?}"),
    }
}

#[test]
fn runaway_particle_is_caught_at_its_step() {
    let mut w = world();
    w.add_particle(DVec2::ZERO, 5e-6).unwrap();
    w.add_particle(DVec2::new(2e-5, 0.0), 5e-6).unwrap();
    let mut st = Stepper::new();
    st.run(&mut w, 3).unwrap();
    // 1e5 m/s moves ~3e-5 m in a step of ~3e-10 s: far beyond half a radius.
    w.set_velocity(1, DVec2::new(1e5, 0.0)).unwrap();
    match st.step(&mut w).unwrap_err() {
        CoreError::Runaway { step, particle, displacement, limit, .. } => {
            assert_eq!((step, particle), (3, 1));
            assert!(displacement > limit);
        }
        e => panic!("unexpected {e:?}"),
    }
}

#[test]
fn truncated_or_inconsistent_checkpoints_are_refused() {
    let mut w = world();
    w.add_particle(DVec2::ZERO, 5e-6).unwrap();
    w.add_particle(DVec2::new(1e-5, 0.0), 5e-6).unwrap();
    w.install_bonds();
    let json = w.to_json().unwrap();
    assert!(matches!(World::from_json(&json[..json.len() / 2]), Err(CoreError::Checkpoint(_))));
    let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
    v["bonds"][0]["j"] = serde_json::json!(7);
    assert!(matches!(World::from_json(&v.to_string()), Err(CoreError::IndexOutOfRange { .. })));
    let missing = std::path::Path::new("/nonexistent/dir/state.json");
    let e = World::load(missing).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/dir/state.json"), "{e}");
}

#[test]
fn degenerate_rectangles_are_refused() {
    use dem_core::Rect;
    let field = |r: dem_core::Result<Rect>| match r {
        Err(CoreError::InvalidParameter { field, .. }) => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    };
    assert_eq!(field(Rect::try_new(DVec2::ZERO, DVec2::new(0.0, 1.0))), "rect.max.x");
    assert_eq!(field(Rect::try_new(DVec2::ZERO, DVec2::new(1.0, -1.0))), "rect.max.y");
    assert_eq!(field(Rect::try_new(DVec2::new(f64::NAN, 0.0), DVec2::ONE)), "rect.min.x");
    assert_eq!(field(Rect::from_size(1.0, f64::INFINITY)), "rect.max.y");
    assert_eq!(Rect::from_size(2.0, 3.0).unwrap().area(), 6.0);
}

#[test]
fn checkpoints_whose_pairs_link_the_wrong_bond_are_refused() {
    let mut w = world();
    for k in 0..3 {
        w.add_particle(DVec2::new(k as f64 * 1e-5, 0.0), 5e-6).unwrap();
    }
    assert_eq!(w.install_bonds(), 2);
    Stepper::new().run(&mut w, 2).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&w.to_json().unwrap()).unwrap();
    assert_eq!(v["pairs"][0]["bond"], 0);
    v["pairs"][0]["bond"] = 1.into();
    v["verlet"]["stale"] = false.into();
    let e = World::from_json(&v.to_string()).unwrap_err().to_string();
    assert!(e.contains("pair (0, 1) links bond 1 of particles (1, 2)"), "{e}");
    v["pairs"][0]["bond"] = u32::MAX.into();
    let e = World::from_json(&v.to_string()).unwrap_err().to_string();
    assert!(e.contains("2 intact bonds but 1 pairs"), "{e}");
    v["pairs"][0]["bond"] = 0.into();
    v["pairs"].as_array_mut().unwrap().swap(0, 1);
    assert!(World::from_json(&v.to_string()).unwrap_err().to_string().contains("not sorted"));
}

#[test]
fn a_wall_driven_into_the_specimen_at_absurd_speed_stops_the_run() {
    // A bonded row of grains resting on a floor; the floor is driven up at 1e6 m/s (~3e-4 m,
    // sixty radii, per step): it would pass through the grains between two neighbour
    // rebuilds without touching them, so the step is refused naming the wall.
    let mut w = world();
    for k in 0..4 {
        w.add_particle(DVec2::new(k as f64 * 1e-5, 5e-6), 5e-6).unwrap();
    }
    w.install_bonds();
    let floor = w.add_wall(Wall::segment(DVec2::new(-1e-5, 0.0), DVec2::new(5e-5, 0.0)).unwrap()).unwrap();
    let mut st = Stepper::new();
    st.run(&mut w, 3).unwrap();
    w.set_wall_velocity(floor, DVec2::new(0.0, 1e6)).unwrap();
    let e = st.step(&mut w).unwrap_err();
    match &e {
        CoreError::WallRunaway { step, wall, displacement, limit, .. } => {
            assert_eq!((*step, *wall), (3, floor));
            assert!(*displacement > 1e-4 && *limit == 0.5 * 5e-6, "{e}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(e.to_string().contains("runaway wall 0 at step 3"), "{e}");
    // A platen speed of a real test (0.5 m/s) is far below the limit.
    w.set_wall_velocity(floor, DVec2::new(0.0, 0.5)).unwrap();
    st.run(&mut w, 10).unwrap();
}

#[test]
fn a_world_saved_right_after_removing_particles_reloads() {
    // Removing particles leaves the pair-bond links stale until the next rebuild; such a
    // state (e.g. a carved specimen saved before any step) is consistent and must reload.
    let mut w = world();
    for k in 0..4 {
        w.add_particle(DVec2::new(k as f64 * 1e-5, 0.0), 5e-6).unwrap();
    }
    w.install_bonds();
    Stepper::new().run(&mut w, 2).unwrap();
    w.remove_particles(&[true, false, false, false]).unwrap();
    let mut back = World::from_json(&w.to_json().unwrap()).unwrap();
    Stepper::new().run(&mut back, 2).unwrap();
    let mut w2 = w.clone();
    Stepper::new().run(&mut w2, 2).unwrap();
    assert_eq!(back, w2, "the reloaded world continues like the original");
}
