//! Study files (`studies/<name>.json`): what to run at each scale. Only the grids and
//! settings live here; the physics stays in the library crates.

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
    /// Resolution factor F (radii multiplied by F).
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
}

/// Pore placement policy of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PorePolicy {
    /// `"allow"` or `"reject"` overlapping pores.
    pub overlap: String,
    /// Minimum gap between pores in smallest radii (with `"reject"`).
    pub min_gap_radii: f64,
    /// `"centre_inside"` or `"fully_inside"`.
    pub boundary: String,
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

/// A modulus study (Fig 13).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModulusStudy {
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
}

/// Reads and parses a study file, naming the file in errors.
pub fn load<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}
