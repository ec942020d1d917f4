//! `cargo xtask study <name>`: each study reproduces one table or figure of the paper and
//! writes its outputs to `<out>/<name>/` (default `results/`, git-ignored). Studies with a
//! file in `studies/` take their grids and settings from it; `<name>` may also be the path
//! of a study file of your own. `--slurm` hands the runs to a Slurm job array instead.

mod cost;
pub(crate) mod failure;
mod json_path;
mod material;
pub(crate) mod modulus;
pub mod records;
pub mod run_file;
pub mod runner;
#[cfg(test)]
mod runner_tests;
mod shard;
mod slurm;
mod spec;
#[cfg(test)]
mod spec_props;
mod specimens;
mod strength;
pub(crate) mod table1;
mod table4;

use crate::CmdResult;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `cargo xtask study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Study name (`list` shows them), `all`, `merge <name>`, or the path of a study file.
    name: String,
    /// With `merge`: the study whose shards to merge.
    target: Option<String>,
    /// `quick` (coarse, minutes), `full` (the paper's specimen and pore grid at F = 2, five
    /// seeds; from the committed records where they exist) or `paper` (Table 2 resolution).
    #[arg(long, default_value = "quick")]
    scale: String,
    /// Use seeds 1..=K instead of the scale's seed list.
    #[arg(long)]
    seeds: Option<usize>,
    /// Runs in parallel.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Table 1 studies: run only these material sets (comma-separated names); their runs
    /// are shared with a later run of all sets.
    #[arg(long)]
    sets: Option<String>,
    /// Table 1 studies: run only these tests (comma-separated: ucs, 3pb, senb, senb-crack);
    /// their runs are shared with a later run of all tests.
    #[arg(long)]
    tests: Option<String>,
    /// Output directory; each study writes into `<out>/<name>/`.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run only shard i of n (`i/n`, 0-based), e.g. for a cluster array job.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// ParaView snapshots every K steps of each failure run computed now (Figs 5, 7, 8, 9, 11,
    /// 12), into `<run cache>/snapshots/<run id>/vtk/`; also turns on `--vtk-events`.
    #[arg(long, default_value_t = 0)]
    vtk_every: u64,
    /// Snapshots at peak, 80 % post-peak and end of each failure run computed now.
    #[arg(long)]
    vtk_events: bool,
    /// Folder of the committed run records of scales with `"records": true` (relative to
    /// the project root unless absolute).
    #[arg(long, default_value = records::DEFAULT_DIR)]
    records: PathBuf,
    /// Also use the records of this older results revision where this revision has none
    /// (the figure and summary then say so).
    #[arg(long)]
    accept_revision: Option<u32>,
    /// Slurm job arrays instead of a local run (`--slurm`, see docs/cluster.md).
    #[command(flatten)]
    slurm: slurm::SlurmArgs,
}

/// ParaView snapshots requested for the runs of a study.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct VtkRequest {
    /// Snapshot every this many steps; 0 = none.
    pub every: u64,
    /// Snapshots at peak, post-peak and end.
    pub events: bool,
}

impl VtkRequest {
    /// Whether anything is to be written.
    pub fn any(&self) -> bool {
        self.every > 0 || self.events
    }
}

/// Options shared by the study drivers.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Scale name.
    pub scale: String,
    /// Seed-count override.
    pub seeds: Option<usize>,
    /// Parallel runs.
    pub jobs: usize,
    /// `(i, n)`.
    pub shard: (usize, usize),
    /// Only read finished runs from the cache (after sharded runs) and summarise.
    pub merge: bool,
    /// Record the job lists instead of running anything (planning a cluster submission).
    pub plan: Option<runner::Plan>,
    /// Snapshots of the runs computed in this invocation.
    pub vtk: VtkRequest,
    /// Table 1 studies: only these material sets.
    pub sets: Option<Vec<String>>,
    /// Table 1 studies: only these tests.
    pub tests: Option<Vec<String>>,
    /// Root folder of the committed run records ([`records`]).
    pub records: PathBuf,
    /// Older results revisions whose records are accepted.
    pub accept_revisions: Vec<u32>,
}

impl StudyOptions {
    /// Local options: all shards in one process, nothing merged or planned.
    pub fn local(scale: &str, seeds: Option<usize>, jobs: usize) -> StudyOptions {
        StudyOptions {
            scale: scale.into(),
            seeds,
            jobs,
            shard: (0, 1),
            merge: false,
            plan: None,
            vtk: VtkRequest::default(),
            sets: None,
            tests: None,
            records: crate::project_root().join(records::DEFAULT_DIR),
            accept_revisions: Vec::new(),
        }
    }

    /// Whether a driver should summarise after its runs: not for one shard of several (the
    /// merge does) and not while planning.
    pub fn summarises(&self) -> bool {
        self.plan.is_none() && (self.merge || self.shard.1 == 1)
    }
}

/// The studies available now, with one line each.
const STUDIES: &[(&str, &str)] = &[
    ("table1", "Table 1: E, nu, UCS, bending strength, K_IC from UCS/3PB/SENB per material set (studies/table1.json)"),
    ("table4", "Table 4: pore content p2 over pore number N and semi-minor axis b2 (Ar = 0.5)"),
    ("fig5", "Fig 5: crack maps at failure over pore content, Ar = 0.5, with the failure mode (studies/fig5.json, runs of fig11)"),
    ("fig5-shear", "Fig 5 with shear-capable bonds (studies/materials/calibrated-shear.json, cohesion 1.28 x tensile strength; studies/fig5-shear.json)"),
    ("fig7", "Fig 7: crack maps for Ar = 1, 0.5, 0.2 at N = 30, p = 0.0212, with the failure mode (studies/fig7.json)"),
    ("fig8", "Fig 8: failure-mode map over 1/Ar and p, regions A/B/C with the seed spread (studies/fig8.json)"),
    ("fig8-shear", "Fig 8 with shear-capable bonds (studies/materials/calibrated-shear.json; studies/fig8-shear.json)"),
    ("modes-low-p", "Failure modes of intact and low-porosity (p < 0.01) 2 x 4 mm specimens, shear-capable bonds (studies/modes-low-p.json)"),
    ("fig9", "Fig 9: stress-strain and crack-count curves per aspect ratio (studies/fig9.json, runs of fig11)"),
    ("fig11", "Fig 11: compressive strength against pore content for Ar = 1, 0.5, 0.2 (studies/fig11.json)"),
    ("fig12", "Fig 12: crack-initiation stress against pore content (studies/fig12.json, runs of fig11)"),
    ("fig13", "Fig 13: E/E0 against pore density 3p+q beside Mori-Tanaka and self-consistent (studies/fig13.json)"),
];

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard must be i/n with 0 <= i < n, got '{s}'");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.parse().map_err(|_| bad())?, n.parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// What produced a result: the package version, the git commit of the checkout (`-dirty`
/// with uncommitted changes; `unknown` outside a git checkout) and the wall time of this
/// invocation so far.
pub(crate) fn provenance() -> serde_json::Value {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(crate::project_root())
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = match (git(&["rev-parse", "--short=12", "HEAD"]), git(&["status", "--porcelain", "-uno"])) {
        (Some(c), Some(changes)) if !changes.is_empty() => format!("{c}-dirty"),
        (Some(c), _) => c,
        _ => "unknown".into(),
    };
    serde_json::json!({
        "package": env!("CARGO_PKG_VERSION"),
        "git_commit": commit,
        "wall_seconds": crate::started().elapsed().as_secs_f64(),
    })
}

/// Writes `<dir>/summary.json` atomically with the [`provenance`] under `code_version`.
pub(crate) fn write_summary(dir: &Path, mut summary: serde_json::Value) -> Result<(), String> {
    if let Some(map) = summary.as_object_mut() {
        map.insert("code_version".into(), provenance());
    }
    let text = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    runner::write_atomic(&dir.join("summary.json"), &text)
}

/// Runs a study.
pub fn run(args: StudyArgs) -> CmdResult {
    let out = if args.out.is_absolute() { args.out.clone() } else { crate::project_root().join(&args.out) };
    if args.jobs == 0 {
        return Err("--jobs must be >= 1, got 0".into());
    }
    if args.seeds == Some(0) {
        return Err("--seeds must be >= 1 (seeds 1..=K), got 0".into());
    }
    if !matches!(args.scale.as_str(), "quick" | "full" | "paper") {
        return Err(format!("--scale must be quick, full or paper, got '{}'", args.scale));
    }
    if let Some(r) = args.accept_revision {
        if r == 0 || r > runner::RESULTS_REVISION {
            return Err(format!(
                "--accept-revision must be an earlier results revision, 1 to {}, got {r}",
                runner::RESULTS_REVISION
            ));
        }
    }
    let mut opts = StudyOptions {
        shard: parse_shard(&args.shard)?,
        vtk: VtkRequest { every: args.vtk_every, events: args.vtk_events || args.vtk_every > 0 },
        sets: args.sets.as_ref().map(|s| s.split(',').map(|n| n.trim().to_string()).collect()),
        tests: args.tests.as_ref().map(|s| s.split(',').map(|n| n.trim().to_string()).collect()),
        records: if args.records.is_absolute() {
            args.records.clone()
        } else {
            crate::project_root().join(&args.records)
        },
        accept_revisions: args.accept_revision.into_iter().collect(),
        ..StudyOptions::local(&args.scale, args.seeds, args.jobs)
    };
    let name = match (args.name.as_str(), &args.target) {
        ("merge", Some(t)) => {
            opts.merge = true;
            t.clone()
        }
        ("merge", None) => return Err("usage: cargo xtask study merge <name>".into()),
        (n, None) => n.to_string(),
        (n, Some(t)) => return Err(format!("unexpected argument '{t}' after study '{n}'")),
    };
    if args.slurm.slurm {
        if opts.vtk.any() {
            return Err("--vtk-every/--vtk-events are for local runs: drop them with --slurm".into());
        }
        if opts.merge || args.shard != "0/1" {
            return Err("--slurm makes its own shards and merge job: drop 'merge' and --shard".into());
        }
        return slurm::run(&name, &args.slurm, &opts, &out);
    }
    run_named(&name, &opts, &out)
}

/// Runs one study by name (or every study for `all`).
fn run_named(name: &str, opts: &StudyOptions, out: &Path) -> CmdResult {
    let opts = opts.clone();
    match name {
        "all" => {
            for (study, _) in STUDIES {
                eprintln!("== study {study}");
                run_named(study, &opts, out)?;
            }
            Ok(())
        }
        "list" => {
            for (name, what) in STUDIES {
                println!("{name:<10} {what}");
            }
            Ok(())
        }
        "table4" => table4::run(&out.join("table4")),
        "table1" | "fig5" | "fig5-shear" | "fig7" | "fig8" | "fig8-shear" | "modes-low-p" | "fig9"
        | "fig11" | "fig12" | "fig13" => {
            run_file(&crate::project_root().join(format!("studies/{name}.json")), &opts, out)
        }
        other if Path::new(other).is_file() => run_file(Path::new(other), &opts, out),
        other => Err(format!(
            "unknown study '{other}'; available: {}",
            STUDIES.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
        )),
    }
}

/// A study file, parsed and checked.
enum StudyFile {
    /// Table 1.
    Table1(table1::Table1Study),
    /// Figs 9, 11, 12.
    Strength(strength::StrengthStudy),
    /// Fig 13.
    Modulus(spec::ModulusStudy),
}

/// Reads and checks the study file `file` completely: its kind is told by its fields
/// (`materials`: a Table 1 study; `plot`: a strength study; otherwise a modulus study).
fn load_file(file: &Path) -> Result<StudyFile, String> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: not valid JSON: {e}", file.display()))?;
    let has = |k: &str| value.get(k).is_some();
    Ok(if has("materials") {
        let study: table1::Table1Study = spec::load(file)?;
        study.validate(file)?;
        StudyFile::Table1(study)
    } else if has("plot") {
        let study: strength::StrengthStudy = spec::load(file)?;
        study.validate(file)?;
        StudyFile::Strength(study)
    } else {
        let study: spec::ModulusStudy = spec::load(file)?;
        study.validate(file)?;
        StudyFile::Modulus(study)
    })
}

/// Runs the study defined by `file`, checked completely before anything is packed or run.
fn run_file(file: &Path, opts: &StudyOptions, out: &Path) -> CmdResult {
    let study = load_file(file)?;
    if opts.sets.is_some() && !matches!(study, StudyFile::Table1(_)) {
        return Err(format!("--sets: {} is not a Table 1 study (it has no material sets)", file.display()));
    }
    if opts.tests.is_some() && !matches!(study, StudyFile::Table1(_)) {
        return Err(format!("--tests: {} is not a Table 1 study (it has no lab tests)", file.display()));
    }
    match study {
        StudyFile::Table1(mut study) => {
            if let Some(names) = &opts.sets {
                let known: Vec<String> = study.materials.iter().map(|m| m.name.clone()).collect();
                if let Some(bad) = names.iter().find(|n| !known.contains(n)) {
                    return Err(format!(
                        "--sets: no material set '{bad}' in {} (has: {})",
                        file.display(),
                        known.join(", ")
                    ));
                }
                study.materials.retain(|m| names.contains(&m.name));
            }
            table1::run(&study, opts, &out.join(&study.name))
        }
        StudyFile::Strength(study) => strength::run(&study, opts, file, out, &out.join(&study.name)),
        StudyFile::Modulus(study) => modulus::run(&study, opts, file, &out.join(&study.name)),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_shipped_study_file_is_valid() {
        let dir = crate::project_root().join("studies");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "json") {
                if let Err(e) = super::load_file(&path) {
                    panic!("{e}");
                }
                // Listed, so that `cargo xtask study list` and `all` know it.
                let stem = path.file_stem().and_then(|s| s.to_str()).unwrap();
                assert!(super::STUDIES.iter().any(|s| s.0 == stem), "{stem} is not in STUDIES");
                n += 1;
            }
        }
        assert!(n >= 5, "found {n} study files");
    }
}
