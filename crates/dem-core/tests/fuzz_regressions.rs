//! Inputs found by the fuzz targets (`fuzz/`) or by reading the readers they cover, each
//! refused with a named error now: checkpoints that passed the load checks and then made a
//! later step panic or act wrongly.

use dem_core::{CoreError, DVec2, Material, Stepper, Wall, World, WorldConfig};
use serde_json::{json, Value};

/// A fresh two-disk world (stale neighbour list: the first step rebuilds it) with a wall,
/// as JSON to edit.
fn checkpoint() -> Value {
    let mut w = World::new(Material::table2(), WorldConfig::default()).unwrap();
    w.add_particle(DVec2::ZERO, 1e-5).unwrap();
    w.add_particle(DVec2::new(2.1e-5, 0.0), 1e-5).unwrap();
    w.add_wall(Wall::segment(DVec2::new(-5e-5, -1.1e-5), DVec2::new(5e-5, -1.1e-5)).unwrap()).unwrap();
    serde_json::from_str(&w.to_json().unwrap()).unwrap()
}

fn refused_field(v: &Value) -> (&'static str, String) {
    match World::from_json(&v.to_string()) {
        Err(e @ CoreError::InvalidParameter { field, .. }) => (field, e.to_string()),
        other => panic!("expected a named InvalidParameter error, got {other:?}"),
    }
}

#[test]
fn counters_at_the_top_of_u64_are_refused_instead_of_overflowing_while_stepping() {
    // Found by the world_fields target (build with debug assertions): `clock.step =
    // u64::MAX` loaded, and the step's `step += 1` panicked with an overflow; likewise
    // `verlet.topology` at the first rebuild (reproduced with world_from_json), and the
    // other counters where they count. A release build wrapped them silently.
    let fields = [
        ("clock.step", "/clock/step"),
        ("verlet.topology", "/verlet/topology"),
        ("verlet.mass_epoch", "/verlet/mass_epoch"),
        ("broken_tensile", "/broken_tensile"),
        ("broken_shear", "/broken_shear"),
    ];
    for (field, pointer) in fields {
        let mut v = checkpoint();
        *v.pointer_mut(pointer).unwrap() = json!(u64::MAX);
        let (named, message) = refused_field(&v);
        assert_eq!(named, field);
        assert!(message.contains("1.8446744073709552e19") && message.contains("2^62"), "{message}");
        *v.pointer_mut(pointer).unwrap() = json!(1u64 << 62);
        let mut w = World::from_json(&v.to_string()).expect("the largest allowed counter loads");
        Stepper::new().run(&mut w, 3).expect("and steps");
    }
}

#[test]
fn walls_that_add_wall_refuses_are_refused_in_a_checkpoint() {
    // A loaded wall of zero length has no normal (NaN distances: it touches nothing), one
    // with a negative friction pushes sliding particles along; `add_wall` refuses both.
    let mut v = checkpoint();
    v["walls"][0]["p1"] = v["walls"][0]["p0"].clone();
    assert_eq!(refused_field(&v).0, "wall.length");
    let mut v = checkpoint();
    v["walls"][0]["friction"] = json!(-0.5);
    let (field, message) = refused_field(&v);
    assert_eq!(field, "wall.friction");
    assert!(message.contains("-5e-1") && message.contains(">= 0"), "{message}");
    let w = World::from_json(&checkpoint().to_string()).expect("the intact checkpoint loads");
    assert_eq!(w.walls().len(), 1);
}
