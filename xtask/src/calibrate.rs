//! `cargo xtask calibrate --targets FILE`: finds micro-parameters that give target
//! macro-properties, by the search of `dem_tests::calibrate` over seed-averaged lab tests.
//! Every lab run is cached under `<out>/calibrate-<name>/<scale>/` (atomic writes), so a
//! killed calibration rerun with the same settings replays the finished runs and continues.

use crate::CmdResult;
use clap::Args;
use dem_study::calibration;
use dem_study::StudyOptions;
use std::path::PathBuf;

/// Arguments of `cargo xtask calibrate`.
#[derive(Args, Debug)]
pub struct CalibrateArgs {
    /// Targets file (JSON; see `studies/targets/table1.json`).
    #[arg(long)]
    targets: PathBuf,
    /// `quick` or `paper` (scales defined in the targets file).
    #[arg(long, default_value = "quick")]
    scale: String,
    /// Use seeds 1..=K instead of the scale's seed list.
    #[arg(long)]
    seeds: Option<usize>,
    /// Most evaluations (overrides the file's budget).
    #[arg(long)]
    budget: Option<usize>,
    /// Lab runs in parallel.
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Output directory; the calibration writes into `<out>/calibrate-<name>/<scale>/`.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

/// Runs `cargo xtask calibrate` ([`dem_study::calibration::run`]).
pub fn run(a: CalibrateArgs) -> CmdResult {
    let out = if a.out.is_absolute() { a.out.clone() } else { crate::project_root().join(&a.out) };
    let opts = StudyOptions {
        observer: crate::terminal::Terminal::handle(),
        ..StudyOptions::local(&a.scale, a.seeds, a.jobs)
    };
    let done = calibration::run(&a.targets, &a.scale, a.seeds, a.budget, &out, &opts, &mut |_| {})
        .map_err(|e| e.to_string())?;
    let (report, dir) = (&done.report, &done.dir);
    let best = &report.evaluations[report.best];
    println!(
        "{}",
        serde_json::json!({
            "calibrate": done.name, "scale": a.scale, "status": report.status,
            "evaluations": report.evaluations.len(), "best": report.best, "unmet": report.unmet,
            "variables": best.variables, "residuals": best.residuals, "seconds": done.seconds,
            "material": dir.join("material.json"),
        })
    );
    Ok(())
}
