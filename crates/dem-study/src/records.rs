//! Committed run records: a compact copy of each finished run of a scale with `"records":
//! true`, written into the repository (`studies/results/<runs>-<scale>-<fingerprint>/<id>.json`)
//! so that a fresh clone regenerates a study's summary and figure from them, and a half-done
//! campaign resumes on another machine. The full run (crack lists, specimens, snapshots) stays
//! in the git-ignored cache.

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Format name of record files.
pub const RECORD_FORMAT: &str = "ceramdem-record";
/// Version of the record file format: 2 keeps a strength run's cracks and displacement
/// fields; version 1 records (without them) still load.
pub const RECORD_VERSION: u32 = 2;

/// The oldest record version this build reads.
pub const OLDEST_RECORD_VERSION: u32 = 1;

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
    /// With [`Records::upgrading`]: whether a record holds all that this version keeps, and
    /// the check that a recomputed run reproduces an old record.
    pub upgrade: Option<Upgrade<T>>,
}

/// How records written by older code are recomputed in place ([`Records::upgrading`]).
pub struct Upgrade<T> {
    /// Whether a record holds everything this version keeps (else it is recomputed).
    pub complete: fn(&T) -> bool,
    /// `Ok` if the recomputed run (second) reproduces the old record (first) in every old
    /// field; the error names the fields that differ.
    pub same: fn(&T, &T) -> Result<(), crate::StudyError>,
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
            upgrade: None,
        }
    }

    /// These records, with every record that `complete` finds lacking recomputed: such a run
    /// counts as missing, and its new record replaces the old one only if `same` finds the
    /// recomputation equal in every old field (otherwise the old record stays and the run
    /// fails with the differing fields named).
    pub fn upgrading(
        self,
        complete: fn(&T) -> bool,
        same: fn(&T, &T) -> Result<(), crate::StudyError>,
    ) -> Records<T> {
        Records { upgrade: Some(Upgrade { complete, same }), ..self }
    }

    /// Whether the record of `id` is to be recomputed ([`Records::upgrading`]).
    pub fn needs_upgrade(&self, id: &str) -> bool {
        self.upgrade.as_ref().is_some_and(|u| {
            read_record::<T>(&Self::path(&self.dir, id)).is_some_and(|r| !(u.complete)(&r.run))
        })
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

    /// Writes the compact record of `run` unless this revision's record exists already (or,
    /// upgrading, replaces an incomplete record that `run` reproduces).
    pub fn write(&self, id: &str, run: &T) -> Result<(), crate::StudyError> {
        let path = Self::path(&self.dir, id);
        if path.is_file() {
            let Some(u) = &self.upgrade else { return Ok(()) };
            let Some(old) = read_record::<T>(&path) else { return Ok(()) };
            if (u.complete)(&old.run) {
                return Ok(());
            }
            (u.same)(&old.run, run).map_err(|e| {
                crate::StudyError::Failed(format!("{}: upgrade refused: {e}", path.display()))
            })?;
        }
        std::fs::create_dir_all(&self.dir)
            .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", self.dir.display())))?;
        let record = Record {
            results_revision: crate::fingerprint::RESULTS_REVISION,
            code_version: CodeVersion::current(),
            run: (self.compact)(run),
        };
        write_record(&path, &record)
    }
}

/// What computed a set of records: the results revisions and git commits named in them,
/// each with its count of runs, for the heading of a table drawn from them.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordsProvenance {
    /// Runs per results revision.
    pub revisions: BTreeMap<u32, usize>,
    /// Runs per git commit (`code_version.git_commit`).
    pub commits: BTreeMap<String, usize>,
    /// Runs asked for that have no record.
    pub missing: usize,
}

impl RecordsProvenance {
    /// [`RecordsProvenance::line`] of `p`, or that the runs came from no committed records.
    pub fn line_of(p: Option<&RecordsProvenance>) -> String {
        p.map_or("not from committed records".into(), RecordsProvenance::line)
    }

    /// One line for a table's heading: `results revision 5; 305 records computed by commit
    /// 212b939cf582` (several revisions or commits are listed with their counts).
    pub fn line(&self) -> String {
        let list = |m: Vec<(String, usize)>| -> String {
            if m.len() == 1 {
                return m[0].0.clone();
            }
            m.iter().map(|(k, n)| format!("{k} ({n})")).collect::<Vec<_>>().join(", ")
        };
        let runs: usize = self.commits.values().sum();
        let revisions = list(self.revisions.iter().map(|(r, n)| (r.to_string(), *n)).collect());
        let commits = list(self.commits.iter().map(|(c, n)| (c.clone(), *n)).collect());
        let plural =
            |n: usize, one: &str, many: &str| if n == 1 { one.to_string() } else { many.to_string() };
        let mut line = format!(
            "{} {revisions}; {runs} {} computed by {} {commits}",
            plural(self.revisions.len(), "results revision", "results revisions"),
            plural(runs, "record", "records"),
            plural(self.commits.len(), "commit", "commits"),
        );
        if self.missing > 0 {
            line.push_str(&format!("; {} runs without a record", self.missing));
        }
        line
    }
}

/// The header of a record without its run.
#[derive(Deserialize)]
struct RecordHead {
    results_revision: u32,
    code_version: CodeVersion,
}

impl<T> Records<T> {
    /// The provenance of the records of `ids` (this revision's record, else an accepted
    /// older one, as [`Records::read`] finds them).
    pub fn provenance<'a>(&self, ids: impl IntoIterator<Item = &'a str>) -> RecordsProvenance {
        let mut out = RecordsProvenance::default();
        for id in ids {
            let head = std::iter::once(&self.dir).chain(self.accepted.iter().map(|(_, d)| d)).find_map(|d| {
                let path = d.join(format!("{id}.json"));
                let text = std::fs::read_to_string(&path).ok()?;
                let json = (OLDEST_RECORD_VERSION..=RECORD_VERSION)
                    .rev()
                    .find_map(|v| dem_core::files::unseal(&path, &text, RECORD_FORMAT, v).ok())?;
                serde_json::from_str::<RecordHead>(json).ok()
            });
            match head {
                Some(h) => {
                    *out.revisions.entry(h.results_revision).or_default() += 1;
                    *out.commits.entry(h.code_version.git_commit).or_default() += 1;
                }
                None => out.missing += 1,
            }
        }
        out
    }
}

/// Reads a record file of any version from [`OLDEST_RECORD_VERSION`] to [`RECORD_VERSION`];
/// `None` if it is missing, damaged or not a record.
pub fn read_record<T: DeserializeOwned>(path: &Path) -> Option<Record<T>> {
    let text = std::fs::read_to_string(path).ok()?;
    let json = (OLDEST_RECORD_VERSION..=RECORD_VERSION)
        .rev()
        .find_map(|v| dem_core::files::unseal(path, &text, RECORD_FORMAT, v).ok())?;
    serde_json::from_str(json).ok()
}

/// The version of the record file at `path`, if it is a readable record.
pub fn record_version(path: &Path) -> Option<u32> {
    let text = std::fs::read_to_string(path).ok()?;
    (OLDEST_RECORD_VERSION..=RECORD_VERSION)
        .rev()
        .find(|&v| dem_core::files::unseal(path, &text, RECORD_FORMAT, v).is_ok())
}

/// The top-level fields, other than `ignored`, in which the JSON forms of `old` and `new`
/// differ; a field `old` lacks is not compared (it is new). Numbers compare exactly (the
/// JSON keeps every bit of an f64).
pub fn differing_fields<T: Serialize>(
    old: &T,
    new: &T,
    ignored: &[&str],
) -> Result<Vec<String>, crate::StudyError> {
    let (old, new) = (
        serde_json::to_value(old).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
        serde_json::to_value(new).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
    );
    let (Some(old), Some(new)) = (old.as_object(), new.as_object()) else {
        return Err("not a JSON object".into());
    };
    Ok(old
        .iter()
        .filter(|(k, _)| !ignored.contains(&k.as_str()))
        .filter(|(k, v)| new.get(k.as_str()) != Some(v))
        .map(|(k, _)| k.clone())
        .collect())
}

/// Fields of a strength record left out of a [`FieldDigest`] when old and upgraded records
/// are compared: the wall-clock time and what record version 2 added.
pub const UPGRADE_IGNORED: [&str; 3] = ["seconds", "crack_list", "displacement"];

/// Which fields of a record's run a digest covers, and the digest (FNV-1a 64, hex) of the
/// run's JSON reduced to them: equal digests over the same fields mean those fields are
/// equal to the bit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FieldDigest {
    /// The top-level fields covered, sorted.
    pub fields: Vec<String>,
    /// The digest.
    pub digest: String,
}

/// The [`FieldDigest`] of the run in the record at `path`, over `fields` if given (a field
/// the run lacks is left out), else over every field but [`UPGRADE_IGNORED`].
pub fn run_digest(path: &Path, fields: Option<&[String]>) -> Option<FieldDigest> {
    let mut run = read_record::<serde_json::Value>(path)?.run;
    let map = run.as_object_mut()?;
    map.retain(|k, _| {
        !UPGRADE_IGNORED.contains(&k.as_str()) && fields.is_none_or(|f| f.iter().any(|x| x == k))
    });
    let mut covered: Vec<String> = map.keys().cloned().collect();
    covered.sort();
    Some(FieldDigest {
        fields: covered,
        digest: format!("{:016x}", dem_core::files::fnv1a64(run.to_string().as_bytes())),
    })
}

/// [`run_digest`] over all fields of every record in `dir`, by record id.
pub fn run_digests(dir: &Path) -> Result<std::collections::BTreeMap<String, FieldDigest>, crate::StudyError> {
    let mut out = std::collections::BTreeMap::new();
    for entry in
        std::fs::read_dir(dir).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", dir.display())))?
    {
        let path = entry.map_err(|e| crate::StudyError::Failed(e.to_string()))?.path();
        let Some(id) = path.file_name().and_then(|n| n.to_str()).and_then(|n| n.strip_suffix(".json")) else {
            continue;
        };
        let digest = run_digest(&path, None)
            .ok_or_else(|| crate::StudyError::Failed(format!("{}: not a record", path.display())))?;
        out.insert(id.to_string(), digest);
    }
    Ok(out)
}

/// Writes a record sealed (length and checksum in a header line) through a flushed
/// temporary file and a rename, as run files are.
fn write_record<T: Serialize>(path: &Path, record: &Record<T>) -> Result<(), crate::StudyError> {
    let json = serde_json::to_string(record).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let sealed = dem_core::files::seal(RECORD_FORMAT, RECORD_VERSION, &json);
    dem_core::files::write_atomic_shared(path, sealed.as_bytes())
        .map_err(|e| crate::StudyError::Failed(e.to_string()))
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

    /// Every record of the full-scale strength folder against the digests of its version 1
    /// records, taken before the upgrade (`studies/results/<folder>.v1-digests.json`, by
    /// `examples/record_digests.rs`): each record, upgraded or not, equals its old self in
    /// every old field. Returns how many are upgraded (version 2) and how many there are.
    fn upgraded_records_against_old_digests(folder: &Path, digests: &Path) -> (usize, usize) {
        let text = std::fs::read_to_string(digests).unwrap();
        let old: std::collections::BTreeMap<String, FieldDigest> = serde_json::from_str(&text).unwrap();
        let mut upgraded = 0;
        for (id, digest) in &old {
            let path = folder.join(format!("{id}.json"));
            let now = run_digest(&path, Some(&digest.fields)).unwrap_or_else(|| panic!("{id}: no record"));
            assert_eq!(&now, digest, "{id}: an old field changed");
            upgraded += usize::from(record_version(&path) == Some(2));
        }
        (upgraded, old.len())
    }

    #[test]
    fn upgraded_full_scale_records_equal_the_old_ones_in_every_old_field() {
        let root = crate::project_root().join(DEFAULT_DIR);
        let folder = root.join("pore-ucs-full-09cf480e5e6a3177");
        let (upgraded, all) = upgraded_records_against_old_digests(
            &folder,
            &root.join("pore-ucs-full-09cf480e5e6a3177.v1-digests.json"),
        );
        // All 330 full-scale records are recomputed at version 2 (cracks and fields kept).
        assert_eq!((upgraded, all), (330, 330), "{upgraded} of {all} records upgraded");
        let r: Record<crate::strength_run::StrengthRun> =
            read_record(&folder.join("s1-ar0.5-n30-b30-d1013070.json")).unwrap();
        assert!(r.run.is_complete());
        assert_eq!(r.run.kept_microcracks().unwrap().len() as u64, r.run.cracks.0 + r.run.cracks.1);
    }

    #[test]
    fn the_provenance_leaves_the_records_folder_out_of_its_dirt_check() {
        assert_eq!(crate::provenance::RECORDS_DIR, DEFAULT_DIR);
    }

    #[test]
    fn a_version_1_record_still_loads_without_cracks() {
        let root = std::env::temp_dir().join(format!("dem-study-v1-record-{}", std::process::id()));
        std::fs::create_dir_all(&root).unwrap();
        // A version 1 record as written before records kept cracks (fields of a real one).
        let run = serde_json::json!({
            "seed": 1, "aspect_ratio": 0.0, "count": 0, "paper_count": 0, "semi_minor": 0.0,
            "p": 0.0, "q": 0.0, "youngs_modulus": 3.8e11, "ucs": 2.0e9, "crack_initiation": 1.0e9,
            "first_break": 9.0e8, "cracks": [10, 0], "curve": [[0.0, 0.0, 0]], "steps": 100,
            "seconds": 1.0, "specimen": {"min": [0.0, 0.0], "max": [0.002, 0.004]},
            "mean_radius": 1.1e-5, "pores": [], "microcracks": []
        });
        let record = serde_json::json!({
            "results_revision": crate::fingerprint::RESULTS_REVISION,
            "code_version": {"package": "0.1.0", "git_commit": "x"}, "run": run
        });
        let path = root.join("old.json");
        let sealed = dem_core::files::seal(RECORD_FORMAT, 1, &record.to_string());
        std::fs::write(&path, sealed).unwrap();
        assert_eq!(record_version(&path), Some(1));
        let r: Record<crate::strength_run::StrengthRun> =
            read_record(&path).expect("a version 1 record loads");
        assert_eq!(r.run.ucs, 2.0e9);
        assert!(r.run.kept_microcracks().is_none() && !r.run.is_complete());
        let _ = std::fs::remove_dir_all(&root);
    }

    /// The summary (parsed, and its text) of `study --scale full` in merge mode. Merge mode
    /// computes nothing: a run missing from the records (or recorded under other settings, so
    /// under another fingerprint) fails the study instead.
    fn full_scale_summary_from_records(study: &str) -> (serde_json::Value, String) {
        full_scale_outputs_from_records(study, &[]).0
    }

    /// As [`full_scale_summary_from_records`], also returning which of `files` (names in the
    /// study's output folder) were written.
    fn full_scale_outputs_from_records(
        study: &str,
        files: &[&str],
    ) -> ((serde_json::Value, String), Vec<bool>) {
        let out = std::env::temp_dir().join(format!("dem-study-{study}-records-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let opts = crate::StudyOptions { merge: true, ..crate::StudyOptions::local("full", None, 1) };
        crate::catalogue::run_named(study, &opts, &out)
            .unwrap_or_else(|e| panic!("{study} --scale full from the records: {e}"));
        let text = std::fs::read_to_string(out.join(study).join("summary.json")).unwrap();
        let written = files.iter().map(|f| out.join(study).join(f).is_file()).collect();
        let _ = std::fs::remove_dir_all(&out);
        ((serde_json::from_str(&text).unwrap(), text), written)
    }

    #[test]
    fn the_committed_full_scale_records_give_fig7_and_its_gallery_without_computing_a_run() {
        let ((summary, text), written) = full_scale_outputs_from_records("fig7", &["fig7-gallery.png"]);
        // The gallery is drawn from the records' cracks (where a font lets figures be drawn).
        if dem_plot::plot::font().is_ok() {
            assert!(written[0], "no gallery");
        }
        let points = summary["points"].as_array().unwrap();
        // Five seeds of the intact specimen and of N = 30, b2 = 30 um at three aspect ratios.
        assert_eq!(points.len(), 20, "{text}");
        assert_eq!(summary["seeds"], serde_json::json!([1, 2, 3, 4, 5]));
        for p in points {
            let ucs = p["ucs_mpa"].as_f64().unwrap();
            assert!(ucs > 500.0 && ucs < 3000.0, "{p}");
            assert!(["A", "B", "C"].contains(&p["mode"].as_str().unwrap()), "{p}");
            // Both readings: the band reading of every run's kept cracks.
            assert!(["A", "B", "C", "-"].contains(&p["band_mode"].as_str().unwrap()), "{p}");
        }
        let pairs: u64 = summary["confusion"]["counts"]
            .as_object()
            .unwrap()
            .values()
            .flat_map(|row| row.as_object().unwrap().values().map(|n| n.as_u64().unwrap()))
            .sum();
        assert_eq!(pairs, 20, "{text}");
    }

    #[test]
    fn the_committed_full_scale_records_give_fig9_and_the_stages_of_every_curve_without_computing_a_run() {
        let ((summary, text), written) =
            full_scale_outputs_from_records("fig9", &["fig9_stress_ar0.5.png", "fig9_stages.csv"]);
        if dem_plot::plot::font().is_ok() {
            assert!(written[0], "no Fig 9");
        }
        assert!(written[1], "no stage table");
        // fig11's 305 runs, every one with stages in order.
        assert_eq!(summary["runs"], 305, "{text}");
        assert_eq!(summary["unread"].as_array().unwrap().len(), 0, "{text}");
        for row in summary["stages"].as_array().unwrap() {
            let s = &row["stages"];
            let at = |k: &str| s[k]["strain"].as_f64().unwrap();
            assert!(
                at("linear_end") <= at("softening_onset") && at("softening_onset") <= at("peak"),
                "{row}"
            );
            assert!(at("peak") < at("end"), "{row}");
            let e = s["linear_modulus"].as_f64().unwrap();
            assert!(e > 1e11 && e < 6e11, "{row}");
        }
        // One verdict per claim, each over the three aspect ratios and their 20 settings.
        let claims = summary["claims"].as_array().unwrap();
        assert_eq!(claims.len(), 10, "{text}");
        for c in claims {
            let per = c["per_aspect_ratio"].as_array().unwrap();
            assert_eq!(per.len(), 3, "{c}");
            assert!(per.iter().all(|a| a["settings"] == 20), "{c}");
        }
        // Six settings drawn per aspect ratio (the intact specimen and N = 10-50 at b2 = 40 um).
        assert_eq!(summary["drawn"].as_array().unwrap().len(), 18, "{text}");
    }

    #[test]
    fn the_crack_growth_of_a_committed_run_is_drawn_from_its_record_without_computing_it() {
        if dem_plot::plot::font().is_err() {
            return;
        }
        let out = std::env::temp_dir().join(format!("dem-study-animate-records-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        // Merge mode: a run missing from the records would fail the study, not be computed.
        let opts = crate::StudyOptions {
            merge: true,
            animate: vec!["s4-ar0.5-n50-b40".into()],
            ..crate::StudyOptions::local("full", None, 1)
        };
        crate::catalogue::run_named("fig9", &opts, &out).unwrap_or_else(|e| panic!("fig9 --animate: {e}"));
        let gif = std::fs::read(out.join("fig9").join("s4-ar0.5-n50-b40-growth.gif")).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        assert_eq!(&gif[..6], b"GIF89a");
        assert!(gif.len() > 100_000, "{} bytes", gif.len());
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
