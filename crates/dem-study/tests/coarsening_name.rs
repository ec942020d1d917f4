//! The coarsening's two names in study files: `coarsening` (the shipped files) and its old
//! name `resolution` read as the same study, and serialise (so fingerprint) the same.

use dem_study::spec::{self, ModulusStudy};
use dem_study::strength_run::StrengthStudy;
use dem_study::table1::Table1Scale;
use std::path::Path;

fn both<T: serde::de::DeserializeOwned + serde::Serialize + PartialEq + std::fmt::Debug>(file: &str) {
    let path = dem_study::project_root().join("studies").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"coarsening\""), "{file} uses the new name");
    let old = text.replace("\"coarsening\"", "\"resolution\"");
    let a: T = spec::parse(&text, Path::new(file)).unwrap();
    let b: T = spec::parse(&old, Path::new(file)).unwrap();
    assert_eq!(a, b, "{file}");
    assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
}

#[test]
fn either_name_reads_as_the_same_study() {
    both::<StrengthStudy>("fig11.json");
    both::<ModulusStudy>("fig13.json");
}

#[test]
fn a_table1_scale_takes_either_name() {
    let new: Table1Scale = serde_json::from_str(r#"{"coarsening": 4.0, "seeds": [1]}"#).unwrap();
    let old: Table1Scale = serde_json::from_str(r#"{"resolution": 4.0, "seeds": [1]}"#).unwrap();
    assert_eq!(new.resolution, 4.0);
    assert_eq!(serde_json::to_string(&new).unwrap(), serde_json::to_string(&old).unwrap());
}
