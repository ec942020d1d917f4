//! The pore settings of a study and their placement: Table 4's (N, b2) grid mapped to each
//! aspect ratio (eq 10) and to the scale's pore count, the seeded draw of each setting by the
//! study's policy, the key that names a pore run, and its expected cost.

use crate::cost::{pore_area, run_cost};
use crate::recipe::PoreRecipe;
use crate::spec::{boundary_name, PorePolicy, PoreScale};
use dem_defects::{equal_content_semi_minor, PoreSpec};
use dem_pack::Assembly;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What identifies a run of a pore study: the specimen seed and the pore setting carved into
/// it, with the nominal pore measures. Shared by the modulus and the strength runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoreRunKey {
    /// Seed of the specimen (and of the pore draw with the setting).
    pub seed: u64,
    /// Aspect ratio, 0 for the intact specimen.
    pub aspect_ratio: f64,
    /// Pore count actually placed.
    pub count: usize,
    /// Paper's Table 4 count this setting stands for.
    pub paper_count: usize,
    /// Semi-minor axis (m).
    pub semi_minor: f64,
    /// Nominal pore content p (eq 9).
    pub p: f64,
    /// Eccentricity q (eq 13).
    pub q: f64,
}

impl PoreRunKey {
    /// The run's id, the start of its record's file name: `s3-intact` or `s3-ar0.5-n30-b30`
    /// (b2 in um, the semi-minor axis at Ar = 0.5 of equal content, eq 10).
    pub fn id(&self) -> String {
        match self.count {
            0 => format!("s{}-intact", self.seed),
            _ => {
                let b2 = self.semi_minor * 1e6 * (0.5 / self.aspect_ratio).sqrt();
                let b2 = if (b2 - b2.round()).abs() < 1e-6 {
                    format!("{}", b2.round())
                } else {
                    format!("{b2:.1}")
                };
                format!("s{}-ar{}-n{}-b{b2}", self.seed, self.aspect_ratio, self.paper_count)
            }
        }
    }

    /// The run in words: `seed 3, intact` or `seed 3, Ar = 0.5, N = 30, b2 = 30.0 um`.
    pub fn label(&self) -> String {
        match self.count {
            0 => format!("seed {}, intact", self.seed),
            _ => format!(
                "seed {}, Ar = {}, N = {}, b2 = {:.1} um",
                self.seed,
                self.aspect_ratio,
                self.paper_count,
                self.semi_minor * 1e6
            ),
        }
    }

    /// The key of seed `seed` and setting `(aspect ratio, count, paper count, semi-minor axis)`
    /// with the pore measures of its carve report.
    pub(super) fn new(
        seed: u64,
        setting: (f64, usize, usize, f64),
        report: &dem_defects::CarveReport,
    ) -> Self {
        let (aspect_ratio, count, paper_count, semi_minor) = setting;
        PoreRunKey {
            seed,
            aspect_ratio,
            count,
            paper_count,
            semi_minor,
            p: report.content,
            q: report.eccentricity,
        }
    }
}

/// Expected cost of a run of a pore study at `scale` loaded to `strain` (relative; the
/// strength runs use the same estimate): solid area without the setting's pores, loaded over
/// the specimen height times the strain.
pub(super) fn setting_cost(scale: &PoreScale, strain: f64, setting: Option<&PoreSetting>) -> f64 {
    let sp = scale.specimen;
    let pores = setting.map_or(0.0, |s| pore_area(s.count, s.aspect_ratio, s.semi_minor));
    run_cost(sp.width * sp.height - pores, sp.height * strain, sp.resolution)
}

/// One pore setting of a study: Table 4's (N, b2) mapped to an aspect ratio by eq 10 and to
/// the scale's pore count.
#[derive(Debug, Clone)]
pub struct PoreSetting {
    /// Job id.
    pub id: String,
    /// Aspect ratio b/a.
    pub aspect_ratio: f64,
    /// Table 4 count N.
    pub paper_count: usize,
    /// Count placed at this scale (`N * count_scale`, at least 1).
    pub count: usize,
    /// Semi-minor axis at this aspect ratio (m), equal content with b2 at Ar = 0.5.
    pub semi_minor: f64,
    /// Seed of the pore draw.
    pub pore_seed: u64,
}

/// The pore settings of a scale for one specimen seed, in a fixed order.
pub fn pore_settings(
    aspect_ratios: &[f64],
    scale: &PoreScale,
    seed: u64,
) -> Result<Vec<PoreSetting>, crate::StudyError> {
    let mut out = Vec::new();
    for (ai, &ar) in aspect_ratios.iter().enumerate() {
        for &n in &scale.counts {
            for &b2 in &scale.b2_um {
                out.push(PoreSetting {
                    id: format!("s{seed}-ar{ar}-n{n}-b{b2}"),
                    aspect_ratio: ar,
                    paper_count: n,
                    count: ((n as f64 * scale.count_scale).round() as usize).max(1),
                    semi_minor: equal_content_semi_minor(b2 * 1e-6, 0.5, ar)
                        .map_err(|e| crate::StudyError::Failed(e.to_string()))?,
                    pore_seed: seed * 1_000_003 + ai as u64 * 10_007 + n as u64 * 101 + b2 as u64,
                });
            }
        }
    }
    Ok(out)
}

/// Places `count` pores of aspect ratio `ar` and semi-minor axis `b` in the specimen, by the
/// study's overlap and boundary policy.
pub fn place_for(
    asm: &Assembly,
    count: usize,
    ar: f64,
    b: f64,
    pore_seed: u64,
    policy: &PorePolicy,
    r_min: f64,
) -> Result<Vec<dem_defects::Ellipse>, crate::StudyError> {
    let spec = PoreSpec::new(count, ar, b).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let overlap = policy.overlap.policy(policy.min_gap_radii * r_min);
    PoreRecipe { spec, overlap, boundary: policy.boundary, seed: pore_seed }.place(asm)
}

/// The pores of `setting` placed in the packed specimen, before any run starts: a grid that
/// cannot be placed stops the study with an error naming the study file and the setting.
pub fn placed(
    asm: &Assembly,
    setting: &PoreSetting,
    policy: &PorePolicy,
    source: &Path,
) -> Result<Vec<dem_defects::Ellipse>, crate::StudyError> {
    let r_min = asm.world.particles().min_radius();
    let s = setting;
    place_for(asm, s.count, s.aspect_ratio, s.semi_minor, s.pore_seed, policy, r_min).map_err(|e| {
        crate::StudyError::Failed(format!(
            "{}: the pore grid cannot be placed: setting {} ({} pores of Ar = {}, b = {:.1} um, policy \
             overlap {:?} with gap {} radii, boundary {:?}) in the packed specimen: {e}",
            source.display(),
            s.id,
            s.count,
            s.aspect_ratio,
            s.semi_minor * 1e6,
            policy.overlap.name(),
            policy.min_gap_radii,
            boundary_name(policy.boundary)
        ))
    })
}
