//! The failure-mode rule: the paper's three modes (Sec. 4.1, Table 5) told apart by the
//! direction of the macrocrack paths, shear band (50-70 deg) against axial (near vertical);
//! the rule and its derivation are in `docs/modes.md`.

use super::SpecimenFeatures;
use serde::{Deserialize, Serialize};

/// Failure mode of a compressed specimen (paper Table 5, regions of Fig 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum FailureMode {
    /// Region A: brittle fracture along inclined shear bands (paper: 60-70 deg).
    BrittleFracture,
    /// Region B: shear bands and tensile (axial) macrocracks together.
    TensileShearMix,
    /// Region C: axial (tensile) splitting along the loading direction.
    AxialSplitting,
    /// No macrocrack with a shear or axial path direction: nothing to classify.
    Undetermined,
}

impl FailureMode {
    /// The paper's region letter (Fig 8), `-` for undetermined.
    pub fn letter(self) -> &'static str {
        match self {
            FailureMode::BrittleFracture => "A",
            FailureMode::TensileShearMix => "B",
            FailureMode::AxialSplitting => "C",
            FailureMode::Undetermined => "-",
        }
    }

    /// The paper's name of the mode.
    pub fn label(self) -> &'static str {
        match self {
            FailureMode::BrittleFracture => "brittle fracture",
            FailureMode::TensileShearMix => "tensile-shear mix",
            FailureMode::AxialSplitting => "axial splitting",
            FailureMode::Undetermined => "undetermined",
        }
    }
}

/// Classifies by the axial fraction `f = V / (S + V)` of the directed macrocrack length (`S`
/// shear-band share, `V` axial share): `f < 1/3` (shear bands more than twice the axial
/// length) is brittle fracture, `f > 2/3` axial splitting, between them (neither more than
/// twice the other) the tensile-shear mix; no macrocrack or `S + V = 0` is undetermined.
pub fn classify(f: &SpecimenFeatures) -> FailureMode {
    match (f.macrocracks, f.axial_fraction) {
        (0, _) | (_, None) => FailureMode::Undetermined,
        (_, Some(r)) if r < 1.0 / 3.0 => FailureMode::BrittleFracture,
        (_, Some(r)) if r > 2.0 / 3.0 => FailureMode::AxialSplitting,
        _ => FailureMode::TensileShearMix,
    }
}
