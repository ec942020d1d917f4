//! Fuzzes the reading of material files as the project reads them: a `dem_core::Material`
//! through serde, else a material set (`name`, `note`, `material`, optional `genesis`, the
//! form of `studies/materials/*.json`), each material then validated. An accepted material
//! must build a world and round-trip through JSON.
#![no_main]

use dem_core::{Material, World, WorldConfig};
use dem_study::specimen_material::MaterialSet;
use libfuzzer_sys::fuzz_target;

fn check(m: &Material) {
    if m.validate().is_ok() {
        World::new(*m, WorldConfig::default()).expect("a valid material builds a world");
        let text = serde_json::to_string(m).expect("a material serialises");
        let back: Material = serde_json::from_str(&text).expect("a valid material reads back");
        assert_eq!(&back, m, "a valid material round-trips exactly");
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(m) = serde_json::from_str::<Material>(text) {
        check(&m);
    }
    if let Ok(set) = serde_json::from_str::<MaterialSet>(text) {
        check(&set.material);
        if let Some(g) = &set.genesis {
            check(g);
        }
    }
});
