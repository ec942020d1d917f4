//! The micro-parameters a calibration may move, by name, and free variables that move one
//! parameter or several together (e.g. both moduli by a common factor).

use crate::error::{LabError, Result};
use dem_core::Material;
use serde::{Deserialize, Serialize};

/// A micro-parameter of [`Material`] that calibration can set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MicroParam {
    /// Contact effective modulus `E*` (Pa).
    #[serde(rename = "contact.emod")]
    ContactModulus,
    /// Contact stiffness ratio `kappa*`.
    #[serde(rename = "contact.kratio")]
    ContactStiffnessRatio,
    /// Contact friction coefficient `mu`.
    #[serde(rename = "contact.friction")]
    ContactFriction,
    /// Bond effective modulus `Ebar*` (Pa).
    #[serde(rename = "bond.emod")]
    BondModulus,
    /// Bond stiffness ratio `kappabar*`.
    #[serde(rename = "bond.kratio")]
    BondStiffnessRatio,
    /// Bond tensile strength `sigma_c` (Pa).
    #[serde(rename = "bond.tensile_strength")]
    TensileStrength,
    /// Bond cohesion `c` (Pa).
    #[serde(rename = "bond.cohesion")]
    Cohesion,
    /// Bond friction angle `phi` (rad).
    #[serde(rename = "bond.friction_angle")]
    FrictionAngle,
    /// Bond radius multiplier `lambda`.
    #[serde(rename = "bond.radius_multiplier")]
    RadiusMultiplier,
    /// Moment-contribution factor `beta` of the bond's peak tensile stress (eq 8), in
    /// `[0, 1]` (PFC's `pb_mcf`; Table 2 does not give it, PFC's default is 1).
    #[serde(rename = "bond.moment_factor")]
    MomentFactor,
    /// Bond installation gap `g` (m, at resolution 1; the genesis scales it with F). On the
    /// common specimens of a calibration a larger gap bonds the further pairs it reaches
    /// (new bonds carry no load), so it can grow from the genesis value but not shrink.
    #[serde(rename = "bond_gap")]
    BondGap,
}

impl MicroParam {
    /// The parameter's value in `m`.
    pub fn get(self, m: &Material) -> f64 {
        match self {
            MicroParam::ContactModulus => m.contact.emod,
            MicroParam::ContactStiffnessRatio => m.contact.kratio,
            MicroParam::ContactFriction => m.contact.friction,
            MicroParam::BondModulus => m.bond.emod,
            MicroParam::BondStiffnessRatio => m.bond.kratio,
            MicroParam::TensileStrength => m.bond.tensile_strength,
            MicroParam::Cohesion => m.bond.cohesion,
            MicroParam::FrictionAngle => m.bond.friction_angle,
            MicroParam::RadiusMultiplier => m.bond.radius_multiplier,
            MicroParam::MomentFactor => m.bond.moment_factor,
            MicroParam::BondGap => m.bond_gap,
        }
    }

    /// Sets the parameter in `m`.
    pub fn set(self, m: &mut Material, value: f64) {
        let slot = match self {
            MicroParam::ContactModulus => &mut m.contact.emod,
            MicroParam::ContactStiffnessRatio => &mut m.contact.kratio,
            MicroParam::ContactFriction => &mut m.contact.friction,
            MicroParam::BondModulus => &mut m.bond.emod,
            MicroParam::BondStiffnessRatio => &mut m.bond.kratio,
            MicroParam::TensileStrength => &mut m.bond.tensile_strength,
            MicroParam::Cohesion => &mut m.bond.cohesion,
            MicroParam::FrictionAngle => &mut m.bond.friction_angle,
            MicroParam::RadiusMultiplier => &mut m.bond.radius_multiplier,
            MicroParam::MomentFactor => &mut m.bond.moment_factor,
            MicroParam::BondGap => &mut m.bond_gap,
        };
        *slot = value;
    }

    /// Whether the parameter is searched on a log scale (strictly positive quantities) rather
    /// than a linear one (the friction angle, the friction coefficient and the moment factor,
    /// which may be 0).
    pub fn logarithmic(self) -> bool {
        !matches!(self, MicroParam::FrictionAngle | MicroParam::ContactFriction | MicroParam::MomentFactor)
    }
}

/// One free variable of a calibration. It sets its first parameter to the variable's value
/// and every other listed parameter so that its ratio to the first stays as in the starting
/// material (so `["contact.emod", "bond.emod"]` moves both moduli by a common factor).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeVariable {
    /// Name used in reports (e.g. `moduli`).
    pub name: String,
    /// The parameters it moves; the first one carries the value and the bounds.
    pub params: Vec<MicroParam>,
    /// Lower bound of the first parameter (its unit).
    pub min: f64,
    /// Upper bound of the first parameter (its unit).
    pub max: f64,
}

impl FreeVariable {
    /// Checks the definition against the starting material.
    pub fn validate(&self, start: &Material) -> Result<()> {
        let lead = *self.params.first().ok_or_else(|| {
            LabError::Calibration(format!("free variable '{}': 'params' is empty", self.name))
        })?;
        let log = lead.logarithmic();
        let low_ok = if log { self.min > 0.0 } else { self.min >= 0.0 };
        if !(low_ok && self.min.is_finite() && self.max.is_finite() && self.max > self.min) {
            return Err(LabError::Calibration(format!(
                "free variable '{}': bounds min = {:e}, max = {:e} must be finite with {} min < max",
                self.name,
                self.min,
                self.max,
                if log { "0 <" } else { "0 <=" }
            )));
        }
        for &p in &self.params {
            if p.logarithmic() != log {
                return Err(LabError::Calibration(format!(
                    "free variable '{}': {:?} cannot be tied to {:?} (one is searched linearly)",
                    self.name, p, lead
                )));
            }
            if log && p.get(start) <= 0.0 {
                return Err(LabError::Calibration(format!(
                    "free variable '{}': the starting value of {:?} is {:e}; tied parameters need a \
                     positive start to keep their ratio",
                    self.name,
                    p,
                    p.get(start)
                )));
            }
        }
        // Both bounds must give a valid material (e.g. a friction angle below pi/2), so that a
        // search never evaluates a material the engine refuses.
        for (bound, value) in [("min", self.min), ("max", self.max)] {
            let mut m = *start;
            self.apply(&mut m, start, value);
            m.validate().map_err(|e| {
                LabError::Calibration(format!(
                    "free variable '{}': bound {bound} = {value:e} gives an invalid material: {e}",
                    self.name
                ))
            })?;
        }
        Ok(())
    }

    /// The variable's value in `m` (its first parameter).
    pub fn value(&self, m: &Material) -> f64 {
        self.params[0].get(m)
    }

    /// Sets the variable to `value` in `m`, moving the tied parameters with it (ratios as in
    /// `start`; for linear parameters the offsets from the first one are kept).
    pub fn apply(&self, m: &mut Material, start: &Material, value: f64) {
        let lead = self.params[0];
        let lead_start = lead.get(start);
        for &p in &self.params {
            let v = if p == lead {
                value
            } else if p.logarithmic() {
                p.get(start) * (value / lead_start)
            } else {
                p.get(start) + (value - lead_start)
            };
            p.set(m, v);
        }
    }

    /// Search coordinate of a value: `ln(value)` or the value itself.
    pub fn to_coordinate(&self, value: f64) -> f64 {
        if self.params[0].logarithmic() {
            value.ln()
        } else {
            value
        }
    }

    /// Value of a search coordinate.
    pub fn from_coordinate(&self, z: f64) -> f64 {
        if self.params[0].logarithmic() {
            z.exp()
        } else {
            z
        }
    }

    /// Bounds in search coordinates.
    pub fn coordinate_bounds(&self) -> (f64, f64) {
        (self.to_coordinate(self.min), self.to_coordinate(self.max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tied_moduli_keep_their_ratio() {
        let mut start = Material::table2();
        start.bond.emod = 2.0 * start.contact.emod;
        let v = FreeVariable {
            name: "moduli".into(),
            params: vec![MicroParam::ContactModulus, MicroParam::BondModulus],
            min: 1e9,
            max: 1e13,
        };
        v.validate(&start).unwrap();
        let mut m = start;
        v.apply(&mut m, &start, 3.0 * start.contact.emod);
        assert_eq!(m.contact.emod, 3.0 * start.contact.emod);
        assert!((m.bond.emod / m.contact.emod - 2.0).abs() < 1e-12);
        assert!((v.from_coordinate(v.to_coordinate(5e11)) / 5e11 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_bounds_and_mixed_ties_are_refused() {
        let start = Material::table2();
        let mut v =
            FreeVariable { name: "s".into(), params: vec![MicroParam::TensileStrength], min: 0.0, max: 1e9 };
        assert!(v.validate(&start).unwrap_err().to_string().contains("min = 0"));
        v.min = 2e9;
        assert!(v.validate(&start).is_err());
        v.min = 1e6;
        v.params.push(MicroParam::FrictionAngle);
        assert!(v.validate(&start).unwrap_err().to_string().contains("cannot be tied"));
        v.params.clear();
        assert!(v.validate(&start).unwrap_err().to_string().contains("empty"));
    }

    #[test]
    fn names_follow_the_material_fields() {
        let p: MicroParam = serde_json::from_str("\"bond.tensile_strength\"").unwrap();
        assert_eq!(p, MicroParam::TensileStrength);
        assert!(serde_json::from_str::<MicroParam>("\"bond.strength\"").is_err());
    }
}
