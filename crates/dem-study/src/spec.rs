//! Study files (`studies/<name>.json`): what to run at each scale. Only the grids and
//! settings live here; the physics stays in the library crates.

use dem_defects::{BoundaryPolicy, OverlapPolicy};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Specimen geometry of a scale (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSpec {
    /// Width (m).
    pub width: f64,
    /// Height (m).
    pub height: f64,
    /// Coarsening F (radii multiplied by F; larger is coarser). Study files may call it
    /// `coarsening` or by its old name `resolution`.
    #[serde(alias = "coarsening")]
    pub resolution: f64,
}

/// One scale of a pore study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoreScale {
    /// Specimen.
    pub specimen: SpecimenSpec,
    /// Seeds (one packed specimen and one pore draw each).
    pub seeds: Vec<u64>,
    /// Multiplier of the paper's pore counts (the quick specimen is smaller; p is kept).
    pub count_scale: f64,
    /// Pore counts N of Table 4 to run.
    pub counts: Vec<usize>,
    /// Semi-minor axes b2 (um) of Table 4 to run (Ar = 0.5; other Ar by eq 10).
    pub b2_um: Vec<f64>,
    /// Platen speed of this scale (m/s each), in place of `test.platen_speed`; absent: that.
    /// The quick specimen is half as high as the paper's, so it needs half the speed for the
    /// same strain rate (`docs/validation.md`, "The nominal speed of the quick pore specimens").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_speed: Option<f64>,
    /// Material of this scale, in place of the study's `material` (as that field is read,
    /// see [`crate::material::resolve`]); absent: the study's. A coarser resolution needs its
    /// own calibrated set to meet Table 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
    /// Whether each finished run of this scale also writes a compact record into the
    /// repository (`studies/results/`, see [`crate::records`]), so that a fresh clone
    /// regenerates the figures without computing a run; absent: false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub records: bool,
    /// Whether each intact run of this scale (strength studies) also solves its specimen
    /// statically over the strain range of its fit of E and nu
    /// ([`dem_tests::elastic::static_check`]) and keeps both; absent: false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub static_check: bool,
}

/// Pore placement policy of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PorePolicy {
    /// Whether pores may overlap (`"allow"`) or not (`"reject"`).
    pub overlap: PoreOverlap,
    /// Minimum gap between pores in smallest radii (with `"reject"`).
    pub min_gap_radii: f64,
    /// dem-defects' boundary policy, named `"centre_inside"` or `"fully_inside"` in the file.
    #[serde(with = "BoundaryName")]
    pub boundary: BoundaryPolicy,
}

/// Whether the pores of a study may overlap. A study gives the gap in smallest radii
/// ([`PorePolicy::min_gap_radii`]); dem-defects' [`OverlapPolicy`] carries it in metres, once
/// the specimen is packed ([`PoreOverlap::policy`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoreOverlap {
    /// Pores may overlap ([`OverlapPolicy::Allow`]), `"allow"`.
    Allow,
    /// A pore closer than the gap to a placed one is redrawn ([`OverlapPolicy::Reject`]),
    /// `"reject"`.
    Reject,
}

impl PoreOverlap {
    /// The name in study files.
    pub fn name(self) -> &'static str {
        match self {
            PoreOverlap::Allow => "allow",
            PoreOverlap::Reject => "reject",
        }
    }

    /// dem-defects' policy with a gap of `min_gap` m between rejected pores.
    pub fn policy(self, min_gap: f64) -> OverlapPolicy {
        match self {
            PoreOverlap::Allow => OverlapPolicy::Allow,
            PoreOverlap::Reject => OverlapPolicy::Reject { min_gap },
        }
    }
}

/// The study files' names of dem-defects' [`BoundaryPolicy`] (its own serde form names the
/// variants as in Rust: `CentreInside`).
#[derive(Serialize, Deserialize)]
#[serde(remote = "BoundaryPolicy", rename_all = "snake_case")]
enum BoundaryName {
    CentreInside,
    FullyInside,
}

/// The name of `boundary` in study files: `centre_inside` or `fully_inside`.
pub fn boundary_name(boundary: BoundaryPolicy) -> &'static str {
    match boundary {
        BoundaryPolicy::CentreInside => "centre_inside",
        BoundaryPolicy::FullyInside => "fully_inside",
    }
}

/// Elastic loading used to measure the modulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticTest {
    /// Platen speed (m/s each).
    pub platen_speed: f64,
    /// Ramp-up steps.
    pub ramp_steps: u64,
    /// Final axial strain.
    pub strain: f64,
    /// Lower end of the strain window of the fit (upper end: `strain`).
    pub window_from: f64,
    /// Steps between samples.
    pub sample_every: u64,
}

/// How a modulus study measures E.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModulusMethod {
    /// A dynamic UCS run to the test's strain, E fitted over its window.
    #[default]
    Dynamic,
    /// Static load steps of the same specimen between the same platens
    /// ([`dem_tests::elastic`]), E fitted over the same strain window.
    Static,
}

impl ModulusMethod {
    /// True for [`ModulusMethod::Dynamic`] (the default, left out of written files).
    pub fn is_dynamic(&self) -> bool {
        *self == ModulusMethod::Dynamic
    }
}

/// What a study file describes, named by its `"kind"` field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum StudyKind {
    /// UCS runs to 80 % post-peak over pore settings (Figs 5, 7, 8, 9, 11, 12).
    Strength,
    /// Elastic runs over pore settings (Fig 13).
    Modulus,
    /// Table 1: UCS, three-point bending and SENB per material set.
    Table1,
    /// Levels of one factor at a time over a few pore settings, read for the failure mode
    /// ([`crate::sensitivity`]).
    Sensitivity,
    /// Confined compression over confining stresses beside Brazilian and direct tension:
    /// the strength envelope ([`crate::envelope`]).
    Envelope,
}

impl StudyKind {
    /// The name used in study files.
    pub fn name(self) -> &'static str {
        match self {
            StudyKind::Strength => "strength",
            StudyKind::Modulus => "modulus",
            StudyKind::Table1 => "table1",
            StudyKind::Sensitivity => "sensitivity",
            StudyKind::Envelope => "envelope",
        }
    }
}

/// A modulus study (Fig 13).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModulusStudy {
    /// The study kind (`"kind"` in the file); absent in files written before it was
    /// required, whose kind is told from their fields.
    #[serde(default, skip_serializing)]
    pub kind: Option<crate::spec::StudyKind>,
    /// Study name.
    pub name: String,
    /// Figure title.
    pub title: String,
    /// Scales by name (`quick`, `paper`).
    pub scales: BTreeMap<String, PoreScale>,
    /// Aspect ratios Ar = b/a.
    pub aspect_ratios: Vec<f64>,
    /// Placement policy.
    pub pores: PorePolicy,
    /// Elastic test.
    pub test: ElasticTest,
    /// How each run measures E: a static solve or a dynamic elastic UCS run (absent:
    /// dynamic).
    #[serde(default, skip_serializing_if = "ModulusMethod::is_dynamic")]
    pub method: ModulusMethod,
    /// The material (`table2`, `calibrated` or a file, see
    /// [`crate::material::resolve`]); absent: Table 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

/// Reads and parses a study file. Errors name the file and, for a value of the wrong type or
/// range (e.g. a negative count) or an unknown field, the field's path.
pub fn load<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, crate::StudyError> {
    parse(&crate::input::read_input(path)?, path)
}

/// Parses the text of the input file `path` (named in errors) as [`load`] does.
pub fn parse<T: serde::de::DeserializeOwned>(text: &str, path: &Path) -> Result<T, crate::StudyError> {
    serde_json::from_str(text).map_err(|e| {
        let field = crate::json_path::path_at(text, e.line(), e.column());
        crate::StudyError::Failed(if field.is_empty() {
            format!("{}: {e}", path.display())
        } else {
            format!("{}: field `{field}`: {e}", path.display())
        })
    })
}

/// Collects the problems of a study file: each names the field, the value and what is allowed.
#[derive(Debug, Default)]
pub struct Problems(pub Vec<String>);

impl Problems {
    /// Records a problem unless `ok`.
    pub fn check(&mut self, ok: bool, field: &str, value: impl std::fmt::Display, allowed: &str) {
        if !ok {
            self.0.push(format!("field `{field}` = {value}: allowed {allowed}"));
        }
    }

    /// `Ok` if nothing was recorded, else every problem, prefixed with the file.
    pub fn into_result(self, file: &Path) -> Result<(), crate::StudyError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(format!("{}: {}", file.display(), self.0.join("; ")).into())
        }
    }
}

/// Whether `s` can name an output folder: not empty, ASCII letters, digits, `-`, `_`, `.`.
pub fn file_name_safe(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl SpecimenSpec {
    /// Checks sizes and resolution, and that the specimen can be packed (dem-pack's rules).
    pub fn validate(&self, at: &str, p: &mut Problems) {
        p.check(positive(self.width), &format!("{at}.width"), self.width, "> 0 m");
        p.check(positive(self.height), &format!("{at}.height"), self.height, "> 0 m");
        p.check(positive(self.resolution), &format!("{at}.resolution"), self.resolution, "> 0");
        if p.0.is_empty() {
            let spec = dem_pack::PackSpec {
                width: self.width,
                height: self.height,
                resolution: self.resolution,
                ..dem_pack::PackSpec::default()
            };
            if let Err(e) = spec.validate() {
                p.0.push(format!("field `{at}`: the specimen cannot be packed: {e}"));
            }
        }
    }
}

impl PoreScale {
    /// The material name that applies at this scale: its own, else the study's `study`.
    pub fn material_or<'a>(&'a self, study: Option<&'a str>) -> Option<&'a str> {
        self.material.as_deref().or(study)
    }

    /// Checks the specimen, seeds and the pore grid; each setting's nominal pore content
    /// `p = N pi b^2 / (Ar A)` must stay below 1 (the pores must fit in the specimen).
    pub fn validate(&self, at: &str, aspect_ratios: &[f64], fully_inside: bool, p: &mut Problems) {
        self.specimen.validate(&format!("{at}.specimen"), p);
        p.check(!self.seeds.is_empty(), &format!("{at}.seeds"), "[]", "at least one seed");
        p.check(positive(self.count_scale), &format!("{at}.count_scale"), self.count_scale, "> 0");
        p.check(!self.counts.is_empty(), &format!("{at}.counts"), "[]", "at least one pore count");
        p.check(!self.b2_um.is_empty(), &format!("{at}.b2_um"), "[]", "at least one semi-minor axis");
        if let Some(v) = self.platen_speed {
            p.check(positive(v), &format!("{at}.platen_speed"), v, "> 0 m/s");
        }
        for (k, &n) in self.counts.iter().enumerate() {
            p.check(n >= 1, &format!("{at}.counts[{k}]"), n, ">= 1 (the intact specimen is always run)");
        }
        for (k, &b) in self.b2_um.iter().enumerate() {
            p.check(positive(b), &format!("{at}.b2_um[{k}]"), b, "> 0 um");
        }
        let area = self.specimen.width * self.specimen.height;
        if !p.0.is_empty() || !positive(area) {
            return;
        }
        for &ar in aspect_ratios.iter().filter(|&&ar| ar > 0.0 && ar <= 1.0) {
            for &n in &self.counts {
                for &b2 in &self.b2_um {
                    let count = ((n as f64 * self.count_scale).round() as usize).max(1);
                    let b = match dem_defects::equal_content_semi_minor(b2 * 1e-6, 0.5, ar) {
                        Ok(b) => b,
                        Err(e) => {
                            p.0.push(format!("field `{at}.b2_um` = {b2} at Ar = {ar}: {e}"));
                            continue;
                        }
                    };
                    let small = self.specimen.width.min(self.specimen.height);
                    p.check(
                        !fully_inside || 2.0 * b <= small,
                        &format!("{at}: pore setting b2 = {b2} um at Ar = {ar}"),
                        format!("semi-minor axis {:.1} um", b * 1e6),
                        "2 b <= the specimen's smaller side with pores.boundary = \"fully_inside\"",
                    );
                    let content = count as f64 * std::f64::consts::PI * b * b / (ar * area);
                    p.check(
                        content < 1.0,
                        &format!("{at}: pore setting N = {n}, b2 = {b2} um at Ar = {ar}"),
                        format!("{count} pores, content p = {content:.3}"),
                        "p < 1 (the pores cannot fit in the specimen)",
                    );
                }
            }
        }
    }
}

impl PorePolicy {
    /// Checks the gap (the policy names are checked as the file is read).
    pub fn validate(&self, p: &mut Problems) {
        p.check(
            self.min_gap_radii.is_finite() && self.min_gap_radii >= 0.0,
            "pores.min_gap_radii",
            self.min_gap_radii,
            ">= 0 smallest radii",
        );
    }
}

/// Checks every aspect ratio is in `(0, 1]` (and that there is one).
pub fn validate_aspect_ratios(ars: &[f64], p: &mut Problems) {
    p.check(!ars.is_empty(), "aspect_ratios", "[]", "at least one aspect ratio");
    for (k, &ar) in ars.iter().enumerate() {
        p.check(
            ar.is_finite() && ar > 0.0 && ar <= 1.0,
            &format!("aspect_ratios[{k}]"),
            ar,
            "in (0, 1] (Ar = b/a)",
        );
    }
}

/// Checks the scales of a pore study (all of them, so that a bad paper scale is found at a
/// quick run too).
pub fn validate_scales(
    scales: &BTreeMap<String, PoreScale>,
    ars: &[f64],
    pores: &PorePolicy,
    p: &mut Problems,
) {
    p.check(!scales.is_empty(), "scales", "{}", "at least one scale");
    for (name, scale) in scales {
        scale.validate(&format!("scales.{name}"), ars, pores.boundary == BoundaryPolicy::FullyInside, p);
    }
}

impl ElasticTest {
    /// These settings at `scale`: its platen speed, if it sets one, replaces `platen_speed`.
    pub fn at(self, scale: &PoreScale) -> ElasticTest {
        ElasticTest { platen_speed: scale.platen_speed.unwrap_or(self.platen_speed), ..self }
    }

    /// Checks the loading and the fit window.
    pub fn validate(&self, p: &mut Problems) {
        p.check(positive(self.platen_speed), "test.platen_speed", self.platen_speed, "> 0 m/s");
        p.check(self.strain > 0.0 && self.strain < 0.5, "test.strain", self.strain, "in (0, 0.5)");
        p.check(
            self.window_from >= 0.0 && self.window_from < self.strain,
            "test.window_from",
            self.window_from,
            "in [0, test.strain)",
        );
        p.check(self.sample_every >= 1, "test.sample_every", self.sample_every, ">= 1");
    }
}

impl ModulusStudy {
    /// Checks the whole file; the error names the file and every bad field.
    pub fn validate(&self, file: &Path) -> Result<(), crate::StudyError> {
        let mut p = Problems::default();
        validate_aspect_ratios(&self.aspect_ratios, &mut p);
        validate_scales(&self.scales, &self.aspect_ratios, &self.pores, &mut p);
        self.pores.validate(&mut p);
        self.test.validate(&mut p);
        if let Err(e) = crate::material::resolve(self.material.as_deref(), file) {
            p.0.push(e.to_string());
        }
        for (name, scale) in &self.scales {
            if let Err(e) = crate::material::resolve(scale.material.as_deref(), file) {
                p.0.push(format!("scales.{name}: {e}"));
            }
        }
        p.into_result(file)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pore_policies_read_and_write_the_names_of_the_study_files() {
        for (text, overlap, boundary) in [
            (
                r#"{"overlap":"allow","min_gap_radii":0.0,"boundary":"centre_inside"}"#,
                PoreOverlap::Allow,
                BoundaryPolicy::CentreInside,
            ),
            (
                r#"{"overlap":"reject","min_gap_radii":2.0,"boundary":"fully_inside"}"#,
                PoreOverlap::Reject,
                BoundaryPolicy::FullyInside,
            ),
        ] {
            let p: PorePolicy = serde_json::from_str(text).unwrap();
            assert_eq!((p.overlap, p.boundary), (overlap, boundary));
            assert_eq!(serde_json::to_string(&p).unwrap(), text, "the fingerprints hash this text");
            assert!(text.contains(p.overlap.name()) && text.contains(boundary_name(p.boundary)));
        }
        let gap = PoreOverlap::Reject.policy(3e-6);
        assert_eq!(gap, OverlapPolicy::Reject { min_gap: 3e-6 });
        assert_eq!(PoreOverlap::Allow.policy(3e-6), OverlapPolicy::Allow);
        let bad = r#"{"overlap":"reject","min_gap_radii":2.0,"boundary":"inside"}"#;
        let e = parse::<PorePolicy>(bad, Path::new("s.json")).unwrap_err().to_string();
        assert!(e.contains("s.json") && e.contains("boundary") && e.contains("fully_inside"), "{e}");
    }
}
