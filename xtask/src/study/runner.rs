//! Runs a study's jobs in parallel, each finished run written atomically and sealed to
//! `<dir>/runs/<id>.json` ([`super::run_file()`]); a rerun loads finished runs instead of recomputing them, so a
//! killed study resumes where it stopped. Callers put a [`fingerprint`] of the settings into
//! `dir`, so changed settings start a fresh cache. A job that fails or panics is recorded as failed
//! (`<id>.failed.txt`) without stopping the others. Shards split the jobs by expected cost
//! ([`super::shard`]); each shard writes only its own run files.

use super::records::Records;
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// One unit of work.
pub struct Job<T> {
    /// File-name-safe identifier.
    pub id: String,
    /// Expected cost relative to the other jobs of the study ([`super::cost::run_cost`]), used
    /// to balance shards.
    pub cost: f64,
    /// The computation.
    pub work: Box<dyn Fn() -> Result<T, String> + Send + Sync>,
}

/// Revision of the results: bump it with any change that alters what the same settings
/// compute (a new genesis or contact algorithm, say). Changed defaults need no bump: the
/// [`fingerprint`] covers them.
pub const RESULTS_REVISION: u32 = 5;

/// The defaults every run inherits (genesis, Table 2, UCS and bending settings) and
/// [`RESULTS_REVISION`], as JSON.
fn model_defaults(revision: u32) -> String {
    let defaults = serde_json::json!({
        "revision": revision,
        "pack": dem_pack::PackSpec::default(),
        "material": dem_core::Material::table2(),
        "ucs": dem_tests::ucs::UcsConfig::default(),
        "adaptive": dem_tests::loading::AdaptiveLoading::RECOMMENDED,
        "adaptive_bending": dem_tests::loading::AdaptiveLoading::RECOMMENDED_BENDING,
        "bending": dem_tests::bending::BendConfig::default(),
    });
    defaults.to_string()
}

/// A short, stable fingerprint of a run configuration and of the model defaults (FNV-1a 64 of
/// their JSON): run caches are kept per fingerprint, so neither an edited study file nor a
/// new version with other defaults reuses runs made with other settings.
pub fn fingerprint<T: Serialize>(config: &T) -> String {
    fingerprint_at(config, RESULTS_REVISION)
}

/// The [`fingerprint`] that the same settings had under results revision `revision` (the
/// other model defaults as today's): where the records of an older revision live.
pub fn fingerprint_at<T: Serialize>(config: &T, revision: u32) -> String {
    let text = serde_json::to_string(config).unwrap_or_default() + &model_defaults(revision);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The outcome of each job: its id and its result or error message.
pub type Outcomes<T> = Vec<Outcome<T>>;

/// A job's id and its result or error message.
pub type Outcome<T> = (String, Result<T, String>);

/// A job as a planner sees it (see [`Plan`]).
#[derive(Debug, Clone, Serialize)]
pub struct PlannedJob {
    /// Id of the job.
    pub id: String,
    /// Expected relative cost.
    pub cost: f64,
    /// Whether its run file is in the cache already.
    pub done: bool,
}

/// With [`super::StudyOptions::plan`] set, `run_jobs` runs nothing and records here, per
/// call, the run directory and the full job list in job order.
pub type Plan = Arc<Mutex<Vec<(PathBuf, Vec<PlannedJob>)>>>;

/// Writes `text` to `path` through a temporary file and a rename. The temporary file is
/// named after the process, so concurrent shards never write into each other's.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Whether the run file of a job is in the cache and readable as a `T`.
fn cached<T: DeserializeOwned>(path: &Path) -> Option<T> {
    super::run_file::read::<T>(path)
}

/// Runs the jobs of shard `i` of `n` (`opts.shard`, assigned by [`super::shard::assign`] over
/// the ids and costs) on `opts.jobs` threads; returns `(id, result)` in job order for the jobs
/// of this shard. With `opts.merge` nothing is computed: every job is read from the cache (all
/// shards) and the missing ones are reported as failed. With `opts.plan` nothing is computed
/// nor read: the job list is recorded in the plan and no outcomes are returned.
pub fn run_jobs<T: Serialize + DeserializeOwned + Send>(
    dir: &Path,
    jobs: Vec<Job<T>>,
    opts: &super::StudyOptions,
) -> Result<Outcomes<T>, String> {
    run_jobs_recorded(dir, jobs, opts, None)
}

/// As [`run_jobs`], with committed [`Records`]: a job whose run file is missing from the cache
/// is read from its record if there is one (computing nothing), and every run finished or
/// found in the cache gets its record written if it has none yet.
pub fn run_jobs_recorded<T: Serialize + DeserializeOwned + Send>(
    dir: &Path,
    jobs: Vec<Job<T>>,
    opts: &super::StudyOptions,
    records: Option<&Records<T>>,
) -> Result<Outcomes<T>, String> {
    let (threads, shard) = (opts.jobs, if opts.merge { (0, 1) } else { opts.shard });
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).map_err(|e| format!("{}: {e}", runs.display()))?;
    let path_of = |id: &str| -> PathBuf { runs.join(format!("{id}.json")) };
    if let Some(plan) = &opts.plan {
        let list = jobs
            .iter()
            .map(|j| PlannedJob {
                id: j.id.clone(),
                cost: j.cost,
                done: cached::<T>(&path_of(&j.id)).is_some() || records.is_some_and(|r| r.has(&j.id)),
            })
            .collect();
        plan.lock().map_err(|_| "plan lock poisoned".to_string())?.push((runs.clone(), list));
        return Ok(Vec::new());
    }
    let owner =
        super::shard::assign(&jobs.iter().map(|j| (j.id.as_str(), j.cost)).collect::<Vec<_>>(), shard.1);
    let mine: Vec<Job<T>> =
        jobs.into_iter().zip(owner).filter(|(_, s)| *s == shard.0).map(|(j, _)| j).collect();
    let total = mine.len();
    let done = AtomicUsize::new(0);
    // Expected cost computed in this invocation and still to come, for the ETA.
    let costs = Mutex::new((0.0_f64, mine.iter().map(|j| j.cost).sum::<f64>()));
    let start = Instant::now();
    let log = Mutex::new(());
    let bar = progress_bar(total);
    // One worker per parallel job, each with its own pool of an equal share of the cores for
    // the job's parallel loops: in one shared pool a worker waiting inside its job's loop may
    // steal a whole other job and leave its own suspended until that one ends.
    let workers = threads.min(total).max(1);
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let pools = (0..workers)
        .map(|_| rayon::ThreadPoolBuilder::new().num_threads((cores / workers).max(1)).build())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    let run_one = |job: &Job<T>| -> Outcome<T> {
        let path = path_of(&job.id);
        let found = cached::<T>(&path)
            .inspect(|v| {
                // A run cached before its scale kept records gets its record now.
                if let Some(r) = records {
                    if let Err(e) = r.write(&job.id, v) {
                        eprintln!("  record of {} not written: {e}", job.id);
                    }
                }
            })
            .or_else(|| records.and_then(|r| r.read(&job.id)));
        if let Some(v) = found {
            done.fetch_add(1, Ordering::SeqCst);
            costs.lock().unwrap_or_else(|e| e.into_inner()).1 -= job.cost;
            if let Some(b) = &bar {
                b.inc(1);
            }
            return (job.id.clone(), Ok(v));
        }
        if opts.merge {
            return (job.id.clone(), Err("not in the cache: run the study (or its shards) first".into()));
        }
        let t0 = Instant::now();
        let outcome =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (job.work)())).unwrap_or_else(|p| {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "unknown panic".into());
                Err(format!("panicked: {msg}"))
            });
        let failure_note = runs.join(format!("{}.failed.txt", job.id));
        let outcome = match outcome {
            Ok(v) => super::run_file::write(&path, &v)
                .and_then(|_| records.map_or(Ok(()), |r| r.write(&job.id, &v)))
                .map(|_| {
                    // A retried run that now succeeds leaves no stale failure note.
                    let _ = std::fs::remove_file(&failure_note);
                    v
                }),
            Err(e) => {
                let _ = write_atomic(&failure_note, &e);
                Err(e)
            }
        };
        let k = done.fetch_add(1, Ordering::SeqCst) + 1;
        let (computed, remaining) = {
            let mut c = costs.lock().unwrap_or_else(|e| e.into_inner());
            c.0 += job.cost;
            c.1 -= job.cost;
            *c
        };
        let elapsed = start.elapsed().as_secs_f64();
        let _guard = log.lock();
        let status = if outcome.is_ok() { "done" } else { "FAILED" };
        let line = format!(
            "  [{k:>3}/{total}] {:<28} {status} in {:>6.1} s   elapsed {:>6.0} s",
            job.id,
            t0.elapsed().as_secs_f64(),
            elapsed
        );
        match &bar {
            Some(b) => {
                b.println(line);
                b.inc(1);
            }
            // Remaining time from the expected cost still to come at the rate the finished
            // runs of this invocation went (jobs differ in cost by several times).
            None => {
                let eta = if computed > 0.0 { elapsed * remaining.max(0.0) / computed } else { 0.0 };
                eprintln!("{line}   eta {eta:>6.0} s")
            }
        }
        (job.id.clone(), outcome)
    };
    // Largest expected cost first, each worker taking the next job when it is free (longest
    // processing time first): started in list order, two cheap jobs on one worker could leave
    // the last expensive job to run alone at the end.
    let mut order: Vec<usize> = (0..total).collect();
    order.sort_by(|&a, &b| mine[b].cost.total_cmp(&mine[a].cost).then(a.cmp(&b)));
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Outcome<T>>>> = (0..total).map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for pool in &pools {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(&index) = order.get(k) else { break };
                let outcome = pool.install(|| run_one(&mine[index]));
                *slots[index].lock().unwrap_or_else(|e| e.into_inner()) = Some(outcome);
            });
        }
    });
    let results: Outcomes<T> = slots
        .into_iter()
        .zip(&mine)
        .map(|(slot, job)| {
            slot.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .unwrap_or_else(|| (job.id.clone(), Err("not run".into())))
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(results)
}

/// A progress bar with counts, elapsed time and ETA when stderr is a terminal; `None`
/// otherwise (then every finished run is logged as a plain line with its ETA).
fn progress_bar(total: usize) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() || total == 0 {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    let style = indicatif::ProgressStyle::with_template(
        "  {bar:40.cyan/blue} {pos}/{len} runs   elapsed {elapsed}   eta {eta}",
    )
    .ok()?;
    bar.set_style(style);
    Some(bar)
}
