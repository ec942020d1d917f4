//! Sensitivity studies (`"kind": "sensitivity"`): how the failure mode moves with settings the
//! paper does not state. Each level changes one factor of a base strength study's scale; its
//! UCS runs are ordinary strength runs (cached, recorded, sharded), read by both mode
//! readings, scored against the paper's mode per setting, and the file's selection rule picks
//! the configuration the scale should use.

use crate::failure::{mode_row, ModeRow};
use crate::mode_shift::{mode_shift, ModeShift, SeedRun};
use crate::run_file::write_text;
use crate::spec::{Problems, StudyKind};
use crate::stats::mean_sd;
use crate::strength_run::{StrengthRun, StrengthStudy};
use crate::StudyOptions;
use dem_plot as plot;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A sensitivity study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityStudy {
    /// The study kind (`"kind"` in the file).
    #[serde(default, skip_serializing)]
    pub kind: Option<StudyKind>,
    /// Study name (the output folder).
    pub name: String,
    /// Figure title.
    pub title: String,
    /// The strength study file whose scales, pores, test and material the levels vary, beside
    /// this file (its material path is read relative to this file's folder too).
    pub base: String,
    /// Table 1's intact values the levels are held to.
    pub targets: IntactTargets,
    /// The pore settings every level runs, with the paper's mode at each.
    pub settings: Vec<ModeSetting>,
    /// The level all others are compared with (today's configuration).
    pub baseline: String,
    /// The levels, one factor changed each.
    pub levels: Vec<Level>,
    /// The rule that picks the configuration, fixed before the runs.
    pub selection: SelectionRule,
    /// Free notes (what the study is for, where its results are discussed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// Table 1's intact strength and modulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntactTargets {
    /// Compressive strength (MPa).
    pub ucs_mpa: f64,
    /// Young's modulus (GPa).
    pub e_gpa: f64,
}

/// One pore setting of a sensitivity study and the mode the paper gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSetting {
    /// Short name (`intact`, `ar0.5-n10`, ...), used by a level's `settings`.
    pub name: String,
    /// Aspect ratio, 0 for the intact specimen.
    pub aspect_ratio: f64,
    /// Table 4 pore count N (0: intact).
    pub count: usize,
    /// Semi-minor axis b2 (um) at Ar = 0.5 of equal content (eq 10); 0: intact.
    pub b2_um: f64,
    /// The paper's mode letter here: `A`, `B` or `C`.
    pub paper_mode: String,
    /// Where the paper says so (Table 5's range, Fig 7).
    pub source: String,
    /// Whether the setting belongs to the line along which p grows at Ar = 0.5 (Table 5),
    /// over which the Spearman correlation of p and the axial share is taken.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub table5: bool,
    /// Whether the setting is one of Fig 7's (equal p, the aspect ratio varies).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fig7: bool,
}

/// What a level is for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelRole {
    /// A level of a factor, a candidate for the configuration unless it misses Table 1.
    #[default]
    Sensitivity,
    /// A level reported beside the others but not a candidate (a resolution, say).
    Reported,
    /// A chosen level (or the baseline) rerun on seeds not used to choose.
    Confirmation,
}

/// One level: the base scale with one factor changed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// Name (file-name safe).
    pub name: String,
    /// The factor it varies.
    pub factor: String,
    /// The factor's value, as the table shows it.
    pub value: String,
    /// The physical reason for this level.
    pub reason: String,
    /// What the level is for; absent: a sensitivity level.
    #[serde(default)]
    pub role: LevelRole,
    /// Platen friction coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_friction: Option<f64>,
    /// Platen speed multiplier until the first break (1: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_factor: Option<f64>,
    /// Platen speed (m/s each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_speed: Option<f64>,
    /// Local damping coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local_damping: Option<f64>,
    /// Material (as a study's `material`, relative to this file's folder).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// Coarsening F (radii multiplied by F); `coarsening` or `resolution` in the file.
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "coarsening")]
    pub resolution: Option<f64>,
    /// Seeds, in place of the base scale's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Vec<u64>>,
    /// Only these settings (names); absent: all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<Vec<String>>,
}

/// Which reading the selection scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// The band reading (`docs/modes.md`).
    Bands,
    /// The macrocrack rule.
    Rule,
}

/// The selection rule: its words and the numbers the code applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SelectionRule {
    /// The rule in words, as fixed before the runs.
    pub rule: Vec<String>,
    /// The reading whose modal modes are scored.
    pub reading: Reading,
    /// A level replaces the baseline only if it scores at least this many settings more.
    pub margin: usize,
    /// Largest relative departure of the intact UCS or E from Table 1 for a candidate.
    pub candidate_tolerance: f64,
    /// Largest relative departure for the level that is chosen.
    pub choice_tolerance: f64,
}

impl SensitivityStudy {
    /// Checks the whole file; the error names the file and every bad field.
    pub fn validate(&self, file: &Path) -> Result<(), crate::StudyError> {
        let mut p = Problems::default();
        p.check(
            crate::spec::file_name_safe(&self.name),
            "name",
            format!("{:?}", self.name),
            "a file-name-safe name",
        );
        p.check(self.targets.ucs_mpa > 0.0, "targets.ucs_mpa", self.targets.ucs_mpa, "> 0 MPa");
        p.check(self.targets.e_gpa > 0.0, "targets.e_gpa", self.targets.e_gpa, "> 0 GPa");
        p.check(!self.settings.is_empty(), "settings", "[]", "at least one setting");
        let mut names = std::collections::BTreeSet::new();
        for (i, s) in self.settings.iter().enumerate() {
            let at = format!("settings[{i}]");
            p.check(names.insert(s.name.as_str()), &format!("{at}.name"), &s.name, "a name used once");
            p.check(
                matches!(s.paper_mode.as_str(), "A" | "B" | "C"),
                &format!("{at}.paper_mode"),
                format!("{:?}", s.paper_mode),
                "\"A\", \"B\" or \"C\"",
            );
            let intact = s.count == 0;
            p.check(
                intact == (s.aspect_ratio == 0.0) && intact == (s.b2_um == 0.0),
                &at,
                format!("aspect_ratio {}, count {}, b2_um {}", s.aspect_ratio, s.count, s.b2_um),
                "all three 0 (intact) or all three > 0",
            );
            p.check(
                s.aspect_ratio.is_finite() && (0.0..=1.0).contains(&s.aspect_ratio),
                &format!("{at}.aspect_ratio"),
                s.aspect_ratio,
                "in [0, 1]",
            );
            p.check(
                s.b2_um.is_finite() && s.b2_um >= 0.0 && s.b2_um.fract() == 0.0,
                &format!("{at}.b2_um"),
                s.b2_um,
                "a whole number of um >= 0 (the pore draws are keyed by it)",
            );
        }
        let mut levels = std::collections::BTreeSet::new();
        for (i, l) in self.levels.iter().enumerate() {
            let at = format!("levels[{i}]");
            p.check(
                crate::spec::file_name_safe(&l.name) && levels.insert(l.name.as_str()),
                &format!("{at}.name"),
                &l.name,
                "a file-name-safe name used once",
            );
            if let Some(v) = l.platen_friction {
                p.check(v.is_finite() && v >= 0.0, &format!("{at}.platen_friction"), v, ">= 0");
            }
            if let Some(v) = l.elastic_factor {
                p.check(v.is_finite() && v >= 1.0, &format!("{at}.elastic_factor"), v, ">= 1");
            }
            if let Some(v) = l.platen_speed {
                p.check(v.is_finite() && v > 0.0, &format!("{at}.platen_speed"), v, "> 0 m/s");
            }
            if let Some(v) = l.local_damping {
                p.check(
                    v.is_finite() && (0.0..1.0).contains(&v),
                    &format!("{at}.local_damping"),
                    v,
                    "in [0, 1)",
                );
            }
            if let Some(v) = l.resolution {
                p.check(v.is_finite() && v > 0.0, &format!("{at}.resolution"), v, "> 0");
            }
            if let Some(s) = &l.seeds {
                p.check(!s.is_empty(), &format!("{at}.seeds"), "[]", "at least one seed");
            }
            for n in l.settings.iter().flatten() {
                p.check(names.contains(n.as_str()), &format!("{at}.settings"), n, "names of `settings`");
            }
        }
        p.check(levels.contains(self.baseline.as_str()), "baseline", &self.baseline, "the name of a level");
        let r = &self.selection;
        p.check(
            (0.0..1.0).contains(&r.candidate_tolerance),
            "selection.candidate_tolerance",
            r.candidate_tolerance,
            "in [0, 1)",
        );
        p.check(
            (0.0..=r.candidate_tolerance).contains(&r.choice_tolerance),
            "selection.choice_tolerance",
            r.choice_tolerance,
            "in [0, candidate_tolerance]",
        );
        p.into_result(file)
    }

    /// The settings a level runs.
    pub fn settings_of<'a>(&'a self, level: &'a Level) -> Vec<&'a ModeSetting> {
        self.settings
            .iter()
            .filter(|s| level.settings.as_ref().is_none_or(|only| only.contains(&s.name)))
            .collect()
    }

    /// The base strength study, read from the file `base` beside `source`.
    pub fn base_study(&self, source: &Path) -> Result<StrengthStudy, crate::StudyError> {
        crate::strength_run::load_base(source, &self.base)
    }

    /// Reads and checks a sensitivity study file and its base.
    pub fn load(file: &Path) -> Result<SensitivityStudy, crate::StudyError> {
        let study: SensitivityStudy = crate::spec::parse(&crate::input::read_input(file)?, file)?;
        study.validate(file)?;
        study.base_study(file)?;
        Ok(study)
    }
}

/// The strength studies that compute a level's runs at `scale` of `base`: the pore settings
/// grouped so that each study's grid (aspect ratios x counts x one b2) holds only settings
/// of the level. Pore draws stay those of the base's aspect-ratio list, so the baseline's
/// runs are the base study's own.
pub fn level_studies(
    study: &SensitivityStudy,
    base: &StrengthStudy,
    scale: &str,
    level: &Level,
) -> Result<Vec<StrengthStudy>, crate::StudyError> {
    let base_scale = base.scales.get(scale).ok_or_else(|| {
        crate::StudyError::option(
            "scale",
            scale,
            format!("a scale of {}: {:?}", study.base, base.scales.keys()),
        )
    })?;
    // (b2 bits, counts) -> aspect ratios.
    let mut groups: BTreeMap<(u64, Vec<usize>), Vec<f64>> = BTreeMap::new();
    let mut by_ar_b2: BTreeMap<(u64, u64), Vec<usize>> = BTreeMap::new();
    for s in study.settings_of(level).into_iter().filter(|s| s.count > 0) {
        by_ar_b2.entry((s.aspect_ratio.to_bits(), s.b2_um.to_bits())).or_default().push(s.count);
    }
    for ((ar, b2), mut counts) in by_ar_b2 {
        counts.sort_unstable();
        groups.entry((b2, counts)).or_default().push(f64::from_bits(ar));
    }
    for (_, ars) in groups.iter() {
        if let Some(ar) = ars.iter().find(|a| !base.aspect_ratios.contains(a)) {
            return Err(crate::StudyError::Invalid {
                field: "settings[].aspect_ratio".into(),
                value: ar.to_string(),
                allowed: format!(
                    "one of {}'s aspect_ratios {:?} (the pore draws are keyed by them)",
                    study.base, base.aspect_ratios
                ),
            });
        }
    }
    let mut sc = base_scale.clone();
    if let Some(seeds) = &level.seeds {
        sc.seeds = seeds.clone();
    }
    if let Some(f) = level.resolution {
        sc.specimen.resolution = f;
    }
    if let Some(v) = level.platen_speed {
        sc.platen_speed = Some(v);
    }
    if let Some(m) = &level.material {
        sc.material = Some(m.clone());
    }
    sc.records = true;
    let mut test = base.test;
    if let Some(v) = level.platen_friction {
        test.platen_friction = Some(v);
    }
    if let Some(v) = level.elastic_factor {
        test.elastic_factor = Some(v);
    }
    if let Some(v) = level.local_damping {
        test.local_damping = Some(v);
    }
    let make = |ars: Vec<f64>, counts: Vec<usize>, b2: Vec<f64>| {
        let mut s = base.clone();
        s.name = format!("{}-{}", study.name, level.name);
        s.scales = BTreeMap::from([(scale.to_string(), PoreScaleWith { counts, b2_um: b2 }.apply(&sc))]);
        s.only_aspect_ratios = Some(ars);
        s.test = test;
        s.reference_scale = None;
        s
    };
    let out: Vec<StrengthStudy> = if groups.is_empty() {
        vec![make(Vec::new(), Vec::new(), Vec::new())]
    } else {
        groups.into_iter().map(|((b2, counts), ars)| make(ars, counts, vec![f64::from_bits(b2)])).collect()
    };
    Ok(out)
}

/// A scale's grid replaced.
struct PoreScaleWith {
    counts: Vec<usize>,
    b2_um: Vec<f64>,
}

impl PoreScaleWith {
    fn apply(self, sc: &crate::spec::PoreScale) -> crate::spec::PoreScale {
        crate::spec::PoreScale { counts: self.counts, b2_um: self.b2_um, ..sc.clone() }
    }
}

/// Mode letters counted: A, B, C and undetermined (`-`).
pub type ModeCounts = [usize; 4];

/// The slot of a mode letter in [`ModeCounts`]: A 0, B 1, C 2, anything else 3.
pub(crate) fn letter_index(letter: &str) -> usize {
    match letter {
        "A" => 0,
        "B" => 1,
        "C" => 2,
        _ => 3,
    }
}

const LETTERS: [&str; 4] = ["A", "B", "C", "-"];

/// The letter most runs have, if one has strictly more than every other.
pub fn modal(counts: &ModeCounts) -> Option<&'static str> {
    let max = *counts.iter().max()?;
    let at: Vec<usize> = (0..4).filter(|&i| counts[i] == max).collect();
    (max > 0 && at.len() == 1).then(|| LETTERS[at[0]])
}

/// One setting of one level.
#[derive(Debug, Clone, Serialize)]
pub struct SettingSummary {
    /// Setting name.
    pub name: String,
    /// The paper's mode.
    pub paper_mode: String,
    /// Nominal pore content p of its runs (eq 9; 0 intact).
    pub p: f64,
    /// Runs found.
    pub runs: usize,
    /// Macrocrack rule: runs per letter A, B, C, -.
    pub rule: ModeCounts,
    /// Band reading: runs per letter A, B, C, -.
    pub bands: ModeCounts,
    /// Modal letter of the rule.
    pub modal_rule: Option<String>,
    /// Modal letter of the band reading.
    pub modal_bands: Option<String>,
    /// Mean and s.d. of the UCS (MPa).
    pub ucs_mpa: (f64, f64),
    /// Mean of the band reading's axial fraction over the runs that have one.
    pub band_axial_fraction: Option<f64>,
    /// Mean of the rule's axial fraction V / (S + V).
    pub rule_axial_fraction: Option<f64>,
}

impl SettingSummary {
    /// Runs per letter A, B, C, - by `reading`.
    fn counts(&self, reading: Reading) -> ModeCounts {
        match reading {
            Reading::Bands => self.bands,
            Reading::Rule => self.rule,
        }
    }
}

/// One level's line of the table.
#[derive(Debug, Clone, Serialize)]
pub struct LevelSummary {
    /// Level name.
    pub name: String,
    /// Factor.
    pub factor: String,
    /// Value.
    pub value: String,
    /// Role.
    pub role: LevelRole,
    /// Runs the level has.
    pub runs_expected: usize,
    /// Runs found (computed or on record).
    pub runs_found: usize,
    /// Intact UCS mean and s.d. (MPa).
    pub intact_ucs_mpa: Option<(f64, f64)>,
    /// Intact E mean and s.d. (GPa).
    pub intact_e_gpa: Option<(f64, f64)>,
    /// Larger relative departure of the intact UCS and E means from Table 1.
    pub table1_departure: Option<f64>,
    /// Per setting.
    pub settings: Vec<SettingSummary>,
    /// Settings whose modal band-reading letter is the paper's.
    pub score_bands: usize,
    /// Settings whose modal rule letter is the paper's.
    pub score_rule: usize,
    /// Share of the band length (all bands of all runs) in shear bands.
    pub shear_length_share: Option<f64>,
    /// Spearman rho of p against the band axial fraction over the Table 5 settings' runs.
    pub spearman_bands: Option<f64>,
    /// Spearman rho of p against the rule's axial fraction over the same runs.
    pub spearman_rule: Option<f64>,
    /// Whether the band axial fraction's means rise as Ar falls over the Fig 7 settings.
    pub fig7_order_bands: Option<bool>,
    /// The same for the rule's axial fraction.
    pub fig7_order_rule: Option<bool>,
    /// Wall time of the level's runs, summed (hours); a run given one core (`--jobs` equal to
    /// the cores) spends that much CPU time.
    pub cpu_hours: f64,
    /// Records folder(s) of the level's runs.
    pub records: Vec<String>,
}

impl LevelSummary {
    fn score(&self, reading: Reading) -> usize {
        match reading {
            Reading::Bands => self.score_bands,
            Reading::Rule => self.score_rule,
        }
    }

    fn spearman(&self, reading: Reading) -> Option<f64> {
        match reading {
            Reading::Bands => self.spearman_bands,
            Reading::Rule => self.spearman_rule,
        }
    }

    fn complete(&self) -> bool {
        self.runs_found == self.runs_expected
    }

    /// At least the most settings this level can score once its missing runs are in: a
    /// setting counts if the paper's letter would be modal with every one of its missing runs
    /// read so. Each setting is taken to miss up to `runs_expected / settings` runs, its share
    /// of the level's runs; a level that also runs intact specimens outside its settings
    /// expects more than that per setting, which only loosens the bound.
    pub fn reachable_score(&self, reading: Reading) -> usize {
        let Some(per) = self.runs_expected.checked_div(self.settings.len()) else {
            return 0;
        };
        self.settings
            .iter()
            .filter(|s| {
                let mut counts = s.counts(reading);
                let paper = letter_index(&s.paper_mode);
                counts[paper] += per.saturating_sub(s.runs);
                modal(&counts) == Some(s.paper_mode.as_str())
            })
            .count()
    }
}

/// What the selection rule gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Selection {
    /// The level chosen, or `None` while runs are missing.
    pub chosen: Option<String>,
    /// Why, in words.
    pub reason: String,
    /// Candidates by rank: name, score, rho.
    pub ranking: Vec<(String, usize, Option<f64>)>,
}

/// Applies the selection rule to the levels' summaries (`settings` is the number of
/// settings of the study; only levels that ran them all are candidates). `unread` names the
/// sensitivity levels of the study that have no summary (not asked for): they leave the
/// choice open as levels with runs missing do.
pub fn select(
    levels: &[LevelSummary],
    unread: &[&str],
    baseline: &str,
    settings: usize,
    rule: &SelectionRule,
) -> Selection {
    let none = |reason: String| Selection { chosen: None, reason, ranking: Vec::new() };
    let Some(base) = levels.iter().find(|l| l.name == baseline) else {
        return none(format!("the baseline '{baseline}' has no summary"));
    };
    if !base.complete() {
        return none(format!(
            "the baseline misses {} of {} runs",
            base.runs_expected - base.runs_found,
            base.runs_expected
        ));
    }
    let b = base.score(rule.reading);
    // A level with runs missing holds the choice open only while its missing runs could still
    // lift it to the margin: below that it cannot be chosen, and whatever it scores it ranks
    // under every level that can (the ranking sorts by score first).
    let (pending, settled): (Vec<&LevelSummary>, Vec<&LevelSummary>) = levels
        .iter()
        .filter(|l| l.role == LevelRole::Sensitivity && !l.complete())
        .partition(|l| l.reachable_score(rule.reading) >= b + rule.margin);
    let pending: Vec<&str> = pending.iter().map(|l| l.name.as_str()).chain(unread.iter().copied()).collect();
    let settled = match settled.as_slice() {
        [] => String::new(),
        some => format!(
            "; levels with runs missing can reach at most: {}",
            some.iter()
                .map(|l| format!("{} {} of {settings}", l.name, l.reachable_score(rule.reading)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut candidates: Vec<&LevelSummary> = levels
        .iter()
        .filter(|l| l.role == LevelRole::Sensitivity && l.name != baseline && l.complete())
        .filter(|l| l.settings.len() == settings)
        .filter(|l| l.table1_departure.is_some_and(|d| d <= rule.candidate_tolerance))
        .collect();
    let key = |l: &LevelSummary| {
        (l.score(rule.reading), l.spearman(rule.reading).unwrap_or(-2.0), -l.table1_departure.unwrap_or(1.0))
    };
    candidates.sort_by(|a, b| key(b).partial_cmp(&key(a)).unwrap_or(std::cmp::Ordering::Equal));
    let ranking = candidates
        .iter()
        .map(|l| (l.name.clone(), l.score(rule.reading), l.spearman(rule.reading)))
        .collect();
    if b == settings {
        return Selection {
            chosen: Some(baseline.into()),
            reason: format!("the baseline reproduces all {settings} settings"),
            ranking,
        };
    }
    if !pending.is_empty() {
        return Selection {
            chosen: None,
            reason: format!("levels with runs missing or not read: {}", pending.join(", ")),
            ranking,
        };
    }
    let best = candidates.iter().find(|l| l.table1_departure.is_some_and(|d| d <= rule.choice_tolerance));
    match best {
        Some(l) if l.score(rule.reading) >= b + rule.margin => Selection {
            chosen: Some(l.name.clone()),
            reason: format!(
                "{} scores {} of {settings} settings against the baseline's {b} (margin {}), intact within {:.0} % of Table 1",
                l.name,
                l.score(rule.reading),
                rule.margin,
                rule.choice_tolerance * 100.0
            ),
            ranking,
        },
        _ => Selection {
            chosen: Some(baseline.into()),
            reason: format!(
                "no candidate within {:.0} % of Table 1 scores {} or more (the baseline scores {b} of {settings}){settled}",
                rule.choice_tolerance * 100.0,
                b + rule.margin
            ),
            ranking,
        },
    }
}

/// The b2 (um) of a run's setting (eq 10 backwards), 0 for the intact specimen.
fn b2_of(r: &StrengthRun) -> f64 {
    match r.key.count {
        0 => 0.0,
        _ => r.key.semi_minor * 1e6 * (0.5 / r.key.aspect_ratio).sqrt(),
    }
}

fn matches(s: &ModeSetting, r: &StrengthRun) -> bool {
    match s.count {
        0 => r.key.count == 0,
        _ => {
            r.key.count > 0
                && r.key.paper_count == s.count
                && r.key.aspect_ratio == s.aspect_ratio
                && (b2_of(r) - s.b2_um).abs() < 0.05
        }
    }
}

fn mean_of(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// A level's summary from its runs (each read by both readings).
pub fn summarise_level(
    study: &SensitivityStudy,
    level: &Level,
    runs: &[(StrengthRun, ModeRow, Option<f64>, Option<f64>)],
    runs_expected: usize,
    records: Vec<String>,
) -> LevelSummary {
    let mut settings = Vec::new();
    let (mut score_bands, mut score_rule) = (0, 0);
    for s in study.settings_of(level) {
        let mine: Vec<&(StrengthRun, ModeRow, Option<f64>, Option<f64>)> =
            runs.iter().filter(|x| matches(s, &x.0)).collect();
        let mut rule = [0; 4];
        let mut bands = [0; 4];
        for (_, row, _, _) in &mine {
            rule[letter_index(&row.mode)] += 1;
            bands[letter_index(row.band_mode.as_deref().unwrap_or("-"))] += 1;
        }
        let (modal_rule, modal_bands) = (modal(&rule), modal(&bands));
        score_rule += usize::from(modal_rule == Some(s.paper_mode.as_str()));
        score_bands += usize::from(modal_bands == Some(s.paper_mode.as_str()));
        let ucs: Vec<f64> = mine.iter().map(|x| x.0.ucs / 1e6).collect();
        let fb: Vec<f64> = mine.iter().filter_map(|x| x.1.band_axial_fraction).collect();
        let fr: Vec<f64> = mine.iter().filter_map(|x| x.1.axial_fraction).collect();
        settings.push(SettingSummary {
            name: s.name.clone(),
            paper_mode: s.paper_mode.clone(),
            p: mine.first().map_or(0.0, |x| x.0.key.p + 0.0),
            runs: mine.len(),
            rule,
            bands,
            modal_rule: modal_rule.map(String::from),
            modal_bands: modal_bands.map(String::from),
            ucs_mpa: mean_sd(&ucs),
            band_axial_fraction: mean_of(&fb),
            rule_axial_fraction: mean_of(&fr),
        });
    }
    let intact: Vec<&StrengthRun> = runs.iter().map(|x| &x.0).filter(|r| r.key.count == 0).collect();
    let ucs: Vec<f64> = intact.iter().map(|r| r.ucs / 1e6).collect();
    let e: Vec<f64> = intact.iter().filter_map(|r| r.youngs_modulus).map(|e| e / 1e9).collect();
    let intact_ucs_mpa = (!ucs.is_empty()).then(|| mean_sd(&ucs));
    let intact_e_gpa = (!e.is_empty()).then(|| mean_sd(&e));
    let table1_departure = match (intact_ucs_mpa, intact_e_gpa) {
        (Some(u), Some(e)) => {
            Some((u.0 / study.targets.ucs_mpa - 1.0).abs().max((e.0 / study.targets.e_gpa - 1.0).abs()))
        }
        _ => None,
    };
    let (shear, all): (f64, f64) =
        runs.iter().fold((0.0, 0.0), |acc, x| (acc.0 + x.2.unwrap_or(0.0), acc.1 + x.3.unwrap_or(0.0)));
    let table5: Vec<&(StrengthRun, ModeRow, Option<f64>, Option<f64>)> = runs
        .iter()
        .filter(|x| study.settings_of(level).iter().any(|s| s.table5 && matches(s, &x.0)))
        .collect();
    let rho = |f: &dyn Fn(&ModeRow) -> Option<f64>| {
        let pts: Vec<(f64, f64)> =
            table5.iter().filter_map(|x| f(&x.1).map(|v| (x.0.key.p + 0.0, v))).collect();
        let (p, v): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        crate::trends::spearman(&p, &v)
    };
    let fig7_order = |f: &dyn Fn(&SettingSummary) -> Option<f64>| {
        let mut pts: Vec<(f64, f64)> = study
            .settings_of(level)
            .iter()
            .zip(&settings)
            .filter(|(s, _)| s.fig7)
            .map(|(s, sum)| f(sum).map(|v| (s.aspect_ratio, v)))
            .collect::<Option<Vec<_>>>()?;
        if pts.len() < 2 {
            return None;
        }
        pts.sort_by(|a, b| b.0.total_cmp(&a.0));
        Some(pts.windows(2).all(|w| w[1].1 > w[0].1))
    };
    LevelSummary {
        name: level.name.clone(),
        factor: level.factor.clone(),
        value: level.value.clone(),
        role: level.role,
        runs_expected,
        runs_found: runs.len(),
        intact_ucs_mpa,
        intact_e_gpa,
        table1_departure,
        score_bands,
        score_rule,
        shear_length_share: (all > 0.0).then(|| shear / all),
        spearman_bands: rho(&|r| r.band_axial_fraction),
        spearman_rule: rho(&|r| r.axial_fraction),
        fig7_order_bands: fig7_order(&|s| s.band_axial_fraction),
        fig7_order_rule: fig7_order(&|s| s.rule_axial_fraction),
        settings,
        cpu_hours: runs.iter().map(|x| x.0.seconds).sum::<f64>() / 3600.0 + 0.0, // not -0.0 when empty
        records,
    }
}

/// Runs (or reads) every level chosen by `opts.levels` and writes the table, the figures and
/// the selection into `dir`.
pub fn run(
    study: &SensitivityStudy,
    opts: &StudyOptions,
    source: &Path,
    out: &Path,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let base = study.base_study(source)?;
    if let Some(names) = &opts.levels {
        if let Some(bad) = names.iter().find(|n| !study.levels.iter().any(|l| &l.name == *n)) {
            let known: Vec<&str> = study.levels.iter().map(|l| l.name.as_str()).collect();
            return Err(crate::StudyError::option(
                "levels",
                bad,
                format!("names of levels: {}", known.join(", ")),
            ));
        }
    }
    let chosen: Vec<&Level> =
        study.levels.iter().filter(|l| opts.levels.as_ref().is_none_or(|n| n.contains(&l.name))).collect();
    let mut summaries = Vec::new();
    let mut seed_runs = BTreeMap::new();
    let mut failed = Vec::new();
    for level in chosen {
        opts.observer.note(format!("== level {} ({} = {})", level.name, level.factor, level.value));
        let mut runs: BTreeMap<String, StrengthRun> = BTreeMap::new();
        let mut expected = std::collections::BTreeSet::new();
        let mut folders = Vec::new();
        for s in level_studies(study, &base, &opts.scale, level)? {
            let mut sc = s.scales[&opts.scale].clone();
            if let Some(k) = opts.seeds {
                sc.seeds.truncate(k);
            }
            let seeds = sc.seeds.clone();
            let mut s = s;
            s.scales.insert(opts.scale.clone(), sc.clone());
            let lopts = StudyOptions { seeds: None, ..opts.clone() };
            let c = crate::strength::collect(&s, &lopts, source, out)?;
            folders.push(c.records_dir.clone());
            for seed in &seeds {
                expected.insert(format!("s{seed}-intact"));
                for ar in s.only_aspect_ratios.iter().flatten() {
                    for n in &sc.counts {
                        for b in &sc.b2_um {
                            expected.insert(format!("s{seed}-ar{ar}-n{n}-b{b}"));
                        }
                    }
                }
            }
            failed.extend(c.failed.iter().map(|f| format!("{}: {f}", level.name)));
            for r in c.runs {
                runs.insert(r.key.id(), r);
            }
        }
        folders.sort();
        folders.dedup();
        // Both readings of every run, on `opts.jobs` threads: each run's reading depends on
        // that run alone, and the results keep the runs' order.
        let read_one = |r: StrengthRun| -> Result<_, crate::StudyError> {
            let row = mode_row(&r)?;
            let bands = r.kept_microcracks().map(|_| r.band_reading()).transpose()?;
            let shear = bands.as_ref().map(|b| b.shear_length);
            let all = bands.as_ref().map(|b| b.bands.iter().map(|x| x.length).sum::<f64>());
            Ok((r, row, shear, all))
        };
        let runs: Vec<StrengthRun> = runs.into_values().collect();
        let read = match rayon::ThreadPoolBuilder::new().num_threads(opts.jobs.max(1)).build() {
            Ok(pool) => pool.install(|| runs.into_par_iter().map(read_one).collect::<Result<Vec<_>, _>>())?,
            Err(_) => runs.into_iter().map(read_one).collect::<Result<Vec<_>, _>>()?,
        };
        seed_runs.insert(level.name.clone(), level_runs(study, level, &read));
        summaries.push(summarise_level(
            study,
            level,
            &read,
            expected.len(),
            folders.into_iter().flatten().collect(),
        ));
    }
    if !opts.summarises() {
        return crate::runner::shard_outcome(&failed, summaries.iter().map(|s| s.runs_expected).sum());
    }
    let unread: Vec<&str> = study
        .levels
        .iter()
        .filter(|l| l.role == LevelRole::Sensitivity && !summaries.iter().any(|s| s.name == l.name))
        .map(|l| l.name.as_str())
        .collect();
    let selection = select(&summaries, &unread, &study.baseline, study.settings.len(), &study.selection);
    write_outputs(study, &summaries, &seed_runs, &selection, dir)?;
    opts.observer.note(format!(
        "selection: {} ({})",
        selection.chosen.as_deref().unwrap_or("undecided"),
        selection.reason
    ));
    if failed.is_empty() || opts.merge {
        Ok(())
    } else {
        Err(format!("{} runs failed: {failed:?}", failed.len()).into())
    }
}

fn fmt_counts(c: &ModeCounts) -> String {
    match c[3] {
        0 => format!("{}/{}/{}", c[0], c[1], c[2]),
        u => format!("{}/{}/{} ({u})", c[0], c[1], c[2]),
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:+.digits$}"))
}

fn yes_no(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "yes",
        Some(false) => "no",
        None => "-",
    }
}

/// A level's runs per setting as the shift test needs them: setting name, then each run's
/// seed and mode index by the band reading and by the rule.
pub type LevelRuns = Vec<(String, Vec<SeedRun>, Vec<SeedRun>)>;

/// Each level's shift from the baseline's mode by each reading (band reading, rule), over
/// the settings both have ([`crate::mode_shift`]: paired when the level has the baseline's
/// seeds, whole seeds exchanged when it has other seeds); `None` for the baseline itself,
/// without shared settings or for partly shared seeds.
pub fn shifts_from_baseline(
    study: &SensitivityStudy,
    runs: &BTreeMap<String, LevelRuns>,
) -> BTreeMap<String, (Option<ModeShift>, Option<ModeShift>)> {
    let base = runs.get(&study.baseline);
    runs.iter()
        .map(|(name, mine)| {
            let of = |reading: Reading| {
                let base = base.filter(|_| *name != study.baseline)?;
                let pick = |x: &(String, Vec<SeedRun>, Vec<SeedRun>)| match reading {
                    Reading::Bands => x.1.clone(),
                    Reading::Rule => x.2.clone(),
                };
                let pairs: Vec<_> = mine
                    .iter()
                    .filter_map(|x| base.iter().find(|y| y.0 == x.0).map(|y| (pick(x), pick(y))))
                    .collect();
                mode_shift(&pairs)
            };
            (name.clone(), (of(Reading::Bands), of(Reading::Rule)))
        })
        .collect()
}

/// The runs of `level` per setting of the study, for [`shifts_from_baseline`].
fn level_runs(
    study: &SensitivityStudy,
    level: &Level,
    read: &[(StrengthRun, ModeRow, Option<f64>, Option<f64>)],
) -> LevelRuns {
    let index = |letter: &str| match letter_index(letter) {
        k @ 0..=2 => Some(k as u8),
        _ => None,
    };
    study
        .settings_of(level)
        .iter()
        .map(|s| {
            let mine: Vec<_> = read.iter().filter(|x| matches(s, &x.0)).collect();
            (
                s.name.clone(),
                mine.iter().map(|x| (x.0.key.seed, index(x.1.band_mode.as_deref().unwrap_or("-")))).collect(),
                mine.iter().map(|x| (x.0.key.seed, index(&x.1.mode))).collect(),
            )
        })
        .collect()
}

/// The table in Markdown: one row per level, the settings' band-reading and rule counts;
/// under it the runs and CPU hours of all levels together. The shift column shows `-`: see
/// [`markdown_with_shifts`].
pub fn markdown(study: &SensitivityStudy, levels: &[LevelSummary]) -> String {
    markdown_with_shifts(study, levels, &BTreeMap::new())
}

/// [`markdown`] with each level's shift from the baseline (from [`shifts_from_baseline`]).
pub fn markdown_with_shifts(
    study: &SensitivityStudy,
    levels: &[LevelSummary],
    shifts: &BTreeMap<String, (Option<ModeShift>, Option<ModeShift>)>,
) -> String {
    let mut s = String::from("| level | runs | intact UCS (MPa) | intact E (GPa) |");
    for set in &study.settings {
        s += &format!(" {} ({}) |", set.name, set.paper_mode);
    }
    s += &format!(
        " score bands / rule | shift from {} bands / rule (p) | shear length | rho bands / rule | Fig 7 order bands / rule | CPU h |\n|---|---|---|---|",
        study.baseline
    );
    s += &"---|".repeat(study.settings.len());
    s += "---|---|---|---|---|---|\n";
    for l in levels {
        let ms = |v: Option<(f64, f64)>| v.map_or("-".into(), |(m, sd)| format!("{m:.0} +- {sd:.0}"));
        s += &format!(
            "| {} ({} {}) | {}/{} | {} | {} |",
            l.name,
            l.factor,
            l.value,
            l.runs_found,
            l.runs_expected,
            ms(l.intact_ucs_mpa),
            ms(l.intact_e_gpa)
        );
        for set in &study.settings {
            match l.settings.iter().find(|x| x.name == set.name) {
                Some(x) => s += &format!(" {} ; {} |", fmt_counts(&x.bands), fmt_counts(&x.rule)),
                None => s += " |",
            }
        }
        let shift = |r: Reading| {
            let m = shifts.get(&l.name).and_then(|x| if r == Reading::Bands { x.0 } else { x.1 });
            m.map_or("-".into(), |m| format!("{:.2} ({:.3})", m.shift, m.p_value))
        };
        s += &format!(
            " {} / {} of {} | {} / {} | {} | {} / {} | {} / {} | {:.1} |\n",
            l.score_bands,
            l.score_rule,
            l.settings.len(),
            shift(Reading::Bands),
            shift(Reading::Rule),
            l.shear_length_share.map_or("-".into(), |v| format!("{v:.2}")),
            opt(l.spearman_bands, 2),
            opt(l.spearman_rule, 2),
            yes_no(l.fig7_order_bands),
            yes_no(l.fig7_order_rule),
            l.cpu_hours
        );
    }
    let runs: usize = levels.iter().map(|l| l.runs_found).sum();
    let expected: usize = levels.iter().map(|l| l.runs_expected).sum();
    let cpu: f64 = levels.iter().map(|l| l.cpu_hours).sum();
    s += &format!(
        "\nAll levels: {runs} of {expected} runs, {cpu:.1} CPU hours (the runs' own wall times, each on one core).\n"
    );
    s
}

/// A text field of a CSV line, quoted (RFC 4180) when it holds a comma, a quote or a line
/// break: level values such as "2 (trial, not re-fitted)" do.
fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn write_outputs(
    study: &SensitivityStudy,
    levels: &[LevelSummary],
    runs: &BTreeMap<String, LevelRuns>,
    selection: &Selection,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let shifts = shifts_from_baseline(study, runs);
    let mut csv = String::from("level,factor,value,role,setting,paper_mode,p,runs,bands_A,bands_B,bands_C,bands_none,rule_A,rule_B,rule_C,rule_none,modal_bands,modal_rule,ucs_MPa,ucs_sd_MPa,band_axial_fraction,rule_axial_fraction\n");
    for l in levels {
        for s in &l.settings {
            csv += &format!(
                "{},{},{},{:?},{},{},{:.5},{},{},{},{},{},{},{},{},{},{},{},{:.1},{:.1},{},{}\n",
                csv_text(&l.name),
                csv_text(&l.factor),
                csv_text(&l.value),
                l.role,
                csv_text(&s.name),
                s.paper_mode,
                s.p,
                s.runs,
                s.bands[0],
                s.bands[1],
                s.bands[2],
                s.bands[3],
                s.rule[0],
                s.rule[1],
                s.rule[2],
                s.rule[3],
                s.modal_bands.as_deref().unwrap_or(""),
                s.modal_rule.as_deref().unwrap_or(""),
                s.ucs_mpa.0,
                s.ucs_mpa.1,
                s.band_axial_fraction.map_or(String::new(), |v| format!("{v:.3}")),
                s.rule_axial_fraction.map_or(String::new(), |v| format!("{v:.3}")),
            );
        }
    }
    write_text(&dir.join("settings.csv"), &csv)?;
    write_text(&dir.join("table.md"), &markdown_with_shifts(study, levels, &shifts))?;
    let shift_json: BTreeMap<&str, serde_json::Value> =
        shifts.iter().map(|(k, v)| (k.as_str(), serde_json::json!({ "bands": v.0, "rule": v.1 }))).collect();
    let summary = serde_json::json!({ "study": study.name, "levels": levels, "selection": selection,
        "selection_rule": study.selection, "shift_from_baseline": shift_json });
    write_text(
        &dir.join("summary.json"),
        &serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?,
    )?;
    for (reading, tag) in [(Reading::Bands, "bands"), (Reading::Rule, "rule")] {
        plot::write_render(&mode_grid(study, levels, reading), &dir.join(format!("{}-{tag}", study.name)))?;
    }
    Ok(())
}

/// Every level with runs against the settings: per cell the runs per letter of `reading`,
/// framed where the commonest letter is the paper's (the cells its score counts).
fn mode_grid(study: &SensitivityStudy, levels: &[LevelSummary], reading: Reading) -> plot::ModeGrid {
    let shown: Vec<&LevelSummary> = levels.iter().filter(|l| l.runs_found > 0).collect();
    let mut cells = Vec::new();
    for l in &shown {
        for set in &study.settings {
            cells.push(l.settings.iter().find(|x| x.name == set.name).map(|x| {
                let counts = x.counts(reading);
                plot::ModeCell { counts, framed: modal(&counts) == Some(x.paper_mode.as_str()) }
            }));
        }
    }
    let name = match reading {
        Reading::Bands => "band reading",
        Reading::Rule => "macrocrack rule",
    };
    plot::ModeGrid {
        title: format!("{}: runs per mode, {name}", study.title),
        rows: shown
            .iter()
            .map(|l| format!("{}: {} of {} ({}/{} runs)", l.name, l.score(reading), l.settings.len(), l.runs_found, l.runs_expected))
            .collect(),
        columns: study.settings.iter().map(|s| format!("{}\npaper {}", s.name, s.paper_mode)).collect(),
        cells,
        footer: format!(
            "Rows: the levels of {}.json with their score (settings framed) and runs; a row's seeds are its level's.",
            study.name
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A level of 7 settings of 5 runs each whose first `score` settings read the paper's A
    /// in all their runs and the others B; the missing runs (35 - `found`) are the last
    /// settings'.
    fn level(name: &str, score: usize, rho: f64, dep: f64, found: usize) -> LevelSummary {
        let mut missing = 35 - found;
        let mut runs = [5; 7];
        for r in runs.iter_mut().rev() {
            let take = missing.min(5);
            *r -= take;
            missing -= take;
        }
        LevelSummary {
            name: name.into(),
            factor: "f".into(),
            value: "v".into(),
            role: LevelRole::Sensitivity,
            runs_expected: 35,
            runs_found: found,
            intact_ucs_mpa: None,
            intact_e_gpa: None,
            table1_departure: Some(dep),
            settings: (0..7)
                .map(|i| SettingSummary {
                    name: format!("s{i}"),
                    paper_mode: "A".into(),
                    p: 0.0,
                    runs: runs[i],
                    rule: [0; 4],
                    bands: if i < score { [runs[i], 0, 0, 0] } else { [0, runs[i], 0, 0] },
                    modal_rule: None,
                    modal_bands: None,
                    ucs_mpa: (0.0, 0.0),
                    band_axial_fraction: None,
                    rule_axial_fraction: None,
                })
                .collect(),
            score_bands: score,
            score_rule: 0,
            shear_length_share: None,
            spearman_bands: Some(rho),
            spearman_rule: None,
            fig7_order_bands: None,
            fig7_order_rule: None,
            cpu_hours: 0.0,
            records: Vec::new(),
        }
    }

    fn rule() -> SelectionRule {
        SelectionRule {
            rule: Vec::new(),
            reading: Reading::Bands,
            margin: 2,
            candidate_tolerance: 0.10,
            choice_tolerance: 0.05,
        }
    }

    #[test]
    fn csv_text_quotes_fields_with_commas_and_doubles_their_quotes() {
        assert_eq!(csv_text("friction-0.7"), "friction-0.7");
        assert_eq!(csv_text("2 (trial, not re-fitted)"), "\"2 (trial, not re-fitted)\"");
        assert_eq!(csv_text("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn the_modal_letter_needs_a_strict_majority_over_each_other_letter() {
        assert_eq!(modal(&[3, 1, 1, 0]), Some("A"));
        assert_eq!(modal(&[2, 2, 1, 0]), None);
        assert_eq!(modal(&[0, 0, 0, 0]), None);
        assert_eq!(modal(&[1, 0, 0, 4]), Some("-"));
    }

    #[test]
    fn a_level_replaces_the_baseline_only_by_the_margin_and_within_table1() {
        let base = level("today", 3, 0.1, 0.01, 35);
        // One setting better: not enough.
        let s = select(&[base.clone(), level("x", 4, 0.5, 0.01, 35)], &[], "today", 7, &rule());
        assert_eq!(s.chosen.as_deref(), Some("today"), "{}", s.reason);
        // Two better and within 5 %: chosen.
        let s = select(&[base.clone(), level("x", 5, 0.5, 0.04, 35)], &[], "today", 7, &rule());
        assert_eq!(s.chosen.as_deref(), Some("x"), "{}", s.reason);
        // Two better but 7 % off Table 1: a candidate, not chosen.
        let s = select(&[base.clone(), level("x", 5, 0.5, 0.07, 35)], &[], "today", 7, &rule());
        assert_eq!(s.chosen.as_deref(), Some("today"), "{}", s.reason);
        assert_eq!(s.ranking.len(), 1);
        // 12 % off: not even a candidate.
        let s = select(&[base.clone(), level("x", 7, 0.5, 0.12, 35)], &[], "today", 7, &rule());
        assert!(s.ranking.is_empty());
        // Equal scores: the higher rho wins.
        let s = select(
            &[base.clone(), level("x", 6, 0.2, 0.01, 35), level("y", 6, 0.6, 0.01, 35)],
            &[],
            "today",
            7,
            &rule(),
        );
        assert_eq!(s.chosen.as_deref(), Some("y"), "{}", s.reason);
        // A level with runs missing, or one not read, leaves the choice open.
        let s = select(&[base.clone(), level("x", 6, 0.2, 0.01, 20)], &[], "today", 7, &rule());
        assert_eq!(s.chosen, None, "{}", s.reason);
        let s = select(&[base.clone(), level("x", 3, 0.2, 0.01, 35)], &["y"], "today", 7, &rule());
        assert_eq!(s.chosen, None, "{}", s.reason);
        // A level with runs missing that can no longer reach the margin does not hold the
        // choice: 4 settings right and 2 wrong in full, the last one's 5 runs missing, can
        // reach 5 of 7, one short of the baseline's 4 + 2.
        let base4 = level("today", 4, 0.1, 0.01, 35);
        let x = level("x", 4, 0.2, 0.01, 30);
        assert_eq!(x.reachable_score(Reading::Bands), 5);
        let s = select(&[base4.clone(), x], &[], "today", 7, &rule());
        assert_eq!(s.chosen.as_deref(), Some("today"), "{}", s.reason);
        assert!(s.reason.ends_with("can reach at most: x 5 of 7"), "{}", s.reason);
        // One more right setting and it could still reach 6: the choice stays open.
        let x = level("x", 5, 0.2, 0.01, 30);
        assert_eq!(x.reachable_score(Reading::Bands), 6);
        let s = select(&[base4.clone(), x], &[], "today", 7, &rule());
        assert_eq!(s.chosen, None, "{}", s.reason);
        // A setting with two of its five runs missing: read A, B, B so far it can still
        // become A (3 against 2); read B, B, B it cannot (2 against 3).
        let mut y = level("y", 7, 0.2, 0.01, 33);
        y.settings[6].bands = [1, 2, 0, 0];
        y.settings[6].runs = 3;
        assert_eq!(y.reachable_score(Reading::Bands), 7);
        y.settings[6].bands = [0, 3, 0, 0];
        assert_eq!(y.reachable_score(Reading::Bands), 6);
        // One run missing after A 1, B 2, C 1: at best A 2, B 2, a tie, which does not count.
        y.settings[6].bands = [1, 2, 1, 0];
        y.settings[6].runs = 4;
        assert_eq!(y.reachable_score(Reading::Bands), 6);
        // A baseline that reproduces everything stays, whatever else is pending.
        let s = select(
            &[level("today", 7, 0.1, 0.01, 35), level("x", 6, 0.2, 0.01, 20)],
            &[],
            "today",
            7,
            &rule(),
        );
        assert_eq!(s.chosen.as_deref(), Some("today"));
    }

    #[test]
    fn the_shipped_file_groups_its_settings_into_few_studies_with_the_base_draws() {
        let file = crate::project_root().join("studies/modes-sensitivity.json");
        let study = SensitivityStudy::load(&file).unwrap();
        let base = study.base_study(&file).unwrap();
        let today = study.levels.iter().find(|l| l.name == study.baseline).unwrap();
        let groups = level_studies(&study, &base, "full", today).unwrap();
        assert!(groups.len() <= 2, "{} groups", groups.len());
        // The baseline's studies are the base study's runs: same test, same scale but the grid.
        for g in &groups {
            assert_eq!(g.test, base.test);
            assert_eq!(g.aspect_ratios, base.aspect_ratios);
            let (a, b) = (&g.scales["full"], &base.scales["full"]);
            assert_eq!((a.specimen, &a.material, &a.seeds), (b.specimen, &b.material, &b.seeds));
        }
        // A level changes its factor only.
        let friction = study.levels.iter().find(|l| l.platen_friction.is_some()).unwrap();
        let g = level_studies(&study, &base, "full", friction).unwrap();
        assert_eq!(g[0].test.platen_friction, friction.platen_friction);
        assert_eq!(g[0].test.platen_speed, base.test.platen_speed);
        // An unknown level name is refused, naming the option and the levels.
        let opts = StudyOptions {
            levels: Some(vec!["nope".into()]),
            merge: true,
            ..StudyOptions::local("full", None, 1)
        };
        let e = run(&study, &opts, &file, &std::env::temp_dir(), &std::env::temp_dir().join("sens-test"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("levels") && e.contains(&study.baseline), "{e}");
    }

    #[test]
    fn the_committed_records_redraw_the_levels_without_computing_a_run() {
        let file = crate::project_root().join("studies/modes-sensitivity.json");
        let study = SensitivityStudy::load(&file).unwrap();
        let out = std::env::temp_dir().join(format!("dem-study-sens-{}", std::process::id()));
        let opts = StudyOptions {
            levels: Some(vec!["today".into(), "cohesion-2-trial".into()]),
            merge: true,
            ..StudyOptions::local("full", None, 2)
        };
        run(&study, &opts, &file, &out, &out.join("modes-sensitivity")).unwrap();
        let text = std::fs::read_to_string(out.join("modes-sensitivity/summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let levels = v["levels"].as_array().unwrap();
        assert_eq!(
            (levels[0]["runs_found"].as_u64(), levels[0]["runs_expected"].as_u64()),
            (Some(35), Some(35))
        );
        assert_eq!(levels[1]["runs_found"].as_u64(), Some(5));
        // Today's intact runs are fig11's: 1998 MPa, as docs/validation.md gives it.
        let ucs = levels[0]["intact_ucs_mpa"][0].as_f64().unwrap();
        assert!((ucs - 1998.0).abs() < 1.0, "{ucs}");
        // With levels left out the choice stays open.
        assert!(v["selection"]["chosen"].is_null(), "{}", v["selection"]);
        assert!(out.join("modes-sensitivity/table.md").is_file());
        let _ = std::fs::remove_dir_all(&out);
    }
}
