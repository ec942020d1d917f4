//! `cargo xtask calibrate --targets FILE`: finds micro-parameters that give target
//! macro-properties, by the search of `dem_tests::calibrate` over seed-averaged lab tests.
//! Every lab run is cached under `<out>/calibrate-<name>/<scale>/` (atomic writes), so a
//! killed calibration rerun with the same settings replays the finished runs and continues.

use crate::CmdResult;
use clap::Args;
use dem_study::calibration::{describe, measure, write_outputs, TargetsFile};
use dem_study::StudyOptions;
use dem_tests::calibrate::{calibrate, targets_from_specs, LabTest, Problem};
use std::collections::BTreeSet;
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

/// Runs `cargo xtask calibrate`.
pub fn run(a: CalibrateArgs) -> CmdResult {
    let file = TargetsFile::load(&a.targets)?;
    if a.jobs == 0 {
        return Err("--jobs must be >= 1, got 0".into());
    }
    let scale = file.scales.get(&a.scale).ok_or_else(|| {
        format!(
            "{}: no scale '{}' (has: {})",
            a.targets.display(),
            a.scale,
            file.scales.keys().cloned().collect::<Vec<_>>().join(", ")
        )
    })?;
    let seeds: Vec<u64> = match a.seeds {
        Some(0) => return Err("--seeds must be >= 1 (seeds 1..=K), got 0".into()),
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    let out = if a.out.is_absolute() { a.out.clone() } else { crate::project_root().join(&a.out) };
    let dir = out.join(format!("calibrate-{}", file.name)).join(&a.scale);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (start, genesis) = file.start_material()?;
    let problem = Problem {
        start,
        variables: file.free.clone(),
        targets: targets_from_specs(&file.targets).map_err(|e| e.to_string())?,
        budget: a.budget.unwrap_or(file.budget),
    };
    let tests: BTreeSet<LabTest> = problem.targets.iter().map(|t| t.property.test()).collect();
    let opts = StudyOptions {
        observer: crate::terminal::Terminal::handle(),
        ..StudyOptions::local(&a.scale, a.seeds, a.jobs)
    };
    eprintln!(
        "calibrate '{}' at scale '{}' (resolution {}, seeds {:?}): {} target(s), {} free variable(s), budget {}",
        file.name,
        a.scale,
        scale.resolution,
        seeds,
        problem.targets.len(),
        problem.variables.len(),
        problem.budget
    );
    let t0 = std::time::Instant::now();
    let cache = dir.join("cache");
    let report = calibrate(
        &problem,
        &mut |m| measure(m, &genesis, &tests, &seeds, scale, &file, &cache, &opts).map_err(Into::into),
        &mut |e| eprintln!("{}", describe(e)),
    )
    .map_err(|e| e.to_string())?;
    let seconds = t0.elapsed().as_secs_f64();
    write_outputs(
        &report,
        &file,
        &a.scale,
        &seeds,
        seconds,
        &genesis,
        &dir,
        &crate::terminal::Terminal::handle(),
    )?;
    let best = &report.evaluations[report.best];
    println!(
        "{}",
        serde_json::json!({
            "calibrate": file.name, "scale": a.scale, "status": report.status,
            "evaluations": report.evaluations.len(), "best": report.best, "unmet": report.unmet,
            "variables": best.variables, "residuals": best.residuals, "seconds": seconds,
            "material": dir.join("material.json"),
        })
    );
    Ok(())
}
