//! Helpers of the xtask integration tests: the binary, fixtures, scratch directories, run
//! files and summaries compared without wall-clock fields.
#![allow(dead_code)]

use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The xtask binary under test (the release build with `cargo test --release`).
pub fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

/// Absolute path of a test fixture.
pub fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name).to_string_lossy().into_owned()
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ceramdem-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs a command and returns its output, panicking with its stderr when it fails.
pub fn ok(cmd: &mut Command) -> Output {
    let out = cmd.output().expect("command starts");
    assert!(
        out.status.success(),
        "{cmd:?} failed ({}):\nstdout: {}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Stdout as text.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Ids of the finished runs of a study's cache (`<study dir>/cache-*/runs/<id>.json`).
pub fn runs_in(study_dir: &Path) -> BTreeSet<String> {
    let mut ids = BTreeSet::new();
    for cache in std::fs::read_dir(study_dir).into_iter().flatten().flatten() {
        if !cache.file_name().to_string_lossy().starts_with("cache-") {
            continue;
        }
        for f in std::fs::read_dir(cache.path().join("runs")).into_iter().flatten().flatten() {
            let name = f.file_name().to_string_lossy().into_owned();
            if let Some(id) = name.strip_suffix(".json") {
                if !name.starts_with('.') {
                    ids.insert(id.to_string());
                }
            }
        }
    }
    ids
}

/// Removes wall-clock fields (`wall_seconds`, `seconds`, `timestamp`) at any depth.
fn strip_wall_clock(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !matches!(k.as_str(), "wall_seconds" | "seconds" | "timestamp"));
            m.values_mut().for_each(strip_wall_clock);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_wall_clock),
        _ => {}
    }
}

/// A study's `summary.json` without wall-clock fields; panics if it is missing or has no rows.
pub fn summary(study_dir: &Path) -> Value {
    let path = study_dir.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: Value = serde_json::from_str(&text).unwrap();
    assert!(v["rows"].as_array().is_some_and(|r| !r.is_empty()), "{} has no rows: {v}", path.display());
    strip_wall_clock(&mut v);
    v
}

/// The ids of each shard in a `--slurm` plan (`<slurm dir>/shards.json`).
pub fn planned_shards(slurm_dir: &Path) -> Vec<BTreeSet<String>> {
    let text = std::fs::read_to_string(slurm_dir.join("shards.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["shards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["runs"].as_array().unwrap().iter().map(|r| r.as_str().unwrap().to_string()).collect())
        .collect()
}
