//! Two scales of one strength study side by side (for example the paper's resolution F = 1
//! against F = 2): per pore setting, the strength normalised by the intact specimen's,
//! UCS/UCS0, at each scale and their difference, with its mean and spread over the settings;
//! and the static checks of E and nu the intact runs carry.

use crate::run_file::write_text;
use crate::stats::mean_sd;
use crate::strength_run::{StrengthRun, StrengthStudy};
use dem_plot::plot::{self, Figure, Kind, Series};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// UCS/UCS0 of one pore setting at one scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Normalised {
    /// Mean pore content p of the setting's runs.
    pub p: f64,
    /// Mean of UCS/UCS0 over the seeds (UCS0: the mean intact UCS of the scale).
    pub mean: f64,
    /// Its standard deviation over the seeds.
    pub sd: f64,
    /// Seeds.
    pub seeds: usize,
}

/// One pore setting at both scales.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SettingPair {
    /// Aspect ratio Ar.
    pub aspect_ratio: f64,
    /// The paper's pore count N.
    pub paper_n: usize,
    /// Semi-minor axis b (um).
    pub b_um: f64,
    /// At the study's scale.
    pub here: Normalised,
    /// At the reference scale.
    pub reference: Normalised,
    /// `here.mean - reference.mean`.
    pub difference: f64,
}

/// The comparison of two scales.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaleComparison {
    /// The study's scale and the reference scale.
    pub scales: (String, String),
    /// Mean intact UCS (Pa) at each scale, with the seeds.
    pub intact_ucs: ((f64, usize), (f64, usize)),
    /// Settings run at both scales.
    pub settings: Vec<SettingPair>,
    /// Mean of the differences over the settings.
    pub mean_difference: f64,
    /// Standard deviation of the differences over the settings.
    pub sd_difference: f64,
    /// Smallest and largest difference.
    pub range_difference: (f64, f64),
}

/// A pore setting: the bits of Ar, the paper's N, b in nm (rounded).
type SettingKey = (u64, usize, u64);

/// Per setting, UCS/UCS0 over the seeds; and the mean intact UCS (Pa) with its seeds.
fn normalised(runs: &[StrengthRun]) -> (BTreeMap<SettingKey, Normalised>, (f64, usize)) {
    let intact: Vec<f64> = runs.iter().filter(|r| r.key.count == 0).map(|r| r.ucs).collect();
    let (ucs0, _) = if intact.is_empty() { (f64::NAN, 0.0) } else { mean_sd(&intact) };
    let mut groups: BTreeMap<SettingKey, Vec<&StrengthRun>> = BTreeMap::new();
    for r in runs.iter().filter(|r| r.key.count > 0) {
        let key = (r.key.aspect_ratio.to_bits(), r.key.paper_count, (r.key.semi_minor * 1e9).round() as u64);
        groups.entry(key).or_default().push(r);
    }
    let out = groups
        .into_iter()
        .map(|(k, g)| {
            let v: Vec<f64> = g.iter().map(|r| r.ucs / ucs0).collect();
            let (mean, sd) = mean_sd(&v);
            let p = g.iter().map(|r| r.key.p).sum::<f64>() / g.len() as f64;
            (k, Normalised { p, mean, sd, seeds: v.len() })
        })
        .collect();
    (out, (ucs0, intact.len()))
}

/// Compares the runs of two scales of `study` (`(name, runs)` each) setting by setting;
/// `None` when no setting was run at both or either scale has no intact run.
pub fn comparison(
    here: (&str, &[StrengthRun]),
    reference: (&str, &[StrengthRun]),
) -> Option<ScaleComparison> {
    let (a, a0) = normalised(here.1);
    let (b, b0) = normalised(reference.1);
    if a0.1 == 0 || b0.1 == 0 {
        return None;
    }
    let settings: Vec<SettingPair> = a
        .iter()
        .filter_map(|(k, x)| {
            b.get(k).map(|y| SettingPair {
                aspect_ratio: f64::from_bits(k.0),
                paper_n: k.1,
                b_um: k.2 as f64 * 1e-3,
                here: *x,
                reference: *y,
                difference: x.mean - y.mean,
            })
        })
        .collect();
    if settings.is_empty() {
        return None;
    }
    let d: Vec<f64> = settings.iter().map(|s| s.difference).collect();
    let (mean_difference, sd_difference) = mean_sd(&d);
    let range = d.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    Some(ScaleComparison {
        scales: (here.0.to_string(), reference.0.to_string()),
        intact_ucs: (a0, b0),
        settings,
        mean_difference,
        sd_difference,
        range_difference: range,
    })
}

/// The static checks of the intact runs (seed, check), in seed order.
fn static_checks(runs: &[StrengthRun]) -> Vec<serde_json::Value> {
    let mut v: Vec<&StrengthRun> = runs.iter().filter(|r| r.static_check.is_some()).collect();
    v.sort_by_key(|r| r.key.seed);
    v.iter()
        .filter_map(|r| {
            let c = r.static_check?;
            Some(serde_json::json!({
                "seed": r.key.seed,
                "E_dynamic_GPa": c.dynamic_youngs_modulus * 1e-9, "E_static_GPa": c.youngs_modulus * 1e-9,
                "E_difference_percent": c.youngs_modulus_difference_percent(),
                "nu_dynamic": c.dynamic_poisson_ratio, "nu_static": c.poisson_ratio,
                "nu_difference": c.poisson_ratio_difference(),
                "E_tangent_GPa": c.tangent_youngs_modulus * 1e-9, "nu_tangent": c.tangent_poisson_ratio,
                "window_strain": [c.window_strain.0, c.window_strain.1],
            }))
        })
        .collect()
}

/// Writes `<dir>/<study>_vs_<reference>.json` (the [`ScaleComparison`] and the static checks
/// of both scales) and a figure of UCS/UCS0 against p at both scales; prints the summary.
pub fn compare(
    study: &StrengthStudy,
    here: (&str, &[StrengthRun]),
    reference: (&str, &[StrengthRun]),
    dir: &Path,
    observer: &crate::events::ObserverHandle,
) -> Result<(), crate::StudyError> {
    let Some(c) = comparison(here, reference) else {
        observer.note(format!(
            "no setting was run at both scales '{}' and '{}': no comparison",
            here.0, reference.0
        ));
        return Ok(());
    };
    observer.note(format!(
        "UCS/UCS0 at '{}' minus at '{}' over {} settings: mean {:+.3}, s.d. {:.3}, range [{:+.3}, {:+.3}]",
        here.0,
        reference.0,
        c.settings.len(),
        c.mean_difference,
        c.sd_difference,
        c.range_difference.0,
        c.range_difference.1
    ));
    let name = format!("{}_{}_vs_{}", study.name, here.0, reference.0);
    let json = serde_json::json!({
        "comparison": c,
        "static_checks": {here.0: static_checks(here.1), reference.0: static_checks(reference.1)},
    });
    let text = serde_json::to_string_pretty(&json).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    write_text(&dir.join(format!("{name}.json")), &(text + "\n"))?;
    let points = |pick: &dyn Fn(&SettingPair) -> Normalised| -> Vec<(f64, f64, f64)> {
        let mut v: Vec<(f64, f64, f64)> = std::iter::once((0.0, 1.0, 0.0))
            .chain(c.settings.iter().map(|s| {
                let n = pick(s);
                (n.p, n.mean, n.sd)
            }))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let label = |scale: &str| match study.scales.get(scale) {
        Some(s) => format!("'{scale}', F = {}", s.specimen.resolution),
        None => format!("'{scale}'"),
    };
    let mut series = Vec::new();
    for (k, (label, pts)) in
        [(label(here.0), points(&|s| s.here)), (label(reference.0), points(&|s| s.reference))]
            .into_iter()
            .enumerate()
    {
        series.push(Series { label, points: pts.clone(), kind: Kind::Points, colour: k });
        series.push(Series { label: String::new(), points: pts, kind: Kind::ThinLine, colour: k });
    }
    let pmax = c.settings.iter().map(|s| s.here.p.max(s.reference.p)).fold(0.01, f64::max);
    let fig = Figure {
        title: format!("UCS/UCS0 over p: scale {} beside {}", label(here.0), label(reference.0)),
        x_label: "pore content p".into(),
        y_label: "UCS / UCS0".into(),
        x_range: (0.0, pmax * 1.1),
        y_range: (0.0, plot::y_top(&series, 1.0) * 1.1),
        series,
    };
    observer.figure(plot::write(&fig, &dir.join(&name)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pores::PoreRunKey;

    fn run(seed: u64, count: usize, p: f64, ucs: f64) -> StrengthRun {
        let pored = count > 0;
        let key = PoreRunKey {
            seed,
            aspect_ratio: if pored { 0.5 } else { 0.0 },
            count,
            paper_count: count,
            semi_minor: if pored { 40e-6 } else { 0.0 },
            p,
            q: 0.0,
        };
        StrengthRun::bare(key, ucs)
    }

    fn close(a: f64, b: f64, epsilon: f64) {
        assert!((a - b).abs() <= epsilon, "{a} against {b}");
    }

    #[test]
    fn the_difference_of_normalised_strengths_is_taken_setting_by_setting() {
        // Scale A: UCS0 = 2000, settings at 0.8 and 0.5 of it; scale B: UCS0 = 1000, 0.9 and 0.6.
        let a = [
            run(1, 0, 0.0, 1900.0),
            run(2, 0, 0.0, 2100.0),
            run(1, 10, 0.01, 1600.0),
            run(1, 30, 0.03, 1000.0),
        ];
        let b =
            [run(1, 0, 0.0, 1000.0), run(1, 10, 0.01, 900.0), run(1, 30, 0.03, 600.0), run(1, 50, 0.05, 1.0)];
        let c = comparison(("a", &a), ("b", &b)).expect("two common settings");
        assert_eq!(c.settings.len(), 2, "the setting run at one scale only is left out");
        close(c.settings[0].difference, 0.8 - 0.9, 1e-12);
        close(c.settings[1].difference, 0.5 - 0.6, 1e-12);
        close(c.mean_difference, -0.1, 1e-12);
        close(c.sd_difference, 0.0, 1e-12);
        assert_eq!(c.intact_ucs, ((2000.0, 2), (1000.0, 1)));
        assert!(comparison(("a", &a), ("b", &b[1..])).is_none(), "no intact run at the reference");
    }
}
