//! Crack growth you can watch, for the runs of a strength study: each run named in
//! [`StudyOptions::animate`] drawn as an animated GIF from its kept cracks and curve (a
//! committed record of version 2 holds both, so nothing is computed).

use crate::strength_run::StrengthRun;
use crate::StudyOptions;
use dem_plot::animation::CrackGrowth;
use std::path::{Path, PathBuf};

/// Milliseconds a frame of a crack-growth animation shows.
pub const FRAME_MS: u32 = 120;

/// Draws the crack growth of `run` into `path`; the error names the run, and for a record
/// without cracks the command that recomputes it.
pub fn animate_run(
    run: &StrengthRun,
    scale: &str,
    study: &str,
    path: &Path,
) -> Result<(), crate::StudyError> {
    let cracks = run.kept_microcracks().ok_or_else(|| crate::StudyError::NoCrackList {
        run: format!("{} ({})", run.key.id(), run.key.label()),
        study: study.to_string(),
        scale: scale.to_string(),
    })?;
    let curve: Vec<(f64, f64, u64)> = run.curve.iter().map(|&(e, mpa, c)| (e, mpa * 1e6, c)).collect();
    let title = match run.key.count {
        0 => format!("{}: intact, UCS {:.0} MPa", run.key.id(), run.ucs / 1e6),
        _ => format!("{}: p = {:.4}, UCS {:.0} MPa", run.key.id(), run.key.p, run.ucs / 1e6),
    };
    let growth = CrackGrowth { title, specimen: run.specimen, pores: &run.pores, cracks, curve: &curve };
    growth
        .write_gif(path, FRAME_MS)
        .map_err(|e| crate::StudyError::Failed(format!("run {}: {e}", run.key.id())))
}

/// Draws the crack growth of a finished UCS test (a lab run) into `path`: its cracks in the
/// order they formed over its curve, thinned to at most 120 samples as a committed record
/// keeps it (the last sample always).
pub fn animate_ucs(
    r: &dem_tests::ucs::UcsResult,
    specimen: dem_core::Rect,
    pores: &[dem_defects::Ellipse],
    title: String,
    path: &Path,
) -> Result<(), crate::StudyError> {
    let cracks: Vec<dem_tests::modes::Microcrack> =
        r.cracks.iter().map(dem_tests::modes::Microcrack::from).collect();
    let every = r.samples.len().div_ceil(crate::strength_run::RECORD_CURVE_POINTS).max(1);
    let mut curve: Vec<(f64, f64, u64)> =
        r.samples.iter().step_by(every).map(|s| (s.axial_strain, s.axial_stress, s.cracks())).collect();
    if let Some(last) = r.samples.last().filter(|_| (r.samples.len() - 1) % every != 0) {
        curve.push((last.axial_strain, last.axial_stress, last.cracks()));
    }
    let growth = CrackGrowth { title, specimen, pores, cracks: &cracks, curve: &curve };
    growth.write_gif(path, FRAME_MS).map_err(|e| crate::StudyError::Failed(e.to_string()))
}

/// Draws every run that `opts.animate` names into `dir/<id>-growth.gif`; returns the files.
/// An id that no run has fails with the ids there are.
pub fn animate_named(
    study: &str,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    dir: &Path,
) -> Result<Vec<PathBuf>, crate::StudyError> {
    let mut written = Vec::new();
    for id in &opts.animate {
        let Some(run) = runs.iter().find(|r| r.key.id() == *id) else {
            let mut ids: Vec<String> = runs.iter().map(|r| r.key.id()).collect();
            ids.sort();
            return Err(crate::StudyError::UnknownRun {
                id: id.clone(),
                study: study.to_string(),
                scale: opts.scale.clone(),
                known: ids,
            });
        };
        let path = dir.join(format!("{id}-growth.gif"));
        animate_run(run, &opts.scale, study, &path)?;
        opts.observer.wrote(path.clone());
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pores::PoreRunKey;

    fn key(seed: u64, count: usize) -> PoreRunKey {
        let (ar, b) = if count == 0 { (0.0, 0.0) } else { (0.2, 40e-6 * (0.2f64 / 0.5).sqrt()) };
        PoreRunKey { seed, aspect_ratio: ar, count, paper_count: count, semi_minor: b, p: 0.01, q: 0.0 }
    }

    #[test]
    fn run_ids_are_the_start_of_their_record_names() {
        assert_eq!(key(3, 0).id(), "s3-intact");
        // b2 is the Ar = 0.5 semi-minor axis of equal content, not the run's own.
        assert_eq!(key(2, 30).id(), "s2-ar0.2-n30-b40");
    }

    #[test]
    fn a_record_without_cracks_or_an_unknown_id_is_refused_with_the_way_out() {
        let runs = vec![StrengthRun::bare(key(1, 0), 2e9), StrengthRun::bare(key(2, 30), 1e9)];
        let opts =
            StudyOptions { animate: vec!["s2-ar0.2-n30-b40".into()], ..StudyOptions::local("full", None, 1) };
        let dir = std::env::temp_dir();
        let err = animate_named("fig9", &opts, &runs, &dir).unwrap_err();
        assert!(
            matches!(&err, crate::StudyError::NoCrackList { run, study, scale }
                if run.starts_with("s2-ar0.2-n30-b40") && study == "fig9" && scale == "full"),
            "{err}"
        );
        let opts = StudyOptions { animate: vec!["s9-intact".into()], ..opts };
        let err = animate_named("fig9", &opts, &runs, &dir).unwrap_err().to_string();
        assert!(err.contains("no run \"s9-intact\"") && err.contains("s1-intact"), "{err}");
    }
}
