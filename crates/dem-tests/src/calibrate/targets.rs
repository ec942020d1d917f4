//! Calibration targets: macro-properties (Table 1's columns) with a value and a tolerance,
//! and the lab test that measures each.

use crate::error::{LabError, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A macro-property a calibration can aim at. Keys in files carry their unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum MacroProperty {
    /// Young's modulus from the UCS test (key `E_GPa`).
    #[serde(rename = "E_GPa")]
    YoungsModulus,
    /// Poisson's ratio from the UCS test (key `nu`).
    #[serde(rename = "nu")]
    PoissonRatio,
    /// Uniaxial compressive strength (key `UCS_MPa`).
    #[serde(rename = "UCS_MPa")]
    CompressiveStrength,
    /// Three-point bending strength (key `bending_MPa`).
    #[serde(rename = "bending_MPa")]
    BendingStrength,
    /// SENB fracture toughness (key `KIC_MPa_sqrt_m`).
    #[serde(rename = "KIC_MPa_sqrt_m")]
    Toughness,
}

/// The virtual lab tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum LabTest {
    /// Uniaxial compression (`ucs`).
    #[serde(rename = "ucs")]
    Ucs,
    /// Three-point bending (`3pb`).
    #[serde(rename = "3pb")]
    ThreePointBending,
    /// Single-edge-notched beam (`senb`).
    #[serde(rename = "senb")]
    Senb,
}

impl MacroProperty {
    /// The key used in files and summaries.
    pub fn key(self) -> &'static str {
        match self {
            MacroProperty::YoungsModulus => "E_GPa",
            MacroProperty::PoissonRatio => "nu",
            MacroProperty::CompressiveStrength => "UCS_MPa",
            MacroProperty::BendingStrength => "bending_MPa",
            MacroProperty::Toughness => "KIC_MPa_sqrt_m",
        }
    }

    /// Factor from the file's unit to SI (GPa -> Pa, MPa -> Pa, MPa m^0.5 -> Pa m^0.5).
    pub fn unit_to_si(self) -> f64 {
        match self {
            MacroProperty::YoungsModulus => 1e9,
            MacroProperty::PoissonRatio => 1.0,
            MacroProperty::CompressiveStrength
            | MacroProperty::BendingStrength
            | MacroProperty::Toughness => 1e6,
        }
    }

    /// The lab test that measures it.
    pub fn test(self) -> LabTest {
        match self {
            MacroProperty::YoungsModulus
            | MacroProperty::PoissonRatio
            | MacroProperty::CompressiveStrength => LabTest::Ucs,
            MacroProperty::BendingStrength => LabTest::ThreePointBending,
            MacroProperty::Toughness => LabTest::Senb,
        }
    }

    /// Whether residuals are taken on a log scale (positive magnitudes) or linearly (nu).
    pub fn logarithmic(self) -> bool {
        self != MacroProperty::PoissonRatio
    }
}

/// Smallest relative tolerance of a target: below it the residual's scale `ln(1 + tol)`
/// loses its precision.
pub const MIN_REL_TOL: f64 = 1e-6;

/// One target as written in a targets file (in the key's unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// Target value in the key's unit.
    pub value: f64,
    /// Relative tolerance (e.g. 0.05 for +-5 %); for log-scale properties.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rel_tol: Option<f64>,
    /// Absolute tolerance in the key's unit (e.g. 0.02 for nu).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abs_tol: Option<f64>,
}

/// A target in SI units with its residual scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// The property.
    pub property: MacroProperty,
    /// Target value (SI).
    pub value: f64,
    /// Tolerance: relative for log-scale properties, absolute (SI) otherwise.
    pub tolerance: f64,
}

impl Target {
    /// Converts and checks a file entry.
    pub fn from_spec(property: MacroProperty, spec: &TargetSpec) -> Result<Target> {
        let bad = |what: String| LabError::Calibration(format!("target {}: {what}", property.key()));
        if !spec.value.is_finite() || (property.logarithmic() && spec.value <= 0.0) {
            return Err(bad(format!("value {} must be finite{}", spec.value, {
                if property.logarithmic() {
                    " and > 0"
                } else {
                    ""
                }
            })));
        }
        let value = spec.value * property.unit_to_si();
        if !value.is_finite() {
            return Err(bad(format!("value {} overflows in SI units", spec.value)));
        }
        let tolerance = match (property.logarithmic(), spec.rel_tol, spec.abs_tol) {
            (true, Some(r), None) if (MIN_REL_TOL..1.0).contains(&r) => r,
            (false, None, Some(a)) if a > 0.0 && (a * property.unit_to_si()).is_finite() => {
                a * property.unit_to_si()
            }
            (true, r, a) => {
                return Err(bad(format!(
                "needs 'rel_tol' in [{MIN_REL_TOL:e}, 1) and no 'abs_tol' (rel_tol = {r:?}, abs_tol = {a:?})"
            )))
            }
            (false, r, a) => {
                return Err(bad(format!(
                    "needs finite 'abs_tol' > 0 and no 'rel_tol' (rel_tol = {r:?}, abs_tol = {a:?})"
                )))
            }
        };
        Ok(Target { property, value, tolerance })
    }

    /// Residual of a measured value in tolerance units: `ln(y / y*) / ln(1 + tol)` on the log
    /// scale, `(y - y*) / tol` linearly. `|residual| <= 1` means within tolerance.
    pub fn residual(&self, measured: f64) -> f64 {
        if self.property.logarithmic() {
            (measured / self.value).ln() / (1.0 + self.tolerance).ln()
        } else {
            (measured - self.value) / self.tolerance
        }
    }

    /// Whether `measured` is within tolerance (`|y / y* - 1| <= tol`, or `|y - y*| <= tol`).
    pub fn met(&self, measured: f64) -> bool {
        if self.property.logarithmic() {
            (measured / self.value - 1.0).abs() <= self.tolerance
        } else {
            (measured - self.value).abs() <= self.tolerance
        }
    }
}

/// Converts a file's target table (`{"E_GPa": {"value": 419, "rel_tol": 0.05}, ...}`).
pub fn targets_from_specs(specs: &BTreeMap<MacroProperty, TargetSpec>) -> Result<Vec<Target>> {
    if specs.is_empty() {
        return Err(LabError::Calibration("no targets given".into()));
    }
    specs.iter().map(|(&p, s)| Target::from_spec(p, s)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn residuals_are_in_tolerance_units() {
        let t = Target::from_spec(
            MacroProperty::YoungsModulus,
            &TargetSpec { value: 400.0, rel_tol: Some(0.05), abs_tol: None },
        )
        .unwrap();
        assert_eq!(t.value, 400e9);
        assert!((t.residual(420e9) - 1.0).abs() < 1e-12);
        assert!(t.met(419e9) && !t.met(421e9) && t.met(381e9) && !t.met(379e9));
        let nu = Target::from_spec(
            MacroProperty::PoissonRatio,
            &TargetSpec { value: 0.14, rel_tol: None, abs_tol: Some(0.02) },
        )
        .unwrap();
        assert!((nu.residual(0.10) + 2.0).abs() < 1e-9);
        assert!(nu.met(0.155) && !nu.met(0.165));
    }

    #[test]
    fn malformed_targets_are_refused() {
        let spec = |value, rel_tol, abs_tol| TargetSpec { value, rel_tol, abs_tol };
        let e = MacroProperty::YoungsModulus;
        assert!(Target::from_spec(e, &spec(-1.0, Some(0.05), None)).is_err());
        assert!(Target::from_spec(e, &spec(400.0, None, Some(5.0))).is_err());
        assert!(Target::from_spec(e, &spec(400.0, Some(1.5), None)).is_err());
        let nu = MacroProperty::PoissonRatio;
        let err = Target::from_spec(nu, &spec(0.14, Some(0.05), None)).unwrap_err().to_string();
        assert!(err.contains("nu") && err.contains("abs_tol"), "{err}");
        assert!(targets_from_specs(&BTreeMap::new()).is_err());
    }
}
