//! Fig 8's claims and their verdicts (`fig8-claims.md`), from the mode of every run over
//! (1/Ar, p) by each reading. The rules below were written, and tested on synthetic maps,
//! before they met a full-scale Fig 8 with its Ar = 1/3 and 1/4 columns; no threshold here
//! is fitted to the paper's figure.

use super::{critical, ModeRow, TABLE5_BOUNDARIES};
use crate::records::RecordsProvenance;
use crate::stats::mean_sd;
use crate::trends::{critical_rho, spearman};
use dem_tests::modes::FailureMode;
use std::collections::BTreeMap;

/// Region D's setting, Fig 7's: N = 30 pores of b2 = 30 um, p = 0.0212 at every Ar (equal
/// pore area per Ar, Table 3).
pub const REGION_D: (usize, f64) = (30, 30.0);

/// Which reading's mode a claim reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reading {
    /// The macrocrack rule.
    Rule,
    /// The band reading (`docs/modes.md`), absent for a run without its cracks.
    Bands,
}

impl Reading {
    /// Both, the rule first.
    pub const BOTH: [Reading; 2] = [Reading::Rule, Reading::Bands];

    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Reading::Rule => "rule",
            Reading::Bands => "bands",
        }
    }

    /// A run's mode by this reading (undetermined where the reading has none).
    pub fn mode(self, r: &ModeRow) -> FailureMode {
        let letter = match self {
            Reading::Rule => Some(r.mode.as_str()),
            Reading::Bands => r.band_mode.as_deref(),
        };
        from_letter(letter.unwrap_or("-"))
    }
}

/// The mode of a region letter (`-` or anything else: undetermined).
pub fn from_letter(letter: &str) -> FailureMode {
    match letter {
        "A" => FailureMode::BrittleFracture,
        "B" => FailureMode::TensileShearMix,
        "C" => FailureMode::AxialSplitting,
        _ => FailureMode::Undetermined,
    }
}

const MODES: [FailureMode; 4] = [
    FailureMode::BrittleFracture,
    FailureMode::TensileShearMix,
    FailureMode::AxialSplitting,
    FailureMode::Undetermined,
];

/// The mode that strictly more runs have than each other (undetermined competes as a mode
/// of its own, as in the sensitivity study's score); `None` for a tie, no runs, or
/// undetermined as the commonest.
pub fn modal(modes: impl IntoIterator<Item = FailureMode>) -> Option<FailureMode> {
    let mut n = [0usize; 4];
    for m in modes {
        n[MODES.iter().position(|x| *x == m).unwrap_or(3)] += 1;
    }
    let max = n.iter().copied().max().unwrap_or(0);
    let at: Vec<usize> = (0..4).filter(|&i| n[i] == max).collect();
    (max > 0 && at.len() == 1 && at[0] < 3).then(|| MODES[at[0]])
}

/// A claim's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The measure meets the claim.
    Met,
    /// Part of it.
    PartlyMet,
    /// The measure contradicts it.
    NotMet,
    /// Too little to say (fewer aspect ratios than the rule needs).
    Undecided,
}

impl Verdict {
    /// As the tables write it.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Met => "met",
            Verdict::PartlyMet => "partly met",
            Verdict::NotMet => "not met",
            Verdict::Undecided => "undecided",
        }
    }
}

/// Claims 1 and 2 ("when the pore content is low or high enough, the modes are brittle
/// fracture or axial splitting and are not affected by the aspect ratio"): the commonest
/// mode of each aspect ratio's runs in the range is `want`. Met at every aspect ratio,
/// partly met at more than half of them, not met otherwise; undecided without runs.
pub fn everywhere(modal_by_ar: &[(f64, Option<FailureMode>)], want: FailureMode) -> Verdict {
    let n = modal_by_ar.len();
    let k = modal_by_ar.iter().filter(|x| x.1 == Some(want)).count();
    match () {
        _ if n == 0 => Verdict::Undecided,
        _ if k == n => Verdict::Met,
        _ if 2 * k > n => Verdict::PartlyMet,
        _ => Verdict::NotMet,
    }
}

/// Claims 3 and 4 ("the flatter the pore, the more easily the mode changes from brittle
/// fracture to the mix, or from the mix to axial splitting"): the mean critical pore content
/// of the transition falls as 1/Ar grows. `points` are (1/Ar, mean critical p). Spearman's rho
/// of the two: met at or below minus the 5 % two-sided critical value for that many aspect
/// ratios ([`critical_rho`]), partly met below zero, not met at zero or above; undecided
/// with fewer than three aspect ratios.
pub fn falls(points: &[(f64, f64)]) -> (Option<f64>, Verdict) {
    if points.len() < 3 {
        return (None, Verdict::Undecided);
    }
    let (x, y): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let Some(rho) = spearman(&x, &y) else { return (None, Verdict::Undecided) };
    let v = if rho <= -critical_rho(points.len()) {
        Verdict::Met
    } else if rho < 0.0 {
        Verdict::PartlyMet
    } else {
        Verdict::NotMet
    };
    (Some(rho), v)
}

/// Claim 5, region D ("with the decrease of Ar the mode could transfer from brittle fracture
/// to the mix and finally to axial splitting", around p = 0.0212): the commonest modes at
/// [`REGION_D`], in order of rising 1/Ar, skipping aspect ratios without one. Met: they never
/// step back (A, then B, then C), the first is A and the last C, and at most one aspect ratio
/// has no commonest mode; partly met: they never step back and take at least two modes; not
/// met otherwise; undecided with fewer than three commonest modes.
pub fn region_d(by_inverse_ar: &[(f64, Option<FailureMode>)]) -> Verdict {
    let mut seq: Vec<(f64, FailureMode)> =
        by_inverse_ar.iter().filter_map(|x| x.1.map(|m| (x.0, m))).collect();
    seq.sort_by(|a, b| a.0.total_cmp(&b.0));
    let modes: Vec<FailureMode> = seq.into_iter().map(|x| x.1).collect();
    if modes.len() < 3 {
        return Verdict::Undecided;
    }
    let monotone = modes.windows(2).all(|w| w[0] <= w[1]);
    let distinct = modes.first() != modes.last();
    let missing = by_inverse_ar.len() - modes.len();
    match () {
        _ if monotone
            && modes.first() == Some(&FailureMode::BrittleFracture)
            && modes.last() == Some(&FailureMode::AxialSplitting)
            && missing <= 1 =>
        {
            Verdict::Met
        }
        _ if monotone && distinct => Verdict::PartlyMet,
        _ => Verdict::NotMet,
    }
}

/// The b2 (um) of a run's setting: its semi-minor axis at equal pore area with Ar = 0.5.
fn b2_um(r: &ModeRow) -> f64 {
    r.b_um * (0.5 / r.aspect_ratio).sqrt()
}

fn letter(m: Option<FailureMode>) -> &'static str {
    m.map_or("-", FailureMode::letter)
}

/// What one reading measures on the map: per aspect ratio (1/Ar ascending) the commonest
/// mode at low p, at high p and at region D, and the mean critical p of each transition
/// with the seeds that reach it.
#[derive(Debug, Clone, Default)]
pub struct MapMeasures {
    /// (Ar, commonest mode of the intact runs and the runs below Table 5's first boundary).
    pub low: Vec<(f64, Option<FailureMode>)>,
    /// (Ar, commonest mode of the runs at or above Table 5's second boundary).
    pub high: Vec<(f64, Option<FailureMode>)>,
    /// (Ar, commonest mode at [`REGION_D`]); aspect ratios without runs there are left out.
    pub region_d: Vec<(f64, Option<FailureMode>)>,
    /// The A-B critical p per aspect ratio.
    pub ab: Vec<Transition>,
    /// The same for B-C.
    pub bc: Vec<Transition>,
}

/// One transition's critical pore contents at one aspect ratio.
#[derive(Debug, Clone, Default)]
pub struct Transition {
    /// Aspect ratio.
    pub aspect_ratio: f64,
    /// The critical p of each seed that reaches the transition (seed order).
    pub p_critical: Vec<f64>,
    /// Seeds with runs at this aspect ratio.
    pub seeds: usize,
}

impl Transition {
    /// Mean and s.d. over the seeds that reach it; `None` if none does.
    pub fn mean_sd(&self) -> Option<(f64, f64)> {
        (!self.p_critical.is_empty()).then(|| mean_sd(&self.p_critical))
    }
}

/// The measures of `reading` on `rows` (the intact runs join every aspect ratio's sequence).
pub fn measures(rows: &[ModeRow], reading: Reading) -> MapMeasures {
    let mut ars: Vec<f64> = rows.iter().filter(|r| r.paper_count > 0).map(|r| r.aspect_ratio).collect();
    ars.sort_by(|a, b| b.total_cmp(a));
    ars.dedup();
    let (lo, hi) = TABLE5_BOUNDARIES;
    let mut m = MapMeasures::default();
    for &ar in &ars {
        let of: Vec<&ModeRow> = rows
            .iter()
            .filter(|r| r.paper_count == 0 || (r.aspect_ratio == ar && r.paper_count > 0))
            .collect();
        let mode_of = |keep: &dyn Fn(&ModeRow) -> bool| {
            modal(of.iter().copied().filter(|r| keep(r)).map(|r| reading.mode(r)))
        };
        m.low.push((ar, mode_of(&|r| r.paper_count == 0 || r.p < lo)));
        if of.iter().any(|r| r.paper_count > 0 && r.p >= hi) {
            m.high.push((ar, mode_of(&|r| r.paper_count > 0 && r.p >= hi)));
        }
        let at_d = |r: &ModeRow| r.paper_count == REGION_D.0 && (b2_um(r) - REGION_D.1).abs() < 0.05;
        if of.iter().any(|r| at_d(r)) {
            m.region_d.push((ar, mode_of(&at_d)));
        }
        let mut per_seed: BTreeMap<u64, Vec<(f64, FailureMode)>> = BTreeMap::new();
        for r in &of {
            per_seed.entry(r.seed).or_default().push((r.p + 0.0, reading.mode(r)));
        }
        for seq in per_seed.values_mut() {
            seq.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        for (to, out) in [(FailureMode::TensileShearMix, &mut m.ab), (FailureMode::AxialSplitting, &mut m.bc)]
        {
            let p_critical = per_seed.values().filter_map(|s| critical(s, to)).collect();
            out.push(Transition { aspect_ratio: ar, p_critical, seeds: per_seed.len() });
        }
    }
    m
}

fn by_ar(v: &[(f64, Option<FailureMode>)]) -> String {
    v.iter().map(|(ar, m)| format!("{}: {}", ar_name(*ar), letter(*m))).collect::<Vec<_>>().join(", ")
}

/// An aspect ratio as the paper writes it (1/3, 1/4) or as a decimal.
fn ar_name(ar: f64) -> String {
    let inv = 1.0 / ar;
    if (inv - inv.round()).abs() < 1e-9 && inv.round() > 2.0 && ar != 0.2 {
        format!("1/{}", inv.round())
    } else {
        format!("{ar}")
    }
}

fn critical_cells(v: &[Transition]) -> String {
    v.iter()
        .filter_map(|t| {
            let (m, sd) = t.mean_sd()?;
            Some(format!(
                "{}: {m:.4} +- {sd:.4} ({}/{})",
                ar_name(t.aspect_ratio),
                t.p_critical.len(),
                t.seeds
            ))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `fig8-claims.md`: the paper's five claims about Fig 8, each with both readings'
/// measures and verdicts by the rules of this module.
pub fn claims_markdown(rows: &[ModeRow], provenance: Option<&RecordsProvenance>) -> String {
    let (lo, hi) = TABLE5_BOUNDARIES;
    let ars = rows.iter().filter(|r| r.paper_count > 0).map(|r| r.aspect_ratio.to_bits());
    let ars = ars.collect::<std::collections::BTreeSet<_>>().len();
    let mut s = format!(
        "{} runs at {ars} aspect ratios; {}. Modes: A brittle fracture, B tensile-shear mix, C axial splitting, \
         - no commonest mode; critical p: mean +- s.d. over the seeds that reach the transition (seeds \
         reaching / seeds); rules in `dem_study::failure::fig8`.\n\n\
         | claim (paper, Fig 8) | reading | measured | verdict |\n|---|---|---|---|\n",
        rows.len(),
        RecordsProvenance::line_of(provenance)
    );
    for reading in Reading::BOTH {
        let m = measures(rows, reading);
        let inv = |v: &[Transition]| {
            v.iter().filter_map(|t| t.mean_sd().map(|(m, _)| (1.0 / t.aspect_ratio, m))).collect::<Vec<_>>()
        };
        let (ab, bc) = (inv(&m.ab), inv(&m.bc));
        let (rho_ab, v_ab) = falls(&ab);
        let (rho_bc, v_bc) = falls(&bc);
        let rho = |r: Option<f64>, n: usize| {
            r.map_or("rho -".into(), |r| {
                format!("rho {r:+.2} over 1/Ar (5 % critical -{:.2})", critical_rho(n))
            })
        };
        let d: Vec<(f64, Option<FailureMode>)> = m.region_d.iter().map(|x| (1.0 / x.0, x.1)).collect();
        let lines = [
            (
                format!("brittle fracture (A) at low p (intact and p < {lo}) at every Ar"),
                by_ar(&m.low),
                everywhere(&m.low, FailureMode::BrittleFracture),
            ),
            (
                format!("axial splitting (C) at high p (p >= {hi}) at every Ar"),
                by_ar(&m.high),
                everywhere(&m.high, FailureMode::AxialSplitting),
            ),
            (
                "the A-B critical p falls as pores flatten (1/Ar up)".into(),
                format!("{}; {}", critical_cells(&m.ab), rho(rho_ab, ab.len())),
                v_ab,
            ),
            (
                "the B-C critical p falls as pores flatten".into(),
                format!("{}; {}", critical_cells(&m.bc), rho(rho_bc, bc.len())),
                v_bc,
            ),
            (
                "region D: A, then B, then C as 1/Ar grows at p = 0.0212 (N = 30, b2 = 30 um)".into(),
                by_ar(&m.region_d),
                region_d(&d),
            ),
        ];
        for (claim, measured, verdict) in lines {
            s += &format!("| {claim} | {} | {measured} | {} |\n", reading.name(), verdict.text());
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use FailureMode::*;

    fn run(seed: u64, ar: f64, n: usize, b2: f64, rule: &str, bands: &str) -> ModeRow {
        let b_um = if n == 0 { 0.0 } else { b2 * (ar / 0.5).sqrt() };
        ModeRow {
            seed,
            aspect_ratio: if n == 0 { 0.0 } else { ar },
            paper_count: n,
            count: n,
            b_um,
            // Eq 9 with Table 3's equal areas: N 2 pi b2^2 over the 2 x 4 mm specimen.
            p: n as f64 * 2.0 * std::f64::consts::PI * (b2 * 1e-6).powi(2) / 8e-6,
            ucs_mpa: 2000.0,
            microcracks: 100,
            tensile_fraction: 1.0,
            macrocracks: 1,
            in_macrocracks: 0.5,
            spanning_deg: vec![],
            shear_band_share: 0.5,
            axial_share: 0.5,
            axial_fraction: Some(0.5),
            macro_tensile_length_share: 1.0,
            mode: rule.into(),
            mode_label: String::new(),
            band_mode: Some(bands.into()),
            band_axial_fraction: Some(0.5),
            bands: None,
            in_bands: None,
            band_kinematic: None,
        }
    }

    #[test]
    fn the_commonest_mode_needs_a_strict_majority_and_a_letter() {
        assert_eq!(modal([BrittleFracture, BrittleFracture, AxialSplitting]), Some(BrittleFracture));
        assert_eq!(modal([BrittleFracture, AxialSplitting]), None);
        assert_eq!(modal([Undetermined, Undetermined, BrittleFracture]), None);
        assert_eq!(modal([]), None);
    }

    #[test]
    fn each_rule_gives_each_verdict() {
        let a = Some(BrittleFracture);
        let c = Some(AxialSplitting);
        assert_eq!(everywhere(&[(1.0, a), (0.5, a)], BrittleFracture), Verdict::Met);
        assert_eq!(everywhere(&[(1.0, a), (0.5, a), (0.2, c)], BrittleFracture), Verdict::PartlyMet);
        assert_eq!(everywhere(&[(1.0, a), (0.5, c)], BrittleFracture), Verdict::NotMet);
        assert_eq!(everywhere(&[], BrittleFracture), Verdict::Undecided);
        // Five aspect ratios: the 5 % critical rho is 0.88, so one swap (-0.9) still meets.
        let pts = |y: [f64; 5]| [1.0, 2.0, 3.0, 4.0, 5.0].into_iter().zip(y).collect::<Vec<_>>();
        assert_eq!(falls(&pts([0.05, 0.04, 0.03, 0.02, 0.01])).1, Verdict::Met);
        assert_eq!(falls(&pts([0.04, 0.05, 0.03, 0.02, 0.01])).1, Verdict::Met);
        assert_eq!(falls(&pts([0.03, 0.05, 0.04, 0.01, 0.02])).1, Verdict::PartlyMet);
        assert_eq!(falls(&pts([0.01, 0.02, 0.03, 0.04, 0.05])).1, Verdict::NotMet);
        assert_eq!(falls(&pts([0.01, 0.02, 0.03, 0.04, 0.05])[..2]).1, Verdict::Undecided);
        let b = Some(TensileShearMix);
        let seq =
            |m: [Option<FailureMode>; 5]| [1.0, 2.0, 3.0, 4.0, 5.0].into_iter().zip(m).collect::<Vec<_>>();
        assert_eq!(region_d(&seq([a, a, b, c, c])), Verdict::Met);
        assert_eq!(region_d(&seq([a, None, b, b, c])), Verdict::Met);
        assert_eq!(region_d(&seq([a, None, None, b, c])), Verdict::PartlyMet);
        assert_eq!(region_d(&seq([b, b, c, c, c])), Verdict::PartlyMet);
        assert_eq!(region_d(&seq([a, c, b, c, c])), Verdict::NotMet);
        assert_eq!(region_d(&seq([a, a, a, a, a])), Verdict::NotMet);
        assert_eq!(region_d(&seq([a, None, None, None, c])), Verdict::Undecided);
    }

    /// A synthetic map on fig11's grid drawn as the paper's Fig 8 (the band letters) and the
    /// same with its transitions reversed in Ar (the rule letters): the first meets every
    /// claim; the second meets the two Ar-free ones and none of the three about flatter pores.
    #[test]
    fn a_map_drawn_as_the_paper_meets_every_claim_and_its_reverse_only_the_ar_free_ones() {
        let ars = [1.0, 0.5, 1.0 / 3.0, 0.25, 0.2];
        // A-B and B-C thresholds of p per Ar (1/Ar ascending), between the grid's contents.
        let (ab, bc) = ([0.030, 0.027, 0.024, 0.020, 0.015], [0.037, 0.034, 0.028, 0.024, 0.020]);
        let letter = |p: f64, k: usize| {
            if p < ab[k] {
                "A"
            } else if p < bc[k] {
                "B"
            } else {
                "C"
            }
        };
        let mut rows = Vec::new();
        for seed in 1..=3 {
            rows.push(run(seed, 0.0, 0, 0.0, "A", "A"));
            for (k, &ar) in ars.iter().enumerate() {
                for n in [10, 20, 30, 40, 50] {
                    for b2 in [20.0, 30.0, 40.0, 50.0] {
                        let p = n as f64 * 2.0 * std::f64::consts::PI * (b2 * 1e-6f64).powi(2) / 8e-6;
                        rows.push(run(seed, ar, n, b2, letter(p, 4 - k), letter(p, k)));
                    }
                }
            }
        }
        let md = claims_markdown(&rows, None);
        let verdicts = |reading: &str| {
            md.lines()
                .filter(|l| l.contains(&format!("| {reading} |")))
                .map(|l| l.trim_end_matches(" |").rsplit("| ").next().unwrap_or("").to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(verdicts("bands"), ["met"; 5], "{md}");
        assert_eq!(verdicts("rule"), ["met", "met", "not met", "not met", "not met"], "{md}");
        assert!(md.contains("1/3: A"), "{md}");
        // Region D reads N = 30, b2 = 30 um (p = 0.0212): A at Ar = 1, C at Ar = 0.2.
        let m = measures(&rows, Reading::Bands);
        assert_eq!(m.region_d.first(), Some(&(1.0, Some(BrittleFracture))));
        assert_eq!(m.region_d.last(), Some(&(0.2, Some(AxialSplitting))));
    }
}
