//! `cargo xtask study <name>`: each study reproduces one table or figure of the paper and
//! writes its outputs to `<out>/<name>/` (default `results/`, git-ignored). Studies with a
//! file in `studies/` take their grids and settings from it; `<name>` may also be the path
//! of a study file of your own.

mod modulus;
pub mod runner;
mod spec;
mod strength;
mod table1;
mod table4;

use crate::CmdResult;
use clap::Args;
use std::path::{Path, PathBuf};

/// Arguments of `cargo xtask study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Study name (`list` shows them) or path to a study file.
    name: String,
    /// `quick` (coarse, minutes) or `paper` (Table 2 resolution, all seeds).
    #[arg(long, default_value = "quick")]
    scale: String,
    /// Use seeds 1..=K instead of the scale's seed list.
    #[arg(long)]
    seeds: Option<usize>,
    /// Runs in parallel.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Output directory; each study writes into `<out>/<name>/`.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Run only shard i of n (`i/n`, 0-based), e.g. for a cluster array job.
    #[arg(long, default_value = "0/1")]
    shard: String,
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
}

/// The studies available now, with one line each.
const STUDIES: &[(&str, &str)] = &[
    ("table1", "Table 1: E, nu, UCS, bending strength, K_IC from UCS/3PB/SENB per material set (studies/table1.json)"),
    ("table4", "Table 4: pore content p2 over pore number N and semi-minor axis b2 (Ar = 0.5)"),
    (
        "fig13",
        "Fig 13: E/E0 against pore density 3p+q beside Mori-Tanaka and self-consistent (studies/fig13.json)",
    ),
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

/// Runs a study.
pub fn run(args: StudyArgs) -> CmdResult {
    let out = if args.out.is_absolute() { args.out.clone() } else { crate::project_root().join(&args.out) };
    if args.jobs == 0 {
        return Err("--jobs must be >= 1".into());
    }
    if !matches!(args.scale.as_str(), "quick" | "paper") {
        return Err(format!("--scale must be quick or paper, got '{}'", args.scale));
    }
    let opts = StudyOptions {
        scale: args.scale.clone(),
        seeds: args.seeds,
        jobs: args.jobs,
        shard: parse_shard(&args.shard)?,
    };
    match args.name.as_str() {
        "list" => {
            for (name, what) in STUDIES {
                println!("{name:<10} {what}");
            }
            Ok(())
        }
        "table4" => table4::run(&out.join("table4")),
        "table1" => {
            let file = crate::project_root().join("studies/table1.json");
            let study: table1::Table1Study = spec::load(&file)?;
            table1::run(&study, &opts, &out.join("table1"))
        }
        "fig9" | "fig11" | "fig12" => {
            let file = crate::project_root().join(format!("studies/{}.json", args.name));
            let study: strength::StrengthStudy = spec::load(&file)?;
            strength::run(&study, &opts, &out, &out.join(&study.name))
        }
        "fig13" => {
            let file = crate::project_root().join("studies/fig13.json");
            let study: spec::ModulusStudy = spec::load(&file)?;
            modulus::run(&study, &opts, &out.join(&study.name))
        }
        other if Path::new(other).is_file() => {
            let study: spec::ModulusStudy = spec::load(Path::new(other))?;
            modulus::run(&study, &opts, &out.join(&study.name))
        }
        other => Err(format!(
            "unknown study '{other}'; available: {}",
            STUDIES.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
        )),
    }
}
