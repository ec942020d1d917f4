//! `cargo xtask bench step --save-world F` then `--world F`: the second run steps the saved
//! specimen (same disks, pairs and bonds, no packing), and a bad file is a named error.

mod common;

use common::{ok, scratch, stdout, xtask};
use serde_json::Value;

fn line(out: &std::process::Output) -> Value {
    let text = stdout(out);
    serde_json::from_str(text.lines().last().expect("a JSON line")).unwrap()
}

#[test]
fn a_saved_specimen_is_stepped_again_without_packing() {
    let dir = scratch("bench-world");
    let file = dir.join("specimen.json");
    let packed = line(&ok(xtask()
        .args(["bench", "step", "--particles", "300", "--steps", "3", "--save-world"])
        .arg(&file)));
    assert!(packed["pack_seconds"].as_f64().is_some(), "{packed}");
    // Another seed and size: both are ignored when a world is given.
    let loaded = line(&ok(xtask()
        .args(["bench", "step", "--particles", "5000", "--seed", "9", "--steps", "3", "--world"])
        .arg(&file)));
    for key in ["particles", "pairs", "bonds", "contacts"] {
        assert_eq!(packed[key], loaded[key], "{key}: {packed} against {loaded}");
    }
    assert!(loaded["pack_seconds"].is_null(), "{loaded}");

    std::fs::write(&file, "{ not a world").unwrap();
    let bad = xtask().args(["bench", "step", "--steps", "3", "--world"]).arg(&file).output().unwrap();
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--world") && err.contains("specimen.json"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
