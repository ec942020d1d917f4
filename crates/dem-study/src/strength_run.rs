//! What a strength study is and what each of its runs keeps: the study file ([`StrengthStudy`]
//! with its [`UcsTest`] settings), one UCS run ([`StrengthRun`]) and the compact form a
//! committed record holds. The driver is [`crate::strength`], the failure modes
//! [`crate::failure`].

use crate::crack_list::CrackList;
use crate::material;
use crate::pores::PoreRunKey;
use crate::spec::{validate_aspect_ratios, validate_scales, PorePolicy, PoreScale, Problems};
use crate::StudyOptions;
use dem_core::Rect;
use dem_tests::displacement::PeakAndEnd;
use dem_tests::loading::AdaptiveLoading;
use dem_tests::modes::{
    analyse_microcracks, failure_increment, read_bands, BandConfig, BandReading, FailureAnalysis, Microcrack,
    ModeConfig,
};
use dem_tests::ucs::UcsConfig;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// UCS settings of a strength study.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UcsTest {
    /// Platen speed (m/s each).
    pub platen_speed: f64,
    /// Ramp-up steps.
    pub ramp_steps: u64,
    /// Steps between samples.
    pub sample_every: u64,
    /// Platen speed multiplier until the first bond break (`dem_tests::loading`); absent:
    /// that of `AdaptiveLoading::RECOMMENDED_POROUS` (x4), validated on pore specimens.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_factor: Option<f64>,
    /// Friction coefficient of the platens; absent: frictionless (`UcsConfig::default`).
    /// The paper does not give it; `docs/validation.md` shows what it does to the failure
    /// mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_friction: Option<f64>,
    /// Share of the initial bonds that may break at the elastic speed before the slowdown
    /// (`AdaptiveLoading::damage_allowance`); absent: 0, slow down at the first break. It
    /// saves steps but moves the crack-initiation stress of single runs (`docs/validation.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damage_allowance: Option<f64>,
    /// Local (Cundall) damping coefficient; absent: PFC's quasi-static 0.7
    /// (`DampingParams::QUASI_STATIC`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local_damping: Option<f64>,
    /// Confining stress sigma_3 on the sides (Pa, compression positive), held by servo walls
    /// ([`UcsConfig::confined_at`]): a confined (biaxial) compression test; absent: free
    /// sides, the UCS test.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confinement: Option<f64>,
}

impl UcsTest {
    /// These settings at `scale`: its platen speed, if it sets one, replaces `platen_speed`.
    pub fn at(self, scale: &PoreScale) -> UcsTest {
        UcsTest { platen_speed: scale.platen_speed.unwrap_or(self.platen_speed), ..self }
    }

    /// The UCS settings of these test settings (defaults for the rest).
    pub fn config(&self) -> UcsConfig {
        let defaults = UcsConfig::default();
        let cfg = UcsConfig {
            platen_speed: self.platen_speed,
            ramp_steps: self.ramp_steps,
            sample_every: self.sample_every,
            adaptive: AdaptiveLoading {
                damage_allowance: self.damage_allowance.unwrap_or(0.0),
                ..AdaptiveLoading::RECOMMENDED_POROUS.with_elastic_factor(self.elastic_factor)
            },
            platen_friction: self.platen_friction.unwrap_or(defaults.platen_friction),
            damping: dem_core::DampingParams {
                local: self.local_damping.unwrap_or(defaults.damping.local),
                ..defaults.damping
            },
            ..defaults
        };
        match self.confinement {
            Some(stress) => cfg.confined_at(stress),
            None => cfg,
        }
    }
}

/// A strength study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrengthStudy {
    /// The study kind (`"kind"` in the file); absent in files written before it was
    /// required, whose kind is told from their fields.
    #[serde(default, skip_serializing)]
    pub kind: Option<crate::spec::StudyKind>,
    /// Study name (the figure).
    pub name: String,
    /// Figure title.
    pub title: String,
    /// What to plot: `"ucs"` (Fig 11), `"crack_initiation"` (Fig 12), `"curves"` (Fig 9),
    /// `"crack_maps"` (Figs 5, 7) or `"mode_map"` (Fig 8).
    pub plot: String,
    /// Name of the shared run directory (studies with the same runs reuse each other's).
    pub runs: String,
    /// Scales by name.
    pub scales: BTreeMap<String, PoreScale>,
    /// Aspect ratios.
    pub aspect_ratios: Vec<f64>,
    /// Placement policy.
    pub pores: PorePolicy,
    /// UCS settings.
    pub test: UcsTest,
    /// Run only the settings of these aspect ratios (pore draws stay those of the full
    /// `aspect_ratios` list, so the runs are shared with studies over the full list).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub only_aspect_ratios: Option<Vec<f64>>,
    /// The material (`table2`, `calibrated` or a file, see [`crate::material::resolve`]);
    /// absent: Table 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// A scale of this file to set the results of any other scale beside
    /// ([`crate::resolution`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_scale: Option<String>,
    /// The b2 (um) whose settings a curves study (`"plot": "curves"`, Fig 9) draws beside
    /// the intact specimen; absent: the first of the scale's `b2_um`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curve_b2_um: Option<f64>,
}

impl StrengthStudy {
    /// Checks the whole file; the error names the file and every bad field.
    pub fn validate(&self, file: &Path) -> Result<(), crate::StudyError> {
        let mut p = Problems::default();
        p.check(
            matches!(self.plot.as_str(), "ucs" | "crack_initiation" | "curves" | "crack_maps" | "mode_map"),
            "plot",
            format!("{:?}", self.plot),
            "\"ucs\", \"crack_initiation\", \"curves\", \"crack_maps\" or \"mode_map\"",
        );
        p.check(
            !self.runs.is_empty()
                && self.runs.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)),
            "runs",
            format!("{:?}", self.runs),
            "a non-empty file-name-safe name (letters, digits, - _ .)",
        );
        if let Some(r) = &self.reference_scale {
            let names: Vec<&str> = self.scales.keys().map(String::as_str).collect();
            p.check(
                self.scales.contains_key(r),
                "reference_scale",
                format!("{r:?}"),
                &format!("one of {names:?}"),
            );
        }
        if let Some(b) = self.curve_b2_um {
            p.check(b.is_finite() && b > 0.0, "curve_b2_um", b, "> 0 um");
        }
        validate_aspect_ratios(&self.aspect_ratios, &mut p);
        validate_scales(&self.scales, &self.aspect_ratios, &self.pores, &mut p);
        self.pores.validate(&mut p);
        let t = &self.test;
        p.check(
            t.platen_speed.is_finite() && t.platen_speed > 0.0,
            "test.platen_speed",
            t.platen_speed,
            "> 0 m/s",
        );
        p.check(t.sample_every >= 1, "test.sample_every", t.sample_every, ">= 1");
        if let Some(f) = t.elastic_factor {
            p.check((1.0..=100.0).contains(&f), "test.elastic_factor", f, "in [1, 100]");
        }
        if let Some(mu) = t.platen_friction {
            p.check(mu.is_finite() && mu >= 0.0, "test.platen_friction", mu, ">= 0");
        }
        if let Some(d) = t.damage_allowance {
            p.check((0.0..=0.05).contains(&d), "test.damage_allowance", d, "in [0, 0.05]");
        }
        if let Some(a) = t.local_damping {
            p.check((0.0..1.0).contains(&a), "test.local_damping", a, "in [0, 1)");
        }
        if let Some(c) = t.confinement {
            p.check(
                c.is_finite() && c >= 0.0,
                "test.confinement",
                c,
                ">= 0 Pa, finite (compression positive)",
            );
        }
        if let Err(e) = material::resolve(self.material.as_deref(), file) {
            p.0.push(e.to_string());
        }
        for (name, scale) in &self.scales {
            if let Err(e) = material::resolve(scale.material.as_deref(), file) {
                p.0.push(format!("scales.{name}: {e}"));
            }
        }
        p.into_result(file)
    }
}

/// The strength study named `base` (a file beside `source`) that a sensitivity or envelope
/// study builds on, read and checked; errors name `source`'s field `base`.
pub fn load_base(source: &Path, base: &str) -> Result<StrengthStudy, crate::StudyError> {
    let path = source.parent().unwrap_or(Path::new(".")).join(base);
    let named =
        |e: String| crate::StudyError::Failed(format!("{}: field `base` = {base:?}: {e}", source.display()));
    let text = crate::input::read_input(&path).map_err(|e| named(e.to_string()))?;
    let study: StrengthStudy = crate::spec::parse(&text, &path).map_err(|e| named(e.to_string()))?;
    if study.kind.is_some_and(|k| k != crate::spec::StudyKind::Strength) {
        return Err(named("not a strength study".into()));
    }
    study.validate(&path).map_err(|e| named(e.to_string()))?;
    Ok(study)
}

/// One UCS run of a strength study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StrengthRun {
    /// Seed and pore setting.
    #[serde(flatten)]
    pub key: PoreRunKey,
    /// Young's modulus (Pa), 10-50 % of peak.
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio over the same window (absent in records written before it was kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// The static solve of the same specimen over the strain range of the fit of E and nu
    /// (intact runs of a scale with `"static_check": true` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_check: Option<dem_tests::elastic::StaticCheck>,
    /// Compressive strength (Pa).
    pub ucs: f64,
    /// Crack-initiation stress, 1 % of cracks at peak (Pa).
    pub crack_initiation: Option<f64>,
    /// First-break stress (Pa).
    pub first_break: Option<f64>,
    /// Tensile and shear microcracks at the end.
    pub cracks: (u64, u64),
    /// Thinned curve: (axial strain, stress MPa, cracks).
    pub curve: Vec<(f64, f64, u64)>,
    /// Steps and seconds.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Specimen rectangle before loading (m).
    pub specimen: Rect,
    /// Mean particle radius of the tested specimen (m), the length scale of the crack analysis.
    pub mean_radius: f64,
    /// The pores carved (empty for the intact specimen).
    pub pores: Vec<dem_defects::Ellipse>,
    /// Every microcrack at the end of the test, in the order they formed (empty in a
    /// committed record, which keeps `failure` instead).
    pub microcracks: Vec<Microcrack>,
    /// The failure-mode measures and mode of the crack list, kept in a committed record in
    /// place of the list; absent in a full run (computed from `microcracks`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<RecordedFailure>,
    /// Every microcrack, quantised ([`CrackList`]): what a committed record keeps in place
    /// of `microcracks` from record version 2 on; absent in older records and in a full run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crack_list: Option<CrackList>,
    /// The displacement fields at the peak and at the stop, on a grid of
    /// [`dem_tests::displacement::RECORD_CELL_RADII`] mean radii; absent in runs computed
    /// before they were kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement: Option<PeakAndEnd>,
    /// What the side walls did in a confined run (absent in a UCS run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confined: Option<ConfinedMeasures>,
}

/// The side walls of a confined (biaxial) run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConfinedMeasures {
    /// The confining stress sigma_3 the servos hold (Pa).
    pub confinement: f64,
    /// Steps of the isotropic stage before the axial loading.
    pub confining_steps: u64,
    /// Largest departure of either side wall's stress from sigma_3 (Pa) over the samples from
    /// 10 % of the peak to the peak.
    pub side_error_to_peak: f64,
    /// Mean of the two side walls' stresses at the peak sample (Pa).
    pub lateral_stress_at_peak: f64,
}

impl ConfinedMeasures {
    /// The measures of a confined run: `samples` as (axial stress, side stresses) pairs in
    /// order, `peak` the axial peak (Pa).
    pub fn of(
        confinement: f64,
        confining_steps: u64,
        samples: impl Iterator<Item = (f64, (f64, f64))> + Clone,
        peak: f64,
    ) -> ConfinedMeasures {
        let to_peak = samples.clone().position(|(s, _)| s == peak).map_or(0, |i| i + 1);
        let side_error_to_peak = samples
            .clone()
            .take(to_peak)
            .filter(|(s, _)| *s >= 0.1 * peak)
            .map(|(_, l)| (l.0 - confinement).abs().max((l.1 - confinement).abs()))
            .fold(0.0, f64::max);
        let lateral_stress_at_peak =
            samples.take(to_peak).last().map_or(confinement, |(_, l)| 0.5 * (l.0 + l.1));
        ConfinedMeasures { confinement, confining_steps, side_error_to_peak, lateral_stress_at_peak }
    }
}

/// The failure-mode analysis of a run as a committed record keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedFailure {
    /// Specimen-level measures.
    pub features: dem_tests::modes::SpecimenFeatures,
    /// The classified mode.
    pub mode: dem_tests::modes::FailureMode,
}

/// Points of the stress-strain curve a committed record keeps.
pub const RECORD_CURVE_POINTS: usize = 120;

impl StrengthRun {
    /// The failure analysis of this run's crack list (`docs/modes.md`).
    pub fn failure_analysis(&self) -> Result<FailureAnalysis, crate::StudyError> {
        analyse_microcracks(
            &self.microcracks,
            &self.specimen,
            &self.pores,
            self.mean_radius,
            &ModeConfig::default(),
        )
        .map_err(|e| crate::StudyError::Failed(e.to_string()))
    }

    /// The compact form committed as a record: the crack list quantised ([`CrackList`])
    /// beside its failure-mode analysis, the curve thinned to [`RECORD_CURVE_POINTS`] (peak
    /// kept), the displacement fields as they are.
    pub fn compact(&self) -> StrengthRun {
        let failure = self.failure.clone().or_else(|| {
            self.failure_analysis().ok().map(|a| RecordedFailure { features: a.features, mode: a.mode })
        });
        let crack_list = match self.microcracks.is_empty() {
            true => self.crack_list.clone(),
            false => Some(CrackList(self.microcracks.clone())),
        };
        StrengthRun {
            curve: crate::records::decimate(&self.curve, RECORD_CURVE_POINTS, |p| p.1),
            microcracks: Vec::new(),
            failure,
            crack_list,
            ..self.clone()
        }
    }

    /// The run's microcracks: the full list of a computed run, else the quantised list of a
    /// record; `None` for a record written before records kept their cracks.
    pub fn kept_microcracks(&self) -> Option<&[Microcrack]> {
        if !self.microcracks.is_empty() {
            return Some(&self.microcracks);
        }
        self.crack_list.as_ref().map(|c| c.0.as_slice())
    }

    /// The band reading of the failure mode (`docs/modes.md`) with the default settings:
    /// the bands from the kept microcracks, their kinematics from the displacement
    /// increment between the peak and the stop. An error names the run when it kept no
    /// cracks (a record of version 1).
    pub fn band_reading(&self) -> Result<BandReading, crate::StudyError> {
        let cracks = self.kept_microcracks().ok_or_else(|| {
            format!(
                "run {} keeps no crack list (a record written before records kept cracks)",
                self.key.label()
            )
        })?;
        let motion = self.displacement.as_ref().and_then(|d| failure_increment(&d.peak, &d.end));
        read_bands(
            cracks,
            &self.specimen,
            &self.pores,
            self.mean_radius,
            motion.as_ref(),
            &BandConfig::default(),
        )
        .map_err(|e| crate::StudyError::Failed(format!("run {}: {e}", self.key.label())))
    }

    /// Whether this run keeps everything a record of this version holds: the cracks and
    /// the displacement fields.
    pub fn is_complete(&self) -> bool {
        self.kept_microcracks().is_some() && self.displacement.is_some()
    }

    /// Checks that `new`, a recomputed run, equals `self` in every field a record of
    /// version 1 had (all but the wall-clock `seconds`); the error names the fields that
    /// differ. Used when old records are upgraded to keep their cracks.
    pub fn same_results_as(&self, new: &StrengthRun) -> Result<(), crate::StudyError> {
        let differing = crate::records::differing_fields(
            &self.compact(),
            &new.compact(),
            &crate::records::UPGRADE_IGNORED,
        )?;
        match differing.is_empty() {
            true => Ok(()),
            false => Err(format!("the recomputed run differs in {differing:?}").into()),
        }
    }
}

#[cfg(test)]
impl StrengthRun {
    /// A run of `key` with strength `ucs` and nothing else measured, on a 2 x 4 mm specimen,
    /// for tests.
    pub(crate) fn bare(key: crate::pores::PoreRunKey, ucs: f64) -> StrengthRun {
        StrengthRun {
            key,
            youngs_modulus: None,
            poisson_ratio: None,
            static_check: None,
            ucs,
            crack_initiation: None,
            first_break: None,
            cracks: (0, 0),
            curve: Vec::new(),
            steps: 0,
            seconds: 0.0,
            specimen: Rect::new(dem_core::DVec2::ZERO, dem_core::DVec2::new(2e-3, 4e-3)),
            mean_radius: 1e-5,
            pores: Vec::new(),
            microcracks: Vec::new(),
            failure: None,
            crack_list: None,
            displacement: None,
            confined: None,
        }
    }
}

/// The material name that applies at the study's scale (`table2` when none is given).
pub(super) fn opts_material<'a>(study: &'a StrengthStudy, opts: &StudyOptions) -> &'a str {
    let study_material = study.material.as_deref();
    study
        .scales
        .get(&opts.scale)
        .map_or(study_material, |s| s.material_or(study_material))
        .unwrap_or("table2")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig8() -> (StrengthStudy, std::path::PathBuf) {
        let path = crate::project_root().join("studies/fig8.json");
        (crate::spec::load(&path).expect("studies/fig8.json loads"), path)
    }

    #[test]
    fn platen_friction_is_optional_checked_and_reaches_the_ucs_config() {
        let (mut study, path) = fig8();
        assert_eq!(study.test.platen_friction, None);
        assert_eq!(study.test.config().platen_friction, UcsConfig::default().platen_friction);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        let json = serde_json::to_string(&study.test).unwrap();
        assert!(!json.contains("platen_friction"), "{json}");
        study.test.platen_friction = Some(0.7);
        assert!(study.validate(&path).is_ok());
        assert_eq!(study.test.config().platen_friction, 0.7);
        for bad in [-0.1, f64::NAN] {
            study.test.platen_friction = Some(bad);
            let e = study.validate(&path).unwrap_err().to_string();
            assert!(e.contains("test.platen_friction"), "{e}");
        }
    }

    #[test]
    fn a_scale_may_set_its_own_platen_speed() {
        let (mut study, path) = fig8();
        let nominal = study.test.platen_speed;
        let paper = study.scales["paper"].clone();
        assert_eq!(paper.platen_speed, None);
        assert_eq!(study.test.at(&paper).config().platen_speed, nominal);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        let json = serde_json::to_string(&paper).unwrap();
        assert!(!json.contains("platen_speed"), "{json}");
        let quick = study.scales.get_mut("quick").unwrap();
        quick.platen_speed = Some(0.1);
        let at_quick = study.test.at(&study.scales["quick"]);
        assert_eq!(at_quick.config().platen_speed, 0.1);
        assert_eq!(
            (at_quick.ramp_steps, at_quick.elastic_factor),
            (study.test.ramp_steps, study.test.elastic_factor)
        );
        assert!(study.validate(&path).is_ok());
        for bad in [0.0, -0.1, f64::NAN] {
            study.scales.get_mut("quick").unwrap().platen_speed = Some(bad);
            let e = study.validate(&path).unwrap_err().to_string();
            assert!(e.contains("scales.quick.platen_speed"), "{e}");
        }
    }

    #[test]
    fn a_reference_scale_must_be_a_scale_of_the_file() {
        let (mut study, path) = fig8();
        assert!(!serde_json::to_string(&study).unwrap().contains("reference_scale"));
        study.reference_scale = Some("quick".into());
        assert!(study.validate(&path).is_ok());
        study.reference_scale = Some("huge".into());
        let e = study.validate(&path).unwrap_err().to_string();
        assert!(e.contains("field `reference_scale` = \"huge\"") && e.contains("\"quick\""), "{e}");
    }

    #[test]
    fn the_material_is_optional_and_checked() {
        let (mut study, path) = fig8();
        assert_eq!(study.material, None);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        // (A scale's own material, as fig8's `full` has, is another field.)
        assert!(serde_json::to_value(&study).unwrap().get("material").is_none());
        study.material = Some("calibrated".into());
        assert!(study.validate(&path).is_ok());
        study.material = Some("studies/materials/nothing-here.json".into());
        let e = study.validate(&path).unwrap_err().to_string();
        assert!(e.contains("field `material`") && e.contains("nothing-here.json"), "{e}");
    }

    #[test]
    fn damage_allowance_is_optional_checked_and_reaches_the_ucs_config() {
        let (mut study, path) = fig8();
        assert_eq!(study.test.config().adaptive, AdaptiveLoading::RECOMMENDED_POROUS);
        let json = serde_json::to_string(&study.test).unwrap();
        assert!(!json.contains("damage_allowance"), "{json}");
        study.test.damage_allowance = Some(0.0025);
        assert!(study.validate(&path).is_ok());
        assert_eq!(study.test.config().adaptive.damage_allowance, 0.0025);
        assert_eq!(
            study.test.config().adaptive.elastic_factor,
            AdaptiveLoading::RECOMMENDED_POROUS.elastic_factor
        );
        for bad in [-0.1, 0.2, f64::NAN] {
            study.test.damage_allowance = Some(bad);
            let e = study.validate(&path).unwrap_err().to_string();
            assert!(e.contains("test.damage_allowance"), "{e}");
        }
    }

    #[test]
    fn local_damping_is_optional_checked_and_reaches_the_ucs_config() {
        let (mut study, path) = fig8();
        assert_eq!(study.test.config().damping, dem_core::DampingParams::QUASI_STATIC);
        let json = serde_json::to_string(&study.test).unwrap();
        assert!(!json.contains("local_damping"), "{json}");
        study.test.local_damping = Some(0.3);
        assert!(study.validate(&path).is_ok());
        assert_eq!(study.test.config().damping.local, 0.3);
        assert_eq!(study.test.config().damping.viscous, dem_core::DampingParams::QUASI_STATIC.viscous);
        for bad in [-0.1, 1.0, f64::NAN] {
            study.test.local_damping = Some(bad);
            let e = study.validate(&path).unwrap_err().to_string();
            assert!(e.contains("test.local_damping"), "{e}");
        }
    }
}
