//! Runs a study's jobs in parallel, each finished run written atomically and sealed to
//! `<dir>/runs/<id>.json` ([`super::run_file`]); a rerun loads finished runs instead of recomputing them, so a
//! killed study resumes where it stopped. Callers put a [`fingerprint`] of the settings into
//! `dir`, so changed settings start a fresh cache. A job that fails or panics is recorded as failed
//! (`<id>.failed.txt`) without stopping the others.

use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// One unit of work.
pub struct Job<T> {
    /// File-name-safe identifier.
    pub id: String,
    /// The computation.
    pub work: Box<dyn Fn() -> Result<T, String> + Send + Sync>,
}

/// A short, stable fingerprint of a run configuration (FNV-1a 64 of its JSON): run caches are
/// kept per fingerprint, so editing a study file never reuses runs made with other settings.
pub fn fingerprint<T: Serialize>(config: &T) -> String {
    let text = serde_json::to_string(config).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The outcome of each job: its id and its result or error message.
pub type Outcomes<T> = Vec<(String, Result<T, String>)>;

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Runs the jobs of shard `i` of `n` (`opts.shard`; job k belongs to shard `k % n`) on
/// `opts.jobs` threads; returns `(id, result)` in job order for the jobs of this shard. With
/// `opts.merge` nothing is computed: every job is read from the cache (all shards) and the
/// missing ones are reported as failed.
pub fn run_jobs<T: Serialize + DeserializeOwned + Send>(
    dir: &Path,
    jobs: Vec<Job<T>>,
    opts: &super::StudyOptions,
) -> Result<Outcomes<T>, String> {
    let (threads, shard) = (opts.jobs, if opts.merge { (0, 1) } else { opts.shard });
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).map_err(|e| format!("{}: {e}", runs.display()))?;
    let mine: Vec<Job<T>> =
        jobs.into_iter().enumerate().filter(|(k, _)| k % shard.1 == shard.0).map(|(_, j)| j).collect();
    let total = mine.len();
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let log = Mutex::new(());
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    let path_of = |id: &str| -> PathBuf { runs.join(format!("{id}.json")) };
    let results: Outcomes<T> = pool.install(|| {
        use rayon::prelude::*;
        mine.par_iter()
            .map(|job| {
                let path = path_of(&job.id);
                if let Some(v) = super::run_file::read::<T>(&path) {
                    done.fetch_add(1, Ordering::SeqCst);
                    return (job.id.clone(), Ok(v));
                }
                if opts.merge {
                    return (
                        job.id.clone(),
                        Err("not in the cache: run the study (or its shards) first".into()),
                    );
                }
                let t0 = Instant::now();
                let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (job.work)()))
                    .unwrap_or_else(|p| {
                        let msg = p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_else(|| "unknown panic".into());
                        Err(format!("panicked: {msg}"))
                    });
                let outcome = match outcome {
                    Ok(v) => super::run_file::write(&path, &v).map(|_| v),
                    Err(e) => {
                        let _ = write_atomic(&runs.join(format!("{}.failed.txt", job.id)), &e);
                        Err(e)
                    }
                };
                let k = done.fetch_add(1, Ordering::SeqCst) + 1;
                let elapsed = start.elapsed().as_secs_f64();
                let _guard = log.lock();
                let status = if outcome.is_ok() { "done" } else { "FAILED" };
                eprintln!(
                    "  [{k:>3}/{total}] {:<28} {status} in {:>6.1} s   elapsed {:>6.0} s",
                    job.id,
                    t0.elapsed().as_secs_f64(),
                    elapsed
                );
                (job.id.clone(), outcome)
            })
            .collect()
    });
    Ok(results)
}
