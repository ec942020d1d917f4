//! `cargo xtask study <file>` with a tiny custom study (`fixtures/tiny-modulus.json`, nine
//! elastic runs, a few seconds): a study killed with SIGKILL at three seeded points (after a
//! seeded number of finished runs, a seeded delay into the next) and restarted reuses its
//! finished runs and ends with the same outputs as an uninterrupted study; bad study files
//! (unknown field, negative N, Ar > 1, a grid that cannot be placed) stop it with an error
//! naming the file, the field and the problem before any run starts.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/tiny-modulus.json")
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn study(file: &Path, out: &Path) -> Command {
    let mut c = Command::new(XTASK);
    c.args(["study", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "1"]);
    c
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "study failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Every run file under `dir` (name, JSON without the wall-clock `seconds`).
fn runs(dir: &Path) -> Vec<(String, Value)> {
    let cache = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with("cache-"));
    let Some(cache) = cache else { return Vec::new() };
    let Ok(entries) = std::fs::read_dir(cache.join("runs")) else { return Vec::new() };
    let mut v: Vec<(String, Value)> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            // A sealed run file: a header line (length, checksum), then the run's JSON.
            let (head, json) = text.split_once('\n').unwrap();
            assert!(head.starts_with("{\"format\":\"ceramdem-run\""), "{}: {head}", p.display());
            let mut j: Value = serde_json::from_str(json).unwrap();
            j.as_object_mut().unwrap().remove("seconds");
            (p.file_name().unwrap().to_string_lossy().to_string(), j)
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

/// Kill points of the study, from a fixed seed (`STUDY_KILL_SEED` overrides it): the number
/// of finished runs to wait for, then a delay into the next run (ms).
fn kill_points() -> Vec<(usize, u64)> {
    let seed: u64 = std::env::var("STUDY_KILL_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut next = |n: u64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x % n
    };
    let mut points: Vec<(usize, u64)> = (0..3).map(|k| (1 + 2 * k + next(2) as usize, next(150))).collect();
    points.sort();
    points
}

#[test]
fn a_study_killed_at_several_points_resumes_to_the_outputs_of_an_uninterrupted_study() {
    let (a, b) = (scratch("plain"), scratch("killed"));
    ok(study(&fixture(), &a).output().unwrap());
    let (da, db) = (a.join("tiny-modulus"), b.join("tiny-modulus"));
    assert_eq!(runs(&da).len(), 9);

    let mut before = Vec::new();
    for (target, delay) in kill_points() {
        let mut child = study(&fixture(), &b).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
        let t0 = Instant::now();
        while runs_or_empty(&db) < target {
            assert!(t0.elapsed() < Duration::from_secs(120), "no runs appeared");
            assert!(child.try_wait().unwrap().is_none(), "the study ended before it was killed");
            std::thread::sleep(Duration::from_millis(10));
        }
        std::thread::sleep(Duration::from_millis(delay));
        child.kill().unwrap(); // SIGKILL
        assert!(!child.wait().unwrap().success());
        let now = runs(&db);
        assert!(now.len() >= target && now.len() < 9, "killed midway: {} of 9 runs", now.len());
        for (name, run) in &before {
            assert!(now.iter().any(|(n, r)| n == name && r == run), "{name} kept across kills");
        }
        before = now;
        assert!(!db.join("summary.json").exists());
    }

    let o = ok(study(&fixture(), &b).output().unwrap());
    let log = String::from_utf8_lossy(&o.stderr);
    let computed = log.matches(" done in ").count();
    assert_eq!(computed, 9 - before.len(), "finished runs are reused, not recomputed: {log}");
    let after = runs(&db);
    for (name, run) in &before {
        assert!(after.iter().any(|(n, r)| n == name && r == run), "{name} kept");
    }
    assert_eq!(after, runs(&da), "every run equals the uninterrupted study's (apart from seconds)");
    assert_eq!(
        std::fs::read_to_string(db.join("tiny-modulus.csv")).unwrap(),
        std::fs::read_to_string(da.join("tiny-modulus.csv")).unwrap(),
        "the CSV equals the uninterrupted study's"
    );
    assert_eq!(summary(&db), summary(&da), "summary.json equals the uninterrupted study's (but wall time)");
}

/// A study's summary without the wall time of the invocation that wrote it.
fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let stamp = v["code_version"].as_object_mut().expect("summary.json has code_version");
    assert!(stamp.remove("wall_seconds").is_some_and(|t| t.as_f64().is_some_and(|t| t >= 0.0)));
    v
}

fn runs_or_empty(dir: &Path) -> usize {
    if dir.is_dir() {
        runs(dir).len()
    } else {
        0
    }
}

/// Runs the study on a copy of the fixture edited by `edit`; returns the error text and
/// checks that no run was started.
fn bad_study(name: &str, edit: impl FnOnce(&mut Value)) -> (String, String) {
    let dir = scratch(name);
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    edit(&mut v);
    let file = dir.join(format!("{name}.json"));
    std::fs::write(&file, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let out = dir.join("out");
    let o = study(&file, &out).output().unwrap();
    assert!(!o.status.success(), "{name}: the bad study was accepted");
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(e.contains(file.to_str().unwrap()), "{name}: the error names the file: {e}");
    let tiny = out.join("tiny-modulus");
    assert!(!tiny.is_dir() || runs(&tiny).is_empty(), "{name}: no run started");
    assert!(!e.contains(" done in "), "{name}: no run started: {e}");
    (e, file.display().to_string())
}

#[test]
fn bad_study_files_name_the_file_the_field_and_the_problem_before_any_run() {
    let (e, _) = bad_study("unknown-field", |v| v["scales"]["quick"]["countz"] = 3.into());
    assert!(e.contains("scales.quick.countz") && e.contains("unknown field"), "{e}");

    let (e, _) = bad_study("negative-n", |v| v["scales"]["quick"]["counts"][1] = (-4).into());
    assert!(e.contains("scales.quick.counts[1]") && e.contains("-4"), "{e}");

    let (e, _) = bad_study("zero-n", |v| v["scales"]["quick"]["counts"][0] = 0.into());
    assert!(e.contains("scales.quick.counts[0]") && e.contains(">= 1"), "{e}");

    let (e, _) = bad_study("ar-above-one", |v| v["aspect_ratios"][1] = 1.5.into());
    assert!(e.contains("aspect_ratios[1]") && e.contains("1.5") && e.contains("(0, 1]"), "{e}");

    let (e, _) = bad_study("policy-typo", |v| v["pores"]["overlap"] = "rejekt".into());
    assert!(e.contains("pores.overlap") && e.contains("rejekt"), "{e}");

    // More pore area than specimen: refused before packing.
    let (e, _) = bad_study("too-much-pore", |v| v["scales"]["quick"]["b2_um"][1] = 400.into());
    assert!(e.contains("b2 = 400 um") && e.contains("p < 1"), "{e}");

    // Fits by area (p = 0.40) but 20 circular pores of radius 57 um kept 3 smallest radii
    // (54 um) apart cannot all be placed: refused after packing, before any run.
    let (e, _) = bad_study("unplaceable", |v| {
        v["scales"]["quick"]["counts"] = serde_json::json!([20]);
        v["scales"]["quick"]["b2_um"] = serde_json::json!([40]);
        v["aspect_ratios"] = serde_json::json!([1.0]);
        v["pores"]["min_gap_radii"] = 3.into();
    });
    assert!(e.contains("pore grid cannot be placed") && e.contains("s1-ar1-n20-b40"), "{e}");
    assert!(e.contains("placement stopped"), "the placement's own reason is kept: {e}");
}

/// A Table 1 study whose material sets change between two invocations recomputes only the
/// runs of the changed set: the other set's runs are read from the cache, so updating the
/// `calibrated` set does not throw away hours of `table2` runs; `--sets` runs some sets
/// first, and an unknown set name is an error listing the study's sets.
#[test]
fn a_changed_material_set_recomputes_only_its_own_table1_runs() {
    let out = scratch("table1-sets");
    let mut v: Value = serde_json::from_str(
        &std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../studies/table1.json"))
            .unwrap(),
    )
    .unwrap();
    v["name"] = "tiny-table1".into();
    v["scales"] = serde_json::json!({"quick": {"resolution": 8.0, "seeds": [1]}});
    let sets = v["materials"].as_array_mut().unwrap();
    sets.retain(|m| m["name"] == "table2" || m["name"] == "table2-c5e8");
    assert_eq!(sets.len(), 2);
    let file = out.join("tiny-table1.json");
    let write = |v: &Value| std::fs::write(&file, serde_json::to_string_pretty(v).unwrap()).unwrap();
    write(&v);
    let computed = |o: &Output| -> Vec<String> {
        String::from_utf8_lossy(&o.stderr)
            .lines()
            .filter(|l| l.contains(" done in "))
            .filter_map(|l| l.split_whitespace().nth(2).map(str::to_string))
            .collect()
    };
    // One set alone first (`--sets`), then both: the second invocation computes only the
    // other set's runs.
    let only = computed(&ok(study(&file, &out).args(["--sets", "table2"]).output().unwrap()));
    assert_eq!(only.len(), 4, "one set x UCS, 3PB, SENB, sharp SENB: {only:?}");
    assert!(only.iter().all(|id| id.starts_with("table2-") && !id.starts_with("table2-c5e8")), "{only:?}");
    let first = computed(&ok(study(&file, &out).output().unwrap()));
    assert_eq!(first.len(), 4, "only the other set computed: {first:?}");
    assert!(first.iter().all(|id| id.starts_with("table2-c5e8-")), "{first:?}");
    let o = study(&file, &out).args(["--sets", "table3"]).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("no material set 'table3'") && e.contains("table2-c5e8"),
        "{e}"
    );
    // The same file again: nothing recomputed.
    assert!(computed(&ok(study(&file, &out).output().unwrap())).is_empty());
    // The second set becomes Table 2 with stronger bonds: only its four runs again, and its
    // UCS is above Table 2's.
    v["materials"][1]["material"] = v["materials"][0]["material"].clone();
    v["materials"][1]["material"]["bond"]["tensile_strength"] = 1.2e9.into();
    v["materials"][1]["note"] = "edited".into();
    write(&v);
    let again = computed(&ok(study(&file, &out).output().unwrap()));
    assert_eq!(again.len(), 4, "{again:?}");
    assert!(again.iter().all(|id| id.starts_with("table2-c5e8-")), "{again:?}");
    let s = summary(&out.join("tiny-table1"));
    let ucs = |set: &str| s["material_sets"][set]["UCS_MPa"]["mean"].as_f64().unwrap();
    assert!(ucs("table2-c5e8") > ucs("table2"), "stronger bonds, higher UCS: {s}");
    // Each set's UCS specimen is classified (docs/modes.md): one mode counted per seed.
    for set in ["table2", "table2-c5e8"] {
        let modes = s["material_sets"][set]["ucs_failure_modes"].as_object().expect("mode counts");
        assert_eq!(modes.values().map(|n| n.as_u64().unwrap()).sum::<u64>(), 1, "{set}: {modes:?}");
    }
    // Both notches give a toughness.
    for key in ["KIC_MPa_sqrt_m", "KIC_sharp_MPa_sqrt_m"] {
        let k = s["material_sets"]["table2"][key]["mean"].as_f64().unwrap_or(f64::NAN);
        assert!(k > 0.0, "{key}: {k}");
    }
    let table = std::fs::read_to_string(out.join("tiny-table1/table1.md")).unwrap();
    assert!(table.contains("| UCS failure mode (rule) | brittle fracture |"), "{table}");
    assert!(table.contains("| K_IC, sharp crack (MPa m^0.5) | 3.7 |"), "{table}");
    let seeds = std::fs::read_to_string(out.join("tiny-table1/table1-seeds.md")).unwrap();
    assert!(seeds.contains("| `table2` | 1 |") && seeds.contains("| `table2-c5e8` | 1 |"), "{seeds}");
}
