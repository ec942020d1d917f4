//! `cargo xtask study <file> --vtk-every K`: every failure run computed writes a ParaView
//! series and the peak/post-peak/end snapshots next to its run file, and the results are the
//! same as without snapshots.

mod common;

use common::{fixture, ok, scratch, xtask};
use serde_json::Value;
use std::path::Path;

/// The run files of the study's shared run cache, without their wall-clock seconds.
fn runs(out: &Path) -> Vec<(String, Value)> {
    let cache = std::fs::read_dir(out)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with("tiny-pore-ucs-quick-"))
        .expect("run cache")
        .path();
    let mut v: Vec<(String, Value)> = std::fs::read_dir(cache.join("runs"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
        .map(|e| {
            let text = std::fs::read_to_string(e.path()).unwrap();
            // A sealed run file: a header line (length, checksum), then the run's JSON.
            let json = text.split_once('\n').map_or(&text[..], |(_, rest)| rest);
            let mut run: Value = serde_json::from_str(json).unwrap();
            run.as_object_mut().unwrap().remove("seconds");
            (e.file_name().to_string_lossy().into_owned(), run)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

#[test]
fn snapshots_are_written_and_change_nothing() {
    let (plain, with) = (scratch("study-vtk-plain"), scratch("study-vtk-with"));
    let study = fixture("tiny-strength.json");
    ok(xtask().args(["study", &study, "--out"]).arg(&plain));
    ok(xtask().args(["study", &study, "--vtk-every", "1000", "--out"]).arg(&with));
    let (a, b) = (runs(&plain), runs(&with));
    assert_eq!(a.len(), 2, "intact + one pore setting");
    assert_eq!(a, b, "snapshots change no result");
    let cache = std::fs::read_dir(&with)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with("tiny-pore-ucs-quick-"))
        .unwrap()
        .path();
    for (name, run) in &b {
        let id = name.trim_end_matches(".json");
        let vtk = cache.join("snapshots").join(id).join("vtk");
        let series = std::fs::read_to_string(vtk.join("series.pvd")).unwrap();
        let steps = run["steps"].as_u64().expect("steps in the run file");
        // One snapshot at step 0 and every 1000 steps, four files each (particles, bonds,
        // cracks, walls), one DataSet line per file.
        let expected = 4 * (steps / 1000 + 1) as usize;
        assert_eq!(series.matches("<DataSet").count(), expected, "{id}: {steps} steps");
        for event in ["peak", "post_peak", "end"] {
            assert!(vtk.join(format!("{event}_particles.vtp")).is_file(), "{id}: {event}");
        }
    }
    assert!(!plain.join(cache.file_name().unwrap()).join("snapshots").exists());
}
