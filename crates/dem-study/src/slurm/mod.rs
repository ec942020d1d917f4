//! `cargo xtask study <name> --slurm`: hands a study's runs to Slurm as a job array (task `i`
//! runs shard `i/n`, balanced by expected cost) plus a merge job that depends on it;
//! `--resubmit-missing` resubmits only the shards whose runs are not all in the cache.

mod sbatch;
mod script;

use crate::runner::{Plan, PlannedJob};
use crate::CmdResult;
use crate::{shard, StudyOptions};
use script::{shell_quote, ScriptSpec};
use serde_json::json;
use std::path::{Path, PathBuf};

/// Array size when `--array-size` is not given (fewer if the study has fewer runs).
const DEFAULT_ARRAY_SIZE: usize = 16;

/// Slurm options of a study submission (`cargo xtask study --slurm ...`).
#[derive(Debug, Clone, Default)]
pub struct SlurmOptions {
    /// Write a Slurm job-array script and a merge script (and the sbatch commands) instead of
    /// running the study here.
    pub slurm: bool,
    /// Array tasks, i.e. shards (default: the number of runs, at most 16).
    pub array_size: Option<usize>,
    /// Slurm partition of the jobs.
    pub partition: Option<String>,
    /// Time limit per array task, `[D-]HH:MM:SS`.
    pub time: Option<String>,
    /// CPUs per array task (each shard runs that many runs in parallel).
    pub cpus_per_task: usize,
    /// Submit the array and the merge job with sbatch and print their job ids.
    pub submit: bool,
    /// List the shards whose runs are not all done; with --submit, resubmit only those array
    /// tasks and a new merge job.
    pub resubmit_missing: bool,
}

/// Checks a Slurm time limit: `MM`, `MM:SS`, `HH:MM:SS`, optionally with a `D-` day prefix.
fn valid_time(t: &str) -> bool {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let digits = |s: &str| !s.is_empty() && s.len() <= 3 && s.bytes().all(|b| b.is_ascii_digit());
    days.is_none_or(digits) && rest.split(':').count() <= 3 && rest.split(':').all(digits)
}

impl SlurmOptions {
    /// Checks the options, naming the bad one.
    pub fn validate(&self) -> CmdResult {
        if let Some(t) = &self.time {
            if !valid_time(t) {
                return Err(crate::StudyError::option(
                    "time",
                    format!("'{t}'"),
                    "a Slurm time limit such as 02:00:00 or 1-12:00:00",
                ));
            }
        }
        if let Some(p) = &self.partition {
            if p.is_empty() || !p.bytes().all(|b| b.is_ascii_alphanumeric() || b"_.,-".contains(&b)) {
                return Err(crate::StudyError::option(
                    "partition",
                    format!("'{p}'"),
                    "a partition name (letters, digits, _ . , -)",
                ));
            }
        }
        if self.cpus_per_task == 0 {
            return Err(crate::StudyError::option("cpus_per_task", 0, ">= 1"));
        }
        if self.array_size == Some(0) {
            return Err(crate::StudyError::option("array_size", 0, ">= 1"));
        }
        Ok(())
    }
}

/// The job list of a study, recorded by running its driver in plan mode (nothing computed).
fn plan(
    name: &str,
    opts: &StudyOptions,
    out: &Path,
) -> Result<(PathBuf, Vec<PlannedJob>), crate::StudyError> {
    if matches!(name, "all" | "list") {
        return Err(crate::StudyError::option(
            "slurm",
            format!("study '{name}'"),
            "one study at a time: submit the studies one by one",
        ));
    }
    if name == "table4" {
        return Err(format!(
            "study '{name}' has no runs to distribute (it is computed directly): run it locally"
        )
        .into());
    }
    let plan = Plan::default();
    let o = StudyOptions { plan: Some(plan.clone()), ..opts.clone() };
    crate::catalogue::run_named(name, &o, out)?;
    let mut lists = std::mem::take(&mut *plan.lock().map_err(|_| "plan lock poisoned")?);
    match lists.len() {
        1 => Ok(lists.remove(0)),
        0 => Err(format!(
            "study '{name}' has no runs to distribute (it is computed directly): run it without --slurm"
        )
        .into()),
        k => Err(format!("study '{name}' has {k} separate run sets; submit them one by one").into()),
    }
}

/// The study's name: the command-line name, or the `name` field of a study file.
fn label(name: &str) -> Result<String, crate::StudyError> {
    if !Path::new(name).is_file() {
        return Ok(name.to_string());
    }
    let v: serde_json::Value = crate::spec::load(Path::new(name))?;
    v["name"]
        .as_str()
        .map(str::to_string)
        .ok_or_else(|| crate::StudyError::Failed(format!("{name}: field 'name' missing or not a string")))
}

/// The release binary the jobs run: this one if it is a release build, else the release
/// build of this checkout, built now if missing.
fn release_binary(observer: &crate::events::ObserverHandle) -> Result<PathBuf, crate::StudyError> {
    let exe = std::env::current_exe()
        .and_then(|p| p.canonicalize())
        .map_err(|e| crate::StudyError::Failed(format!("own binary: {e}")))?;
    if !cfg!(debug_assertions) {
        return Ok(exe);
    }
    let root = crate::checkout_root();
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"));
    let bin = target.join("release").join("xtask");
    if !bin.is_file() {
        observer.note(format!("building the release binary {} for the jobs ...", bin.display()));
        let status = std::process::Command::new("cargo")
            .args(["build", "--release", "-p", "xtask"])
            .current_dir(&root)
            .status()
            .map_err(|e| crate::StudyError::Failed(format!("cargo build --release -p xtask: {e}")))?;
        if !status.success() || !bin.is_file() {
            return Err(format!(
                "cargo build --release -p xtask failed ({status}); the jobs need {}",
                bin.display()
            )
            .into());
        }
    }
    Ok(bin)
}

/// Array size of a campaign: `--array-size`, or that of the scripts written before (for
/// `--resubmit-missing`, which must keep it), or the default.
fn array_size(
    args: &SlurmOptions,
    recorded: Option<usize>,
    runs: usize,
    study: &str,
) -> Result<usize, crate::StudyError> {
    let n = match (args.array_size, recorded) {
        (Some(n), Some(r)) if args.resubmit_missing && n != r => {
            return Err(format!(
                "--array-size {n} differs from the {r} shards submitted before; --resubmit-missing keeps {r}"
            )
            .into())
        }
        (Some(n), _) => n,
        (None, Some(r)) if args.resubmit_missing => r,
        (None, _) if args.resubmit_missing => {
            return Err(format!(
                "--resubmit-missing: study {study} has no earlier --slurm scripts to resubmit"
            )
            .into())
        }
        (None, _) => runs.clamp(1, DEFAULT_ARRAY_SIZE),
    };
    if n > runs {
        return Err(crate::StudyError::option(
            "array_size",
            n,
            format!("exceeds the {runs} runs of study {study}; at most {runs}"),
        ));
    }
    Ok(n)
}

/// Compresses sorted indices for `--array` (`0-2,5`).
fn array_ranges(idx: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < idx.len() {
        let mut j = k;
        while j + 1 < idx.len() && idx[j + 1] == idx[j] + 1 {
            j += 1;
        }
        parts.push(if j == k { idx[k].to_string() } else { format!("{}-{}", idx[k], idx[j]) });
        k = j + 1;
    }
    parts.join(",")
}

/// Writes the scripts and, with `--submit`, submits them.
pub fn run(name: &str, args: &SlurmOptions, opts: &StudyOptions, out: &Path) -> CmdResult {
    args.validate()?;
    let sbatch = if args.submit { Some(sbatch::require_sbatch()?) } else { None };
    let (_, jobs) = plan(name, opts, out)?;
    let label = label(name)?;
    let dir = out.join(&label).join("slurm");
    std::fs::create_dir_all(dir.join("logs"))
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", dir.display())))?;
    let shards_file = dir.join("shards.json");
    let recorded = std::fs::read_to_string(&shards_file)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["array_size"].as_u64())
        .map(|n| n as usize);
    let n = array_size(args, recorded, jobs.len(), &label)?;
    let costs: Vec<(&str, f64)> = jobs.iter().map(|j| (j.id.as_str(), j.cost)).collect();
    let (owner, load) = (shard::assign(&costs, n), shard::loads(&costs, n));
    let study = if Path::new(name).is_file() {
        Path::new(name)
            .canonicalize()
            .map_err(|e| crate::StudyError::Failed(format!("{name}: {e}")))?
            .to_string_lossy()
            .into_owned()
    } else {
        name.to_string()
    };
    let spec = ScriptSpec {
        study,
        label: label.clone(),
        scale: opts.scale.clone(),
        seeds: opts.seeds,
        sets: opts.sets.clone(),
        tests: opts.tests.clone(),
        out: out.to_path_buf(),
        binary: release_binary(&opts.observer)?,
        root: crate::checkout_root(),
        array_size: n,
        cpus_per_task: args.cpus_per_task,
        partition: args.partition.clone(),
        time: args.time.clone(),
        dir: dir.clone(),
    };
    let (array_sh, merge_sh) = (dir.join("array.sh"), dir.join("merge.sh"));
    write_script(&array_sh, &spec.array_script())?;
    write_script(&merge_sh, &spec.merge_script())?;

    // Per shard: expected cost, runs, runs not done.
    let mut shards: Vec<(f64, Vec<String>, Vec<String>)> =
        load.iter().map(|&c| (c, Vec::new(), Vec::new())).collect();
    for (job, &s) in jobs.iter().zip(&owner) {
        shards[s].1.push(job.id.clone());
        if !job.done {
            shards[s].2.push(job.id.clone());
        }
    }
    let table = json!({
        "study": label, "scale": opts.scale, "seeds": opts.seeds, "array_size": n, "runs": jobs.len(),
        "shards": shards.iter().enumerate().map(|(i, s)| json!({"index": i, "cost": s.0, "runs": s.1, "missing": s.2})).collect::<Vec<_>>(),
    });
    crate::run_file::write_text(
        &shards_file,
        &serde_json::to_string_pretty(&table).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
    )?;
    let missing: Vec<usize> = (0..n).filter(|&i| !shards[i].2.is_empty()).collect();
    let mean = (load.iter().sum::<f64>() / n as f64).max(f64::MIN_POSITIVE);
    let (lo, hi) = load.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &c| (lo.min(c), hi.max(c)));
    opts.observer.note(format!(
        "study {label}: {} runs ({} done) in {n} shards, expected cost per shard {:.2}..{:.2} x the mean; scripts in {}",
        jobs.len(),
        jobs.iter().filter(|j| j.done).count(),
        lo / mean,
        hi / mean,
        dir.display()
    ));
    let indices = if args.resubmit_missing { Some(array_ranges(&missing)) } else { None };
    if args.resubmit_missing {
        if missing.is_empty() {
            opts.observer.send(crate::events::StudyEvent::Table(format!(
                "# every shard of the {n} is complete; only the merge is left"
            )));
        } else {
            opts.observer.send(crate::events::StudyEvent::Table(format!(
                "# shards not complete: {}",
                indices.as_deref().unwrap_or_default()
            )));
        }
    }
    // Only the merge is left when resubmitting with nothing missing.
    let need_array = !(args.resubmit_missing && missing.is_empty());
    let array_opts: Vec<String> =
        indices.iter().filter(|i| !i.is_empty()).map(|i| format!("--array={i}")).collect();

    let Some(sbatch) = sbatch else {
        opts.observer.send(crate::events::StudyEvent::Table("# submit with:".to_string()));
        if need_array {
            let mut cmd = vec!["jid=$(sbatch --parsable".to_string()];
            cmd.extend(array_opts.iter().cloned());
            cmd.push(format!("{})", shell_quote(&array_sh.to_string_lossy())));
            opts.observer.send(crate::events::StudyEvent::Table(cmd.join(" ").to_string()));
            opts.observer.send(crate::events::StudyEvent::Table(format!(
                "sbatch --parsable --dependency=afterok:${{jid%%;*}} {}",
                shell_quote(&merge_sh.to_string_lossy())
            )));
        } else {
            opts.observer.send(crate::events::StudyEvent::Table(format!(
                "sbatch --parsable {}",
                shell_quote(&merge_sh.to_string_lossy())
            )));
        }
        return Ok(());
    };

    let history_file = dir.join("submitted.json");
    let mut history: Vec<serde_json::Value> = std::fs::read_to_string(&history_file)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    if args.resubmit_missing {
        if let Some(last) = history.last() {
            if let Some(array) = last["array_job"].as_str() {
                let busy = sbatch::queued(array).unwrap_or_default();
                if !busy.is_empty() {
                    return Err(format!(
                        "array job {array} still has {} task(s) queued or running ({}); wait for them or `scancel {array}` before --resubmit-missing",
                        busy.len(),
                        busy.join(" ")
                    ).into());
                }
            }
            // The earlier merge waits on an array that can no longer succeed.
            if let Some(merge) = last["merge_job"].as_str() {
                if sbatch::queued(merge).is_some_and(|q| !q.is_empty()) && sbatch::cancel(merge) {
                    opts.observer.note(format!("cancelled the earlier merge job {merge}"));
                }
            }
        }
    }
    let array_job = if need_array { Some(sbatch::submit(&sbatch, &array_opts, &array_sh)?) } else { None };
    let dependency: Vec<String> = array_job.iter().map(|j| format!("--dependency=afterok:{j}")).collect();
    let merge_job = sbatch::submit(&sbatch, &dependency, &merge_sh)?;
    let array =
        if need_array { indices.clone().unwrap_or_else(|| format!("0-{}", n - 1)) } else { String::new() };
    let record = json!({"array_job": array_job, "array": array, "array_size": n, "merge_job": merge_job});
    history.push(record.clone());
    crate::run_file::write_text(
        &history_file,
        &serde_json::to_string_pretty(&history).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
    )?;
    match &array_job {
        Some(a) => opts.observer.note(format!(
            "submitted array job {a} (tasks {array} of {n}) and merge job {merge_job} after it"
        )),
        None => opts.observer.note(format!("submitted merge job {merge_job}")),
    }
    opts.observer.send(crate::events::StudyEvent::Table(format!("{record}")));
    Ok(())
}

/// Writes an executable script atomically.
fn write_script(path: &Path, text: &str) -> CmdResult {
    use std::os::unix::fs::PermissionsExt;
    crate::run_file::write_text(path, text)?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_and_bad_options_are_named() {
        for t in ["30", "02:00:00", "1-12:00:00", "90:00", "2-0"] {
            assert!(valid_time(t), "{t}");
        }
        for t in ["", "2h", "1:2:3:4", "-1", "01:xx:00"] {
            assert!(!valid_time(t), "{t}");
        }
        let bad = SlurmOptions { slurm: true, time: Some("2h".into()), ..SlurmOptions::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("option time"));
        let bad = SlurmOptions { slurm: true, cpus_per_task: 0, ..SlurmOptions::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("option cpus_per_task"));
        let bad = SlurmOptions {
            slurm: true,
            cpus_per_task: 1,
            partition: Some("a b".into()),
            ..SlurmOptions::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("option partition"));
    }

    #[test]
    fn array_size_defaults_caps_and_keeps_the_recorded_one() {
        let args = SlurmOptions { slurm: true, cpus_per_task: 1, ..SlurmOptions::default() };
        assert_eq!(array_size(&args, None, 5, "s").unwrap(), 5);
        assert_eq!(array_size(&args, None, 500, "s").unwrap(), DEFAULT_ARRAY_SIZE);
        let big = SlurmOptions { array_size: Some(9), ..args };
        assert!(array_size(&big, None, 5, "s").unwrap_err().to_string().contains("exceeds the 5 runs"));
        let re =
            SlurmOptions { slurm: true, cpus_per_task: 1, resubmit_missing: true, ..SlurmOptions::default() };
        assert_eq!(array_size(&re, Some(3), 10, "s").unwrap(), 3);
        assert!(array_size(&re, None, 10, "s").unwrap_err().to_string().contains("no earlier"));
        let re4 = SlurmOptions { array_size: Some(4), ..re };
        assert!(array_size(&re4, Some(3), 10, "s").unwrap_err().to_string().contains("keeps 3"));
    }

    #[test]
    fn array_indices_compress_to_ranges() {
        assert_eq!(array_ranges(&[1]), "1");
        assert_eq!(array_ranges(&[0, 1, 2, 5, 7, 8]), "0-2,5,7-8");
        assert_eq!(array_ranges(&[]), "");
    }
}
