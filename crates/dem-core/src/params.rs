//! Parameter sets of the contact law, the parallel bond and the damping, as explicit
//! `Copy + serde` structs with SI units per field and a `validate()` each.
//! [`Material::table2`] gives the paper's Table 2 micro-parameters.

use crate::error::{in_range, non_negative, positive, Result};
use serde::{Deserialize, Serialize};

/// Linear contact law (paper eq 4) with optional dashpots; stiffness by the deformability
/// method (`kn = A E* / L`, `ks = kn / kappa*`), see `docs/model.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// Effective modulus `E*` (Pa).
    pub emod: f64,
    /// Normal-to-shear stiffness ratio `kappa*` (-).
    pub kratio: f64,
    /// Coulomb friction coefficient `mu` (-).
    pub friction: f64,
    /// Normal critical damping ratio `beta_n` of the dashpot (-), 0 = off.
    pub damp_normal: f64,
    /// Shear critical damping ratio `beta_s` of the dashpot (-), 0 = off.
    pub damp_shear: f64,
}

impl ContactParams {
    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        positive("contact.emod", self.emod)?;
        positive("contact.kratio", self.kratio)?;
        non_negative("contact.friction", self.friction)?;
        in_range("contact.damp_normal", self.damp_normal, 0.0, 1.0, "in [0, 1]")?;
        in_range("contact.damp_shear", self.damp_shear, 0.0, 1.0, "in [0, 1]")?;
        Ok(())
    }
}

/// Linear parallel bond (paper eqs 5-8), PFC's `pb_*` properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondParams {
    /// Bond effective modulus `Ebar*` (Pa); `kn_bar = Ebar* / (R1 + R2)` (Pa/m).
    pub emod: f64,
    /// Bond normal-to-shear stiffness ratio `kappabar*` (-).
    pub kratio: f64,
    /// Tensile strength `sigma_c` (Pa).
    pub tensile_strength: f64,
    /// Cohesion `c` (Pa) of the shear strength `tau_c = c - sigma_n tan(phi)`.
    pub cohesion: f64,
    /// Friction angle `phi` (rad) of the shear strength, in `[0, pi/2)`.
    pub friction_angle: f64,
    /// Radius multiplier `lambda`: `Rbar = lambda min(R1, R2)` (-).
    pub radius_multiplier: f64,
    /// Moment-contribution factor `beta` of the peak normal stress (eq 8), in `[0, 1]`.
    pub moment_factor: f64,
}

impl BondParams {
    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        positive("bond.emod", self.emod)?;
        positive("bond.kratio", self.kratio)?;
        non_negative("bond.tensile_strength", self.tensile_strength)?;
        non_negative("bond.cohesion", self.cohesion)?;
        in_range(
            "bond.friction_angle",
            self.friction_angle,
            0.0,
            std::f64::consts::FRAC_PI_2 - 1e-12,
            "in [0, pi/2) rad",
        )?;
        positive("bond.radius_multiplier", self.radius_multiplier)?;
        in_range("bond.moment_factor", self.moment_factor, 0.0, 1.0, "in [0, 1]")?;
        Ok(())
    }
}

/// Damping of the equations of motion (eqs 1-2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingParams {
    /// Local non-viscous (Cundall) damping `alpha` in `[0, 1)`: `F_d = -alpha |F| sign(v)` per
    /// component. PFC's quasi-static default is 0.7.
    pub local: f64,
    /// Global viscous damping rate `beta_g` (1/s), mass proportional: `F_d = -beta_g m v`,
    /// `M_d = -beta_g I omega` (eq 1-2 with the paper's coefficient equal to `beta_g m`).
    pub viscous: f64,
}

impl DampingParams {
    /// No damping at all.
    pub const NONE: DampingParams = DampingParams { local: 0.0, viscous: 0.0 };
    /// PFC's quasi-static choice: local damping 0.7, no viscous damping.
    pub const QUASI_STATIC: DampingParams = DampingParams { local: 0.7, viscous: 0.0 };

    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        in_range("damping.local", self.local, 0.0, 1.0 - 1e-12, "in [0, 1)")?;
        non_negative("damping.viscous", self.viscous)?;
        Ok(())
    }
}

/// A complete bonded-particle material: grain density, contact law and parallel bond.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Grain density `rho` (kg/m^3).
    pub density: f64,
    /// Linear contact law.
    pub contact: ContactParams,
    /// Linear parallel bond.
    pub bond: BondParams,
    /// Largest surface gap at which a bond is installed, `g` (m).
    pub bond_gap: f64,
}

impl Material {
    /// The paper's Table 2 micro-parameters for SiC, with `phi = 0` (not given in the paper),
    /// `lambda = 1`, `beta = 1`, and the shear strength printed as "50e8" read as 5.0e9 Pa.
    pub fn table2() -> Material {
        Material {
            density: 2600.0,
            contact: ContactParams {
                emod: 211e9,
                kratio: 1.21,
                friction: 0.7,
                damp_normal: 0.0,
                damp_shear: 0.0,
            },
            bond: BondParams {
                emod: 211e9,
                kratio: 1.21,
                tensile_strength: 7.8e8,
                cohesion: 50e8,
                friction_angle: 0.0,
                radius_multiplier: 1.0,
                moment_factor: 1.0,
            },
            bond_gap: 2e-7,
        }
    }

    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        positive("material.density", self.density)?;
        self.contact.validate()?;
        self.bond.validate()?;
        non_negative("material.bond_gap", self.bond_gap)?;
        Ok(())
    }
}
