//! Fig 9 and the claims of the paper's Sec. 4.2 about the curves: per aspect ratio the
//! stress-strain and crack-count curves of a representative seed with the five-seed band,
//! the stages of every curve ([`dem_tests::stages`]), and each claim as a rank correlation
//! with the pore content and a verdict, all from the runs (records) of the strength study.

pub mod table;

use crate::pores::PoreRunKey;
use crate::run_file::write_text;
use crate::strength_run::{StrengthRun, StrengthStudy};
use crate::trends::{critical_rho, strength_trends};
use crate::StudyOptions;
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::stages::{read_stages, CurvePoint, CurveStages, StageConfig};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The curve of a run in SI units (the run keeps its stress in MPa).
pub fn curve_points(run: &StrengthRun) -> Vec<CurvePoint> {
    run.curve.iter().map(|&(strain, mpa, cracks)| CurvePoint { strain, stress: mpa * 1e6, cracks }).collect()
}

/// The stages of a run's curve with the default reading; the error names the run.
pub fn run_stages(run: &StrengthRun) -> Result<CurveStages, crate::StudyError> {
    read_stages(&curve_points(run), &StageConfig::default())
        .map_err(|e| crate::StudyError::Failed(format!("run {}: {e}", run.key.label())))
}

/// One claim of the paper about the curves, measured on every run.
pub(crate) struct Claim {
    /// Short name (the key in the summary and the figure's file name).
    pub(crate) id: &'static str,
    /// The claim in the paper's words, condensed.
    text: &'static str,
    /// Where the paper makes it.
    source: &'static str,
    /// What is measured, with its unit.
    measure: &'static str,
    /// The sign of the rank correlation with p that the claim asks for.
    sign: f64,
    /// The measure of one run, in the unit of `measure`.
    pub(crate) value: fn(&CurveStages) -> Option<f64>,
}

pub(crate) const CLAIMS: [Claim; 10] = [
    Claim {
        id: "linear_slope",
        text: "the slope of the stress-strain curve falls as p grows",
        source: "Sec. 4.2, Fig 9",
        measure: "E_lin, slope of the linear stage (GPa)",
        sign: -1.0,
        value: |s| Some(s.linear_modulus / 1e9),
    },
    Claim {
        id: "peak_stress",
        text: "the peak stress falls as p grows",
        source: "Sec. 4.2, Fig 9",
        measure: "peak stress (MPa)",
        sign: -1.0,
        value: |s| Some(s.peak.stress / 1e6),
    },
    Claim {
        id: "peak_strain",
        text: "the strain at the peak falls as p grows",
        source: "Sec. 4.2, Fig 9",
        measure: "strain at the peak (%)",
        sign: -1.0,
        value: |s| Some(s.peak.strain * 100.0),
    },
    Claim {
        id: "linear_strain",
        text: "the linear stage O-A is longer at low p",
        source: "Fig 10, conclusion 2",
        measure: "strain at A (%)",
        sign: -1.0,
        value: |s| Some(s.linear_end.strain * 100.0),
    },
    Claim {
        id: "hardening_strain",
        text: "the nonlinear hardening A-B (to the peak) is longer at low p",
        source: "Fig 10, conclusion 2",
        measure: "strain from A to the peak (%)",
        sign: -1.0,
        value: |s| Some(s.hardening_strain() * 100.0),
    },
    Claim {
        id: "pre_peak_softening",
        text: "a softening period appears before the peak at high p",
        source: "abstract, Sec. 4.2",
        measure: "strain from S to the peak over the peak strain (-)",
        sign: 1.0,
        value: |s| Some(s.softening_strain() / s.peak.strain),
    },
    Claim {
        id: "drop_strain",
        text: "after the peak the stress falls slower at high p",
        source: "Fig 10 (B-C), conclusion 2",
        measure: "strain to fall from the peak to 80 % (%)",
        sign: 1.0,
        value: |s| s.drop_strain.map(|d| d * 100.0),
    },
    Claim {
        id: "brittleness",
        text: "the curve is less brittle at high p (a less steep B-C)",
        source: "Fig 10, Sec. 4.2",
        measure: "post-peak secant modulus over E_lin (-)",
        sign: -1.0,
        value: |s| s.brittleness(),
    },
    Claim {
        id: "initiation_strain",
        text: "high p makes cracks initiate earlier",
        source: "Sec. 4.2",
        measure: "strain at crack initiation over the peak strain (-)",
        sign: -1.0,
        value: |s| s.crack_initiation.map(|i| i.strain / s.peak.strain),
    },
    Claim {
        id: "cracks_before_peak",
        text: "high p fails during the rapid growth of the crack count",
        source: "Sec. 4.2",
        measure: "cracks at the peak over cracks at the end (-)",
        sign: 1.0,
        value: |s| (s.end.cracks > 0).then(|| s.peak.cracks as f64 / s.end.cracks as f64),
    },
];

/// The stages of one run, a row of `<study>_stages.csv` and of the summary.
#[derive(Debug, Clone, Serialize)]
pub struct StageRow {
    /// The run.
    #[serde(flatten)]
    pub key: PoreRunKey,
    /// Its stages.
    pub stages: CurveStages,
}

/// The verdict of one claim at one aspect ratio.
#[derive(Debug, Clone, Serialize)]
pub struct ClaimAtAspectRatio {
    /// Aspect ratio.
    pub aspect_ratio: f64,
    /// Spearman's rho of the seed means of the settings against p.
    pub spearman: Option<f64>,
    /// Settings with a seed mean.
    pub settings: usize,
    /// Whether rho has the claimed sign and exceeds the 5 % critical value.
    pub met: bool,
}

/// One claim over every aspect ratio, with the ordering across aspect ratios.
#[derive(Debug, Clone, Serialize)]
pub struct ClaimVerdict {
    /// Short name.
    pub id: &'static str,
    /// The claim.
    pub claim: &'static str,
    /// Where the paper makes it.
    pub source: &'static str,
    /// What is measured.
    pub measure: &'static str,
    /// The sign of the correlation with p the claim asks for.
    pub expected_sign: f64,
    /// The 5 % two-sided critical value of rho for the number of settings.
    pub critical_rho: f64,
    /// Mean and s.d. of the measure over the intact runs.
    pub intact: (f64, f64),
    /// Per aspect ratio.
    pub per_aspect_ratio: Vec<ClaimAtAspectRatio>,
    /// Seed pairs (same seed and setting, neighbouring aspect ratios) in which the smaller
    /// aspect ratio has the smaller value, and how many pairs were compared.
    pub smaller_ar_lower: (f64, usize),
    /// `met` at every aspect ratio, `not met` at none, `partly met` otherwise.
    pub verdict: &'static str,
}

/// The three crack-count stages at one aspect ratio (and for the intact runs, aspect ratio 0).
#[derive(Debug, Clone, Serialize)]
pub struct CrackStageCount {
    /// Aspect ratio (0: the intact runs).
    pub aspect_ratio: f64,
    /// Runs read.
    pub runs: usize,
    /// Runs whose count shows quiet, stable and unstable growth, in that order.
    pub three_stages: usize,
    /// Runs whose unstable growth begins at or before the peak.
    pub unstable_before_peak: usize,
}

/// What `summary.json` of a curves study holds.
#[derive(Debug, Clone, Serialize)]
pub struct CurvesSummary {
    /// Study name.
    pub study: String,
    /// Scale.
    pub scale: String,
    /// Runs read.
    pub runs: usize,
    /// Runs whose curve has no stages, with the reason.
    pub unread: Vec<String>,
    /// The settings of the stage reading.
    pub stage_settings: StageConfig,
    /// The claims with their verdicts.
    pub claims: Vec<ClaimVerdict>,
    /// The crack-count stages.
    pub crack_stages: Vec<CrackStageCount>,
    /// The curves drawn: per aspect ratio, the representative seed of each setting.
    pub drawn: Vec<DrawnCurve>,
    /// Every run's stages.
    pub stages: Vec<StageRow>,
}

/// A curve drawn in the figure.
#[derive(Debug, Clone, Serialize)]
pub struct DrawnCurve {
    /// Aspect ratio of the figure (the intact specimen is drawn in every one).
    pub aspect_ratio: f64,
    /// The representative run: the seed of the median strength of its setting.
    pub run: PoreRunKey,
    /// Seeds of the band.
    pub seeds: usize,
}

/// Fig 9 with its stages and claims: figures, `<study>_stages.csv` and `summary.json` in `dir`.
pub fn write(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    dir: &Path,
) -> Result<(), crate::StudyError> {
    write_recorded(study, opts, runs, None, dir)
}

/// As [`write()`], with the provenance of the runs' records for the heading of `claims.md`.
pub fn write_recorded(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    provenance: Option<&crate::records::RecordsProvenance>,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let scale = study
        .scales
        .get(&opts.scale)
        .ok_or_else(|| crate::StudyError::Failed(format!("no scale {:?}", opts.scale)))?;
    let mut staged: Vec<(&StrengthRun, CurveStages)> = Vec::new();
    let mut unread = Vec::new();
    for r in runs {
        match run_stages(r) {
            Ok(s) => staged.push((r, s)),
            Err(e) => unread.push(e.to_string()),
        }
    }
    if staged.is_empty() {
        return Err(format!("no run has a curve with stages: {unread:?}").into());
    }
    let claims: Vec<ClaimVerdict> = CLAIMS.iter().map(|c| verdict(c, &staged)).collect();
    let mut crack_stages = Vec::new();
    for ar in std::iter::once(0.0).chain(study.aspect_ratios.iter().copied()) {
        let of: Vec<&CurveStages> =
            staged.iter().filter(|(r, _)| r.key.aspect_ratio == ar).map(|(_, s)| s).collect();
        crack_stages.push(CrackStageCount {
            aspect_ratio: ar,
            runs: of.len(),
            three_stages: of.iter().filter(|s| s.three_crack_stages()).count(),
            unstable_before_peak: of
                .iter()
                .filter(|s| s.unstable_growth.is_some_and(|u| u.index <= s.peak.index))
                .count(),
        });
    }
    let b2 = study.curve_b2_um.or_else(|| scale.b2_um.first().copied()).ok_or("the scale has no b2_um")?;
    let mut drawn = Vec::new();
    for &ar in &study.aspect_ratios {
        drawn.extend(draw_aspect_ratio(study, opts, ar, b2, &staged, dir)?);
    }
    for c in &CLAIMS {
        claim_figure(study, opts, c, &staged, dir);
    }
    let mut csv = String::from(
        "seed,aspect_ratio,paper_N,N,b_um,p,E_lin_GPa,strain_A,stress_A_MPa,strain_S,strain_peak,\
         stress_peak_MPa,post_peak_modulus_GPa,drop_strain,strain_I,strain_U,cracks_peak,cracks_end\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.6e}"));
    for (r, s) in &staged {
        let k = &r.key;
        csv.push_str(&format!(
            "{},{},{},{},{:.2},{:.5},{:.2},{:.6e},{:.1},{:.6e},{:.6e},{:.1},{},{},{},{},{},{}\n",
            k.seed,
            k.aspect_ratio,
            k.paper_count,
            k.count,
            k.semi_minor * 1e6,
            k.p,
            s.linear_modulus / 1e9,
            s.linear_end.strain,
            s.linear_end.stress / 1e6,
            s.softening_onset.strain,
            s.peak.strain,
            s.peak.stress / 1e6,
            opt(s.post_peak_modulus.map(|m| m / 1e9)),
            opt(s.drop_strain),
            opt(s.crack_initiation.map(|i| i.strain)),
            opt(s.unstable_growth.map(|u| u.strain)),
            s.peak.cracks,
            s.end.cracks,
        ));
    }
    write_text(&dir.join(format!("{}_stages.csv", study.name)), &csv)?;
    let table = table::markdown(&claims, &crack_stages, &staged, provenance);
    write_text(&dir.join("claims.md"), &table)?;
    let summary = CurvesSummary {
        study: study.name.clone(),
        scale: opts.scale.clone(),
        runs: staged.len(),
        unread,
        stage_settings: StageConfig::default(),
        claims,
        crack_stages,
        drawn,
        stages: staged.iter().map(|(r, s)| StageRow { key: r.key.clone(), stages: *s }).collect(),
    };
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    write_text(&dir.join("summary.json"), &text)?;
    opts.observer.wrote(dir.join("summary.json"));
    Ok(())
}

/// The verdict of one claim over the staged runs.
fn verdict(c: &Claim, staged: &[(&StrengthRun, CurveStages)]) -> ClaimVerdict {
    let by_run: BTreeMap<String, f64> =
        staged.iter().filter_map(|(r, s)| (c.value)(s).map(|v| (r.key.label(), v))).collect();
    let runs: Vec<StrengthRun> = staged.iter().map(|(r, _)| (*r).clone()).collect();
    let trends = strength_trends(&runs, &|r: &StrengthRun| by_run.get(&r.key.label()).copied());
    let intact: Vec<f64> =
        staged.iter().filter(|(r, _)| r.key.count == 0).filter_map(|(_, s)| (c.value)(s)).collect();
    let per_aspect_ratio: Vec<ClaimAtAspectRatio> = trends
        .per_aspect_ratio
        .iter()
        .map(|t| {
            let crit = critical_rho(t.settings);
            ClaimAtAspectRatio {
                aspect_ratio: t.aspect_ratio,
                spearman: t.spearman_settings,
                settings: t.settings,
                met: t.spearman_settings.is_some_and(|rho| rho * c.sign > crit),
            }
        })
        .collect();
    let met = per_aspect_ratio.iter().filter(|a| a.met).count();
    let settings = per_aspect_ratio.iter().map(|a| a.settings).max().unwrap_or(0);
    ClaimVerdict {
        id: c.id,
        claim: c.text,
        source: c.source,
        measure: c.measure,
        expected_sign: c.sign,
        critical_rho: critical_rho(settings),
        intact: if intact.is_empty() { (f64::NAN, f64::NAN) } else { crate::stats::mean_sd(&intact) },
        smaller_ar_lower: (trends.ordering.smaller_weaker_fraction, trends.ordering.pairs),
        verdict: match met {
            0 => "not met",
            m if m == per_aspect_ratio.len() => "met",
            _ => "partly met",
        },
        per_aspect_ratio,
    }
}

/// The stress at `strain` on a curve (linear between samples); `None` beyond its ends.
fn stress_at(curve: &[(f64, f64, u64)], strain: f64, value: fn(&(f64, f64, u64)) -> f64) -> Option<f64> {
    let k = curve.windows(2).position(|w| w[0].0 <= strain && strain <= w[1].0)?;
    let (a, b) = (&curve[k], &curve[k + 1]);
    let t = if b.0 > a.0 { (strain - a.0) / (b.0 - a.0) } else { 0.0 };
    Some(value(a) + t * (value(b) - value(a)))
}

/// The band of `runs` on a common strain axis: at each of 100 strains, the middle and half
/// width of the range of the seeds that reach it (at least two).
fn band(runs: &[&StrengthRun], value: fn(&(f64, f64, u64)) -> f64) -> Vec<(f64, f64, f64)> {
    let end = runs.iter().filter_map(|r| r.curve.last().map(|p| p.0)).fold(0.0, f64::max);
    (0..=100)
        .filter_map(|i| {
            let e = end * i as f64 / 100.0;
            let v: Vec<f64> = runs.iter().filter_map(|r| stress_at(&r.curve, e, value)).collect();
            (v.len() >= 2).then(|| {
                let (lo, hi) =
                    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
                (e * 100.0, 0.5 * (lo + hi), 0.5 * (hi - lo))
            })
        })
        .collect()
}

/// Draws the stress and crack-count figures of one aspect ratio: the intact specimen and
/// every count at `b2_um`, each as its median-strength seed over the band of its seeds.
fn draw_aspect_ratio(
    study: &StrengthStudy,
    opts: &StudyOptions,
    ar: f64,
    b2_um: f64,
    staged: &[(&StrengthRun, CurveStages)],
    dir: &Path,
) -> Result<Vec<DrawnCurve>, crate::StudyError> {
    let semi_minor = dem_defects::equal_content_semi_minor(b2_um * 1e-6, 0.5, ar)
        .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    // Settings: (paper count, runs of the setting); the intact specimen first.
    let mut settings: BTreeMap<usize, Vec<&(&StrengthRun, CurveStages)>> = BTreeMap::new();
    for x in staged {
        let k = &x.0.key;
        let at_b2 =
            k.count > 0 && k.aspect_ratio == ar && (k.semi_minor - semi_minor).abs() <= 1e-9 * semi_minor;
        if k.count == 0 || at_b2 {
            settings.entry(k.paper_count).or_default().push(x);
        }
    }
    let mut stress = Vec::new();
    let mut cracks = Vec::new();
    let (mut a_marks, mut s_marks) = (Vec::new(), Vec::new());
    let mut drawn = Vec::new();
    let (mut emax, mut smax, mut cmax) = (1e-4f64, 1.0f64, 1.0f64);
    for (colour, group) in settings.values().enumerate() {
        let mut by_strength: Vec<&&(&StrengthRun, CurveStages)> = group.iter().collect();
        by_strength.sort_by(|a, b| a.0.ucs.total_cmp(&b.0.ucs));
        let (rep, st) = *by_strength[(by_strength.len() - 1) / 2];
        let label = match rep.key.count {
            0 => "intact".to_string(),
            _ => format!("p = {:.4} (N = {})", rep.key.p, rep.key.paper_count),
        };
        let members: Vec<&StrengthRun> = group.iter().map(|x| x.0).collect();
        for r in &members {
            for &(e, s, c) in &r.curve {
                emax = emax.max(e);
                smax = smax.max(s);
                cmax = cmax.max(c as f64);
            }
        }
        stress.push(Series {
            label: String::new(),
            points: band(&members, |p| p.1),
            kind: Kind::Band,
            colour,
        });
        cracks.push(Series {
            label: String::new(),
            points: band(&members, |p| p.2 as f64),
            kind: Kind::Band,
            colour,
        });
        stress.push(Series {
            label: format!("{label}, seed {}", rep.key.seed),
            points: rep.curve.iter().map(|&(e, s, _)| (e * 100.0, s, 0.0)).collect(),
            kind: Kind::Line,
            colour,
        });
        cracks.push(Series {
            label: format!("{label}, seed {}", rep.key.seed),
            points: rep.curve.iter().map(|&(e, _, c)| (e * 100.0, c as f64, 0.0)).collect(),
            kind: Kind::Line,
            colour,
        });
        a_marks.push((st.linear_end.strain * 100.0, st.linear_end.stress / 1e6, 0.0));
        s_marks.push((st.softening_onset.strain * 100.0, st.softening_onset.stress / 1e6, 0.0));
        drawn.push(DrawnCurve { aspect_ratio: ar, run: rep.key.clone(), seeds: members.len() });
    }
    stress.push(Series {
        label: "A: end of the linear stage".into(),
        points: a_marks,
        kind: Kind::OpenMarks,
        colour: 0,
    });
    stress.push(Series {
        label: "S: onset of pre-peak softening".into(),
        points: s_marks,
        kind: Kind::Crosses,
        colour: 0,
    });
    let seeds = settings.values().map(Vec::len).max().unwrap_or(0);
    for (what, series, y_label, ymax) in [
        ("stress", stress, "axial stress (MPa)", smax),
        ("cracks", cracks, "microcracks (broken bonds)", cmax),
    ] {
        let fig = Figure {
            title: format!(
                "Ar = {ar}, b2 = {b2_um} um: {what} vs strain ({} scale; median-strength seed, band of {seeds})",
                opts.scale
            ),
            x_label: "axial strain (%)".into(),
            y_label: y_label.into(),
            x_range: (0.0, emax * 100.0 * 1.05),
            y_range: (0.0, ymax * 1.1),
            series,
        };
        opts.observer.figure(plot::write(&fig, &dir.join(format!("{}_{what}_ar{ar}", study.name))));
    }
    Ok(drawn)
}

/// One claim's measure against p: seed mean and s.d. per setting, a series per aspect ratio.
fn claim_figure(
    study: &StrengthStudy,
    opts: &StudyOptions,
    c: &Claim,
    staged: &[(&StrengthRun, CurveStages)],
    dir: &Path,
) {
    let intact: Vec<f64> =
        staged.iter().filter(|(r, _)| r.key.count == 0).filter_map(|(_, s)| (c.value)(s)).collect();
    let mut series = Vec::new();
    let mut pmax: f64 = 0.01;
    for (colour, &ar) in study.aspect_ratios.iter().enumerate() {
        let mut groups: BTreeMap<(usize, u64), Vec<f64>> = BTreeMap::new();
        let mut p_of = BTreeMap::new();
        for (r, s) in staged.iter().filter(|(r, _)| r.key.count > 0 && r.key.aspect_ratio == ar) {
            if let Some(v) = (c.value)(s) {
                let key = (r.key.paper_count, r.key.semi_minor.to_bits());
                groups.entry(key).or_default().push(v);
                p_of.insert(key, r.key.p);
            }
        }
        let mut points: Vec<(f64, f64, f64)> = Vec::new();
        if !intact.is_empty() {
            let (m, sd) = crate::stats::mean_sd(&intact);
            points.push((0.0, m, sd));
        }
        for (k, v) in &groups {
            let (m, sd) = crate::stats::mean_sd(v);
            pmax = pmax.max(p_of[k]);
            points.push((p_of[k], m, sd));
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series { label: format!("Ar = {ar}"), points, kind: Kind::Points, colour });
    }
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.1.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.1 - p.2), h.max(p.1 + p.2)));
    if !lo.is_finite() {
        return;
    }
    let pad = 0.08 * (hi - lo).max(1e-12);
    let fig = Figure {
        title: format!("{}: {} ({} scale)", c.id.replace('_', " "), c.text, opts.scale),
        x_label: "pore content p".into(),
        y_label: c.measure.into(),
        x_range: (-0.002, pmax * 1.08),
        y_range: (lo - pad, hi + pad),
        series,
    };
    opts.observer.figure(plot::write(&fig, &dir.join(format!("{}_claim_{}", study.name, c.id))));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_claim_reads_a_synthetic_curve() {
        // Linear at 400 GPa to 0.4 %, flat to 0.45 %, then down to 80 % at ten times E.
        let curve: Vec<CurvePoint> = (0..=120)
            .map(|i| {
                let e = 4.7e-3 * i as f64 / 120.0;
                let s = 400e9 * e.min(4e-3) - 4000e9 * (e - 4.5e-3).max(0.0);
                CurvePoint { strain: e, stress: s, cracks: (1e6 * (e - 2e-3).max(0.0)) as u64 }
            })
            .collect();
        let s = read_stages(&curve, &StageConfig::default()).unwrap();
        for c in &CLAIMS {
            let v = (c.value)(&s);
            assert!(v.is_some_and(f64::is_finite), "{}: {v:?}", c.id);
        }
    }
}
