//! `cargo xtask lab` as a user runs it: a UCS killed with SIGKILL mid-run, then killed again
//! at three seeded points of its resumed runs, and finally resumed with `--resume` ends with
//! the same result and the same VTK files as an uninterrupted run;
//! damaged checkpoints, checkpoints of other settings and damaged assembly files stop the
//! command with an error naming the file and the problem, before any stepping.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const XTASK: &str = env!("CARGO_BIN_EXE_xtask");

/// A 0.5 x 1 mm UCS at resolution 4 (~260 disks), slow enough (~44,000 steps, ~2 s) to be
/// killed mid-run.
const UCS: &[&str] = &[
    "lab",
    "ucs",
    "--width",
    "0.5e-3",
    "--height",
    "1e-3",
    "--resolution",
    "4",
    "--speed",
    "0.1",
    "--elastic-factor",
    "1",
];

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("lab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn xtask(args: &[&str], extra: &[&str]) -> Output {
    Command::new(XTASK).args(args).args(extra).output().expect("xtask runs")
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "xtask failed: {}", String::from_utf8_lossy(&o.stderr));
    o
}

fn failed(o: Output) -> String {
    assert!(!o.status.success(), "xtask should have failed");
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// The JSON with every wall-clock field (`*seconds*`) removed.
fn strip_seconds(v: &mut Value) {
    match v {
        Value::Object(m) => {
            m.retain(|k, _| !k.contains("seconds"));
            m.values_mut().for_each(strip_seconds);
        }
        Value::Array(a) => a.iter_mut().for_each(strip_seconds),
        _ => {}
    }
}

fn result(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("result.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let mut r = serde_json::json!({"summary": v["summary"].take(), "result": v["result"].take()});
    strip_seconds(&mut r);
    r
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// Delays after the start of each resumed run at which it is killed again, from a fixed seed
/// (`LAB_KILL_SEED` overrides it): 5-20 % of the uninterrupted run's wall time `whole` each,
/// so that the three of them and the first kill (15 %) end before the run does on a machine
/// of any speed.
fn kill_delays(whole: Duration) -> Vec<Duration> {
    let seed: u64 = std::env::var("LAB_KILL_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut x = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..3)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            whole.mul_f64(0.05 + 0.15 * (x % 1000) as f64 / 1000.0)
        })
        .collect()
}

#[test]
fn a_ucs_killed_with_sigkill_resumes_to_the_uninterrupted_result() {
    let (a, b) = (scratch("plain"), scratch("killed"));
    let vtk = ["--vtk-every", "5000"];
    let t_plain = Instant::now();
    ok(xtask(UCS, &[&["--out", a.to_str().unwrap()], &vtk[..]].concat()));
    let whole = t_plain.elapsed();

    let args = [UCS, &["--out", b.to_str().unwrap(), "--checkpoint-every", "1000"], &vtk[..]].concat();
    let mut child =
        Command::new(XTASK).args(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let ckpt = b.join("checkpoint.ckpt");
    let t0 = Instant::now();
    while !ckpt.exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no checkpoint appeared");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first checkpoint");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(whole.mul_f64(0.15));
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(!status.success(), "the child was killed, not finished");
    assert!(!b.join("result.json").exists(), "killed before the end of the run");
    // Killed again at seeded points of resumed runs (possibly while a checkpoint or a
    // snapshot is being written): each resume starts from the last complete checkpoint.
    for delay in kill_delays(whole) {
        let resume = [&args[..], &["--resume"]].concat();
        let mut child =
            Command::new(XTASK).args(&resume).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
        std::thread::sleep(delay);
        child.kill().unwrap();
        assert!(!child.wait().unwrap().success(), "killed {delay:?} into a resumed run, not finished");
        assert!(ckpt.exists() && !b.join("result.json").exists());
    }

    let o = ok(xtask(&args, &["--resume"]));
    let log = String::from_utf8_lossy(&o.stderr);
    let step: u64 = log
        .split("at step ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no 'resuming ... at step N' in: {log}"));
    assert!(step >= 1000 && step % 1000 == 0, "resumed at step {step}");
    assert!(!log.contains("packing"), "a resumed run does not repack: {log}");
    assert!(!ckpt.exists(), "the checkpoint of a finished run is removed");

    assert_eq!(result(&b), result(&a), "result.json equal apart from wall-clock seconds");
    // The failure analysis of the finished run: a mode in the summary and the pictures.
    let mode = result(&a)["summary"]["mode"].as_str().map(str::to_string);
    let modes = ["brittle fracture", "tensile-shear mix", "axial splitting", "undetermined"];
    assert!(mode.as_deref().is_some_and(|m| modes.contains(&m)), "summary mode: {mode:?}");
    for dir in [&a, &b] {
        for f in ["crackmap.png", "crackmap.svg", "rose.png", "rose.svg"] {
            assert!(dir.join(f).exists(), "{f} written to {}", dir.display());
        }
    }
    let (fa, fb) = (files(&a.join("vtk")), files(&b.join("vtk")));
    assert!(fa.len() > 12, "snapshots written: {}", fa.len());
    assert_eq!(fa.iter().map(|f| &f.0).collect::<Vec<_>>(), fb.iter().map(|f| &f.0).collect::<Vec<_>>());
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x.1 == y.1, "{} differs between the plain and the resumed run", x.0);
    }
}

#[test]
fn damaged_or_foreign_checkpoints_stop_the_command_with_a_named_error() {
    let dir = scratch("damaged");
    let args = [UCS, &["--out", dir.to_str().unwrap(), "--checkpoint-every", "1000"]].concat();
    // Make a genuine checkpoint: run a short ramp-only run that is killed after its first one.
    let mut child =
        Command::new(XTASK).args(&args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let ckpt = dir.join("checkpoint.ckpt");
    let t0 = Instant::now();
    while !ckpt.exists() {
        assert!(t0.elapsed() < Duration::from_secs(60) && child.try_wait().unwrap().is_none());
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let good = std::fs::read(&ckpt).unwrap();
    let name = ckpt.display().to_string();

    std::fs::write(&ckpt, &good[..good.len() - 100]).unwrap();
    let e = failed(xtask(&args, &["--resume"]));
    assert!(e.contains(&name) && e.contains("truncated"), "{e}");

    let mut bad = good.clone();
    let k = (good.len() / 2..good.len()).find(|&k| good[k].is_ascii_digit() && good[k] != b'1').unwrap();
    bad[k] = b'1';
    std::fs::write(&ckpt, &bad).unwrap();
    let e = failed(xtask(&args, &["--resume"]));
    assert!(e.contains(&name) && e.contains("checksum"), "{e}");

    std::fs::write(&ckpt, &good).unwrap();
    let e = failed(xtask(&args, &["--resume", "--seed", "2"]));
    assert!(e.contains(&name) && e.contains("other settings") && e.contains("seed"), "{e}");
    let bend = ["lab", "3pb", "--out", dir.to_str().unwrap(), "--resume"];
    let e = failed(xtask(&bend, &[]));
    assert!(e.contains(&name) && e.contains("'ucs' test"), "{e}");
    assert!(!dir.join("result.json").exists(), "no run happened");
}

#[test]
fn a_damaged_assembly_file_stops_the_command_with_a_named_error() {
    let dir = scratch("assembly");
    let file = dir.join("specimen.json");
    let f = file.to_str().unwrap();
    ok(xtask(&["pack", "--width", "0.5e-3", "--height", "1e-3", "--resolution", "4", "--out", f], &[]));
    let good = std::fs::read(&file).unwrap();
    std::fs::write(&file, &good[..good.len() / 2]).unwrap();
    let out = dir.join("run");
    let e = failed(xtask(&["lab", "ucs", "--specimen", f, "--out", out.to_str().unwrap()], &[]));
    assert!(e.contains(f) && e.contains("truncated"), "{e}");
    assert!(!out.join("result.json").exists());
}
