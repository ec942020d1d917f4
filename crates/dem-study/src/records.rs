//! Committed run records: a compact copy of each finished run of a scale with `"records":
//! true`, written into the repository (`studies/results/<runs>-<scale>-<fingerprint>/<id>.json`)
//! so that a fresh clone regenerates a study's summary and figure from them, and a half-done
//! campaign resumes on another machine. The full run (crack lists, specimens, snapshots) stays
//! in the git-ignored cache.

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Format name of record files.
pub const RECORD_FORMAT: &str = "ceramdem-record";
/// Version of the record file format.
pub const RECORD_VERSION: u32 = 1;

/// The folder under the project root that holds the committed records by default.
pub const DEFAULT_DIR: &str = "studies/results";

/// One record file: the compact run and what produced it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Record<T> {
    /// [`crate::fingerprint::RESULTS_REVISION`] of the code that computed the run.
    pub results_revision: u32,
    /// Package version and git commit of the code that computed the run.
    pub code_version: CodeVersion,
    /// The run in its compact form.
    pub run: T,
}

/// The package version and the git commit (`-dirty` with uncommitted changes).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CodeVersion {
    /// Cargo package version.
    pub package: String,
    /// Short git commit.
    pub git_commit: String,
}

impl CodeVersion {
    /// The version of this build and checkout.
    pub fn current() -> CodeVersion {
        let p = crate::provenance::provenance();
        let text = |k: &str| p.get(k).and_then(|v| v.as_str()).unwrap_or("unknown").to_string();
        CodeVersion { package: text("package"), git_commit: text("git_commit") }
    }
}

/// Where the records of one run directory live, and how a run is made compact.
pub struct Records<T> {
    /// The folder of this code's results revision: records are read and written here.
    pub dir: PathBuf,
    /// Folders of older results revisions accepted by `--accept-revision`, read only.
    pub accepted: Vec<(u32, PathBuf)>,
    /// The compact form of a run (heavy fields such as crack lists dropped).
    pub compact: fn(&T) -> T,
    /// How many runs were taken from an accepted older revision.
    pub older_used: AtomicUsize,
}

impl<T: Serialize + DeserializeOwned> Records<T> {
    /// Records under `root` for the run directory named `name` (`<runs>-<scale>`) whose
    /// settings have the fingerprint `fingerprint_at(revision)` for each results revision;
    /// `accept` lists the older revisions whose records may stand in.
    pub fn new(
        root: &Path,
        name: &str,
        fingerprint_at: impl Fn(u32) -> String,
        accept: &[u32],
        compact: fn(&T) -> T,
    ) -> Records<T> {
        let current = crate::fingerprint::RESULTS_REVISION;
        let dir_of = |rev: u32| root.join(format!("{name}-{}", fingerprint_at(rev)));
        Records {
            dir: dir_of(current),
            accepted: accept.iter().filter(|&&r| r != current).map(|&r| (r, dir_of(r))).collect(),
            compact,
            older_used: AtomicUsize::new(0),
        }
    }

    fn path(dir: &Path, id: &str) -> PathBuf {
        dir.join(format!("{id}.json"))
    }

    /// Whether the record of `id` exists for this revision or an accepted one.
    pub fn has(&self, id: &str) -> bool {
        std::iter::once(&self.dir)
            .chain(self.accepted.iter().map(|(_, d)| d))
            .any(|d| Self::path(d, id).is_file())
    }

    /// The recorded run `id`: this revision's record, else an accepted older one (counted in
    /// [`Records::older_used`]). A damaged record is treated as missing.
    pub fn read(&self, id: &str) -> Option<T> {
        if let Some(r) = read_record::<T>(&Self::path(&self.dir, id)) {
            return Some(r.run);
        }
        for (revision, dir) in &self.accepted {
            if let Some(r) =
                read_record::<T>(&Self::path(dir, id)).filter(|r| r.results_revision == *revision)
            {
                self.older_used.fetch_add(1, Ordering::SeqCst);
                return Some(r.run);
            }
        }
        None
    }

    /// Writes the compact record of `run` unless this revision's record exists already.
    pub fn write(&self, id: &str, run: &T) -> Result<(), String> {
        let path = Self::path(&self.dir, id);
        if path.is_file() {
            return Ok(());
        }
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("{}: {e}", self.dir.display()))?;
        let record = Record {
            results_revision: crate::fingerprint::RESULTS_REVISION,
            code_version: CodeVersion::current(),
            run: (self.compact)(run),
        };
        write_record(&path, &record)
    }
}

/// Reads a record file; `None` if it is missing, damaged or not a record.
pub fn read_record<T: DeserializeOwned>(path: &Path) -> Option<Record<T>> {
    let text = std::fs::read_to_string(path).ok()?;
    let json = dem_core::files::unseal(path, &text, RECORD_FORMAT, RECORD_VERSION).ok()?;
    serde_json::from_str(json).ok()
}

/// Writes a record sealed (length and checksum in a header line) through a flushed
/// temporary file and a rename, as run files are.
fn write_record<T: Serialize>(path: &Path, record: &Record<T>) -> Result<(), String> {
    let json = serde_json::to_string(record).map_err(|e| e.to_string())?;
    let sealed = dem_core::files::seal(RECORD_FORMAT, RECORD_VERSION, &json);
    dem_core::files::write_atomic_shared(path, sealed.as_bytes()).map_err(|e| e.to_string())
}

/// Keeps at most `n` points of a curve, evenly by index, always with the first and last
/// points and the one where `key` is largest (the peak of a stress-strain curve).
pub fn decimate<P: Copy>(points: &[P], n: usize, key: impl Fn(&P) -> f64) -> Vec<P> {
    if points.len() <= n || n < 3 {
        return points.to_vec();
    }
    let peak = (0..points.len()).max_by(|&a, &b| key(&points[a]).total_cmp(&key(&points[b]))).unwrap_or(0);
    let last = points.len() - 1;
    let mut keep: Vec<usize> = (0..n - 1).map(|k| k * last / (n - 2)).collect();
    keep.push(peak);
    keep.sort_unstable();
    keep.dedup();
    keep.into_iter().map(|i| points[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_the_ends_and_the_peak_within_the_budget() {
        let curve: Vec<(f64, f64)> =
            (0..1000).map(|i| (i as f64, if i == 517 { 9.0 } else { 1.0 })).collect();
        let kept = decimate(&curve, 100, |p| p.1);
        assert!(kept.len() <= 100, "{}", kept.len());
        assert_eq!(kept.first(), curve.first());
        assert_eq!(kept.last(), curve.last());
        assert!(kept.iter().any(|p| p.0 == 517.0));
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0));
        let short = &curve[..50];
        assert_eq!(decimate(short, 100, |p| p.1), short.to_vec());
    }

    #[test]
    fn records_are_written_once_read_back_and_older_revisions_only_when_accepted() {
        let root = std::env::temp_dir().join(format!("xtask-records-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let fp = |rev: u32| format!("fp{rev}");
        let compact = |v: &Vec<u32>| v[..1].to_vec();
        let records: Records<Vec<u32>> = Records::new(&root, "runs-full", fp, &[], compact);
        assert!(!records.has("a"));
        records.write("a", &vec![7, 8, 9]).unwrap();
        assert!(records.has("a"));
        assert_eq!(records.read("a"), Some(vec![7]));
        // Written once: a second write keeps the first record.
        records.write("a", &vec![1, 2]).unwrap();
        assert_eq!(records.read("a"), Some(vec![7]));
        // A damaged record is missing, never read.
        let path = records.dir.join("a.json");
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, text.replace('7', "6")).unwrap();
        assert_eq!(records.read("a"), None);
        // An older revision's record stands in only when accepted.
        let current = crate::fingerprint::RESULTS_REVISION;
        let old_dir = root.join(format!("runs-full-fp{}", current - 1));
        std::fs::create_dir_all(&old_dir).unwrap();
        let old = Record {
            results_revision: current - 1,
            code_version: CodeVersion { package: "0".into(), git_commit: "x".into() },
            run: vec![3u32],
        };
        write_record(&old_dir.join("b.json"), &old).unwrap();
        assert_eq!(records.read("b"), None);
        let accepting: Records<Vec<u32>> = Records::new(&root, "runs-full", fp, &[current - 1], compact);
        assert!(accepting.has("b"));
        assert_eq!(accepting.read("b"), Some(vec![3]));
        assert_eq!(accepting.older_used.load(Ordering::SeqCst), 1);
        let _ = std::fs::remove_dir_all(&root);
    }

    /// The summary (parsed, and its text) of `study --scale full` in merge mode. Merge mode
    /// computes nothing: a run missing from the records (or recorded under other settings, so
    /// under another fingerprint) fails the study instead.
    fn full_scale_summary_from_records(study: &str) -> (serde_json::Value, String) {
        let out = std::env::temp_dir().join(format!("dem-study-{study}-records-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let opts = crate::StudyOptions { merge: true, ..crate::StudyOptions::local("full", None, 1) };
        crate::catalogue::run_named(study, &opts, &out)
            .unwrap_or_else(|e| panic!("{study} --scale full from the records: {e}"));
        let text = std::fs::read_to_string(out.join(study).join("summary.json")).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        (serde_json::from_str(&text).unwrap(), text)
    }

    #[test]
    fn the_committed_full_scale_records_give_fig7_without_computing_a_run() {
        let (summary, text) = full_scale_summary_from_records("fig7");
        let points = summary["points"].as_array().unwrap();
        // Five seeds of the intact specimen and of N = 30, b2 = 30 um at three aspect ratios.
        assert_eq!(points.len(), 20, "{text}");
        assert_eq!(summary["seeds"], serde_json::json!([1, 2, 3, 4, 5]));
        for p in points {
            let ucs = p["ucs_mpa"].as_f64().unwrap();
            assert!(ucs > 500.0 && ucs < 3000.0, "{p}");
            assert!(["A", "B", "C"].contains(&p["mode"].as_str().unwrap()), "{p}");
        }
    }

    #[test]
    fn the_committed_full_scale_records_give_fig13_without_computing_a_run() {
        let (summary, text) = full_scale_summary_from_records("fig13");
        let rows = summary["rows"].as_array().unwrap();
        // 3 aspect ratios x 5 counts x 4 semi-minor axes, each at five seeds.
        assert_eq!(rows.len(), 60, "{text}");
        assert_eq!(summary["E0_GPa"]["seeds"], 5);
        for r in rows {
            assert_eq!(r["E_over_E0"]["seeds"], 5, "{r}");
            let (e, density) = (r["E_over_E0"]["mean"].as_f64().unwrap(), r["density"].as_f64().unwrap());
            assert!(e > 0.3 && e < 1.0, "{r}");
            // Dilute pores: within 0.05 of Mori-Tanaka, computed here from p and q.
            if density < 0.05 {
                let mt = homog::mori_tanaka(r["p"].as_f64().unwrap(), r["q"].as_f64().unwrap()).unwrap();
                assert!((e - mt).abs() < 0.05, "E/E0 {e} against Mori-Tanaka {mt}: {r}");
            }
        }
    }
}
