//! Against a real Slurm (opt-in: `CERAMDEM_SLURM_TEST=1`; `.ci/slurm-test` starts a
//! single-node Slurm, runs this and stops it): a 3-task array plus merge gives the local
//! run's summary, also after one task is cancelled mid-run and `--resubmit-missing`.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const STUDY: &str = "cluster-modulus";

/// Job ids (or array tasks) of `jobs` still known to squeue.
fn queued(jobs: &[&str]) -> Vec<String> {
    let out = ok(Command::new("squeue").args(["-h", "-o", "%i %T %r", "-j", &jobs.join(",")]));
    stdout(&out).lines().map(str::to_string).filter(|l| !l.trim().is_empty()).collect()
}

/// Polls `done` until it holds, panicking with the job logs after `timeout`.
fn wait_until(what: &str, timeout: Duration, mut done: impl FnMut() -> bool, logs: &Path) {
    let t0 = Instant::now();
    while !done() {
        if t0.elapsed() > timeout {
            panic!("timed out after {timeout:?} waiting for {what}; logs:\n{}", dump(logs));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn dump(logs: &Path) -> String {
    let mut s = String::new();
    for f in std::fs::read_dir(logs).into_iter().flatten().flatten() {
        s.push_str(&format!(
            "== {}\n{}\n",
            f.path().display(),
            std::fs::read_to_string(f.path()).unwrap_or_default()
        ));
    }
    s
}

fn submit(out_dir: &Path, extra: &[&str]) -> serde_json::Value {
    let out = ok(xtask()
        .args(["study", &fixture(&format!("{STUDY}.json")), "--slurm", "--submit"])
        .args(extra)
        .arg("--out")
        .arg(out_dir));
    let text = stdout(&out);
    serde_json::from_str(text.lines().last().unwrap_or_default()).unwrap_or_else(|e| panic!("{e}: {text}"))
}

#[test]
fn array_matches_local_run_and_recovers_a_cancelled_task() {
    if std::env::var("CERAMDEM_SLURM_TEST").as_deref() != Ok("1") {
        eprintln!("skipped: set CERAMDEM_SLURM_TEST=1 with a Slurm running (.ci/slurm-test starts one)");
        return;
    }
    let sinfo = Command::new("sinfo").args(["-h", "-o", "%T"]).output();
    assert!(
        sinfo.as_ref().is_ok_and(|o| o.status.success() && !o.stdout.is_empty()),
        "CERAMDEM_SLURM_TEST=1 but no Slurm answers sinfo ({sinfo:?}); start one with .ci/slurm-up"
    );
    let t0 = Instant::now();
    let base = scratch("slurm-cluster");
    let (local, whole, killed) = (base.join("local"), base.join("whole"), base.join("killed"));

    ok(xtask().args(["study", &fixture(&format!("{STUDY}.json")), "--jobs", "2", "--out"]).arg(&local));
    let reference = summary(&local.join(STUDY));
    eprintln!("local run: {:.1} s", t0.elapsed().as_secs_f64());

    // 1. A 3-task array and its merge.
    let t1 = Instant::now();
    let rec = submit(&whole, &["--array-size", "3"]);
    let (array, merge) =
        (rec["array_job"].as_str().unwrap().to_string(), rec["merge_job"].as_str().unwrap().to_string());
    assert_eq!(rec["array"], "0-2");
    let logs = whole.join(STUDY).join("slurm/logs");
    wait_until(
        "the array and the merge",
        Duration::from_secs(120),
        || queued(&[&array, &merge]).is_empty(),
        &logs,
    );
    assert!(logs.join("shard-2-job-".to_string() + &array + ".out").is_file(), "{}", dump(&logs));
    assert_eq!(summary(&whole.join(STUDY)), reference, "Slurm-merged summary differs from the local run");
    eprintln!("3-task array + merge: {:.1} s", t1.elapsed().as_secs_f64());

    // 2. Cancel task 1 while it runs; the merge then waits forever on its dependency.
    let t2 = Instant::now();
    let rec = submit(&killed, &["--array-size", "3"]);
    let (array, merge) =
        (rec["array_job"].as_str().unwrap().to_string(), rec["merge_job"].as_str().unwrap().to_string());
    let task = format!("{array}_1");
    let logs = killed.join(STUDY).join("slurm/logs");
    let log1 = logs.join(format!("shard-1-job-{array}.out"));
    // Running, and past its start-up (it has logged the study line).
    wait_until(
        "task 1 to run",
        Duration::from_secs(60),
        || {
            queued(&[&task]).iter().any(|l| l.contains("RUNNING"))
                && std::fs::read_to_string(&log1).is_ok_and(|t| t.contains("elastic runs"))
        },
        &logs,
    );
    ok(Command::new("scancel").arg(&task));
    wait_until("the array tasks to end", Duration::from_secs(120), || queued(&[&array]).is_empty(), &logs);
    assert!(!killed.join(STUDY).join("summary.json").exists(), "no merge after a cancelled task");
    let stale = queued(&[&merge]);
    assert!(
        stale.len() == 1 && stale[0].contains("PENDING"),
        "the first merge waits on its dependency: {stale:?}"
    );

    let out = ok(xtask()
        .args(["study", &fixture(&format!("{STUDY}.json")), "--slurm", "--resubmit-missing", "--out"])
        .arg(&killed));
    assert!(
        stdout(&out).contains("# shards not complete: 1\n"),
        "only task 1 is incomplete: {}",
        stdout(&out)
    );

    let rec = submit(&killed, &["--resubmit-missing"]);
    assert_eq!(rec["array"], "1");
    let (array2, merge2) =
        (rec["array_job"].as_str().unwrap().to_string(), rec["merge_job"].as_str().unwrap().to_string());
    wait_until(
        "the resubmitted task and merge",
        Duration::from_secs(120),
        || queued(&[&array2, &merge2, &merge]).is_empty(),
        &logs,
    );
    assert_eq!(
        summary(&killed.join(STUDY)),
        reference,
        "after cancel + resubmit the summary differs from the local run"
    );
    eprintln!(
        "cancel + resubmit-missing: {:.1} s; whole Slurm test {:.1} s",
        t2.elapsed().as_secs_f64(),
        t0.elapsed().as_secs_f64()
    );
    std::fs::remove_dir_all(&base).ok();
}
