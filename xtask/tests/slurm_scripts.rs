//! `study --slurm` without a Slurm: the generated scripts run by bash shard by shard cover
//! every run exactly once and merge to the local run's summary; `--submit` calls sbatch
//! with the array and the dependent merge (a fake sbatch), or fails clearly without one.

mod common;

use common::*;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// A fake `sbatch` that logs its arguments to `<dir>/calls` and prints job ids 101, 102, ...
fn fake_sbatch(dir: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let d = dir.display();
    let script = format!(
        "#!/bin/sh\nn=0\n[ -f {d}/count ] && read n < {d}/count\nn=$((n + 1))\necho $n > {d}/count\necho \"$*\" >> {d}/calls\necho \"$((100 + n));ci\"\n"
    );
    std::fs::write(dir.join("sbatch"), script).unwrap();
    std::fs::set_permissions(dir.join("sbatch"), std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn calls(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("calls")).unwrap_or_default().lines().map(str::to_string).collect()
}

#[test]
fn scripts_shard_every_run_once_and_merge_to_the_local_summary() {
    let base = scratch("slurm-scripts");
    let study = fixture("shard-modulus.json");
    let (local, cluster) = (base.join("local"), base.join("cluster"));
    ok(xtask().args(["study", &study, "--jobs", "2", "--out"]).arg(&local));

    let out = ok(xtask()
        .args(["study", &study, "--slurm", "--array-size", "3", "--cpus-per-task", "1"])
        .arg("--out")
        .arg(&cluster));
    let printed = stdout(&out);
    let slurm = cluster.join("shard-modulus/slurm");
    let (array_sh, merge_sh) = (slurm.join("array.sh"), slurm.join("merge.sh"));
    assert!(printed.contains(&format!("jid=$(sbatch --parsable {})", array_sh.display())), "{printed}");
    assert!(
        printed
            .contains(&format!("sbatch --parsable --dependency=afterok:${{jid%%;*}} {}", merge_sh.display())),
        "{printed}"
    );
    let text = std::fs::read_to_string(&array_sh).unwrap();
    assert!(text.contains("#SBATCH --array=0-2\n"), "{text}");
    assert!(text.contains(&format!(
        "BIN={}\n",
        Path::new(env!("CARGO_BIN_EXE_xtask")).canonicalize().unwrap().display()
    )));
    assert!(text.contains(&format!("--out {}", cluster.display())), "{text}");
    assert!(slurm.join("logs").is_dir(), "Slurm does not create the log directory itself");

    let shards = planned_shards(&slurm);
    assert_eq!(shards.len(), 3);
    let all: BTreeSet<String> = shards.iter().flatten().cloned().collect();
    assert_eq!(all.len(), shards.iter().map(|s| s.len()).sum::<usize>(), "a run in two shards: {shards:?}");
    assert_eq!(all, runs_in(&local.join("shard-modulus")), "the shards cover exactly the study's runs");

    // Run the array script as Slurm would, task by task: each adds exactly its shard's runs.
    let study_dir = cluster.join("shard-modulus");
    for (i, expected) in shards.iter().enumerate() {
        let before = runs_in(&study_dir);
        ok(Command::new("bash").arg(&array_sh).env("SLURM_ARRAY_TASK_ID", i.to_string()));
        let added: BTreeSet<String> = runs_in(&study_dir).difference(&before).cloned().collect();
        assert_eq!(&added, expected, "task {i} ran other runs than its shard");
    }
    assert!(!study_dir.join("summary.json").exists(), "shards do not summarise");

    // Nothing missing; then lose one run of shard 2 and ask again.
    let out = ok(xtask().args(["study", &study, "--slurm", "--resubmit-missing", "--out"]).arg(&cluster));
    assert!(stdout(&out).contains("every shard of the 3 is complete"), "{}", stdout(&out));
    let lost = shards[2].iter().next().unwrap();
    let cache = std::fs::read_dir(&study_dir)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with("cache-"))
        .unwrap();
    std::fs::remove_file(cache.path().join("runs").join(format!("{lost}.json"))).unwrap();
    let out = ok(xtask().args(["study", &study, "--slurm", "--resubmit-missing", "--out"]).arg(&cluster));
    let printed = stdout(&out);
    assert!(printed.contains("# shards not complete: 2\n"), "{printed}");
    assert!(
        printed.contains(&format!("jid=$(sbatch --parsable --array=2 {})", array_sh.display())),
        "{printed}"
    );

    // Resubmit through a fake sbatch: only task 2, then a merge after it.
    let bin = base.join("fakebin");
    std::fs::create_dir_all(&bin).unwrap();
    fake_sbatch(&bin);
    let out = ok(xtask()
        .args(["study", &study, "--slurm", "--resubmit-missing", "--submit", "--out"])
        .arg(&cluster)
        .env("PATH", &bin));
    let record: serde_json::Value = serde_json::from_str(stdout(&out).lines().last().unwrap()).unwrap();
    assert_eq!(record["array_job"], "101");
    assert_eq!(record["merge_job"], "102");
    assert_eq!(record["array"], "2");
    assert_eq!(
        calls(&bin),
        vec![
            format!("--parsable --array=2 {}", array_sh.display()),
            format!("--parsable --dependency=afterok:101 {}", merge_sh.display())
        ]
    );
    ok(Command::new("bash").arg(&array_sh).env("SLURM_ARRAY_TASK_ID", "2"));
    assert!(runs_in(&study_dir).contains(lost));
    ok(Command::new("bash").arg(&merge_sh));
    assert_eq!(
        summary(&study_dir),
        summary(&local.join("shard-modulus")),
        "merged shards differ from the local run"
    );
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn submit_calls_sbatch_for_the_array_then_the_dependent_merge() {
    let base = scratch("slurm-submit");
    let bin = base.join("fakebin");
    std::fs::create_dir_all(&bin).unwrap();
    fake_sbatch(&bin);
    let study = fixture("shard-modulus.json");
    let out = ok(xtask()
        .args([
            "study",
            &study,
            "--slurm",
            "--array-size",
            "4",
            "--partition",
            "short",
            "--time",
            "00:10:00",
            "--submit",
            "--out",
        ])
        .arg(&base)
        .env("PATH", &bin));
    let record: serde_json::Value = serde_json::from_str(stdout(&out).lines().last().unwrap()).unwrap();
    assert_eq!((record["array_job"].as_str(), record["merge_job"].as_str()), (Some("101"), Some("102")));
    assert_eq!(record["array"], "0-3");
    let slurm = base.join("shard-modulus/slurm");
    assert_eq!(
        calls(&bin),
        vec![
            format!("--parsable {}", slurm.join("array.sh").display()),
            format!("--parsable --dependency=afterok:101 {}", slurm.join("merge.sh").display())
        ]
    );
    let text = std::fs::read_to_string(slurm.join("array.sh")).unwrap();
    for line in ["#SBATCH --array=0-3\n", "#SBATCH --partition=short\n", "#SBATCH --time=00:10:00\n"] {
        assert!(text.contains(line), "missing {line:?}:\n{text}");
    }
    let history: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(slurm.join("submitted.json")).unwrap()).unwrap();
    assert_eq!(history[0]["array_job"], "101");
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn submit_without_sbatch_on_path_is_a_clear_error() {
    let base = scratch("slurm-nosbatch");
    let empty = base.join("empty-bin");
    std::fs::create_dir_all(&empty).unwrap();
    let out = xtask()
        .args(["study", &fixture("shard-modulus.json"), "--slurm", "--submit", "--out"])
        .arg(&base)
        .env("PATH", &empty)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("--submit needs Slurm's `sbatch`, which is not on PATH"), "{err}");
    assert!(err.contains("drop --submit"), "the error says what to do instead: {err}");
    assert!(!base.join("shard-modulus/slurm/submitted.json").exists());
}

#[test]
fn bad_slurm_options_are_named() {
    let base = scratch("slurm-bad");
    let study = fixture("shard-modulus.json");
    for (args, needle) in [
        (vec!["--array-size", "11"], "--array-size 11: exceeds the 10 runs"),
        (vec!["--array-size", "0"], "--array-size 0: >= 1"),
        (vec!["--time", "2h"], "--time '2h': a Slurm time limit"),
        (vec!["--resubmit-missing"], "no earlier --slurm scripts"),
    ] {
        let out =
            xtask().args(["study", &study, "--slurm"]).args(&args).arg("--out").arg(&base).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(needle), "{args:?}: {err}");
    }
    let out = xtask().args(["study", "table4", "--slurm", "--out"]).arg(&base).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("no runs to distribute"));
    let out = xtask().args(["study", &study, "--submit"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("--slurm"), "--submit alone names --slurm");
    std::fs::remove_dir_all(&base).ok();
}
