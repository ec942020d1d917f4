//! The request for one specimen: rectangle, radius distribution and resolution, target
//! porosity, isotropic stress, material, seed, and the iteration caps of each genesis stage.

use crate::error::{PackError, Result};
use crate::radii::RadiusDistribution;
use dem_core::Material;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Iteration caps and tolerances of the genesis stages (steps are engine time steps).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenesisControl {
    /// Area fraction of the initial random placement at reduced radii (-), in `[0.05, 0.5]`.
    pub initial_fraction: f64,
    /// Steps over which radii grow from the placement size to the final size.
    pub growth_steps: u64,
    /// Stop relaxing when the unbalanced-force ratio falls below this (-).
    pub equilibrium_ratio: f64,
    /// Largest number of steps of each relaxation stage.
    pub max_relax_steps: u64,
    /// Largest number of steps of the isotropic-stress servo.
    pub max_servo_steps: u64,
    /// Relative tolerance of the isotropic stress (-).
    pub stress_tolerance: f64,
    /// Largest number of floater-elimination rounds.
    pub max_floater_rounds: u32,
    /// Contact friction during genesis (-): 0 gives the densest packing; a little friction
    /// jams the disks at a lower density.
    pub friction: f64,
    /// Solid fraction added during expansion above the target (-): the disks are squeezed
    /// past jamming so that they rearrange into a denser packing before the isotropic stress
    /// is set by shrinking them back.
    pub overcompression: f64,
    /// Steps held at the overcompressed state before the isotropic stress is set.
    pub hold_steps: u64,
    /// Relax with FIRE (fast inertial relaxation) instead of damped dynamics in the hold,
    /// isotropic-stress and floater stages (denser, better-connected packings).
    pub fire: bool,
    /// Safety factor of the `Auto` time step in the expansion, isotropic-stress and floater
    /// stages (-), in `(0, 1]`; they only seek equilibrium, so only stability matters. The
    /// release and the specimen use the engine's default 0.8.
    #[serde(default = "default_timestep_safety")]
    pub timestep_safety: f64,
    /// Verlet skin of the genesis stages as a fraction of the smallest radius (-), in
    /// `(0, 2]`: twice the engine's 0.2, because the expansion moves the disks far and
    /// rebuilt the neighbour list every ~10 steps (0.4 made the paper specimen's genesis 15 %
    /// faster). The specimen gets the engine's default.
    #[serde(default = "default_genesis_skin")]
    pub skin_fraction: f64,
}

fn default_timestep_safety() -> f64 {
    1.0
}

fn default_genesis_skin() -> f64 {
    0.4
}

impl Default for GenesisControl {
    fn default() -> Self {
        GenesisControl {
            initial_fraction: 0.4,
            growth_steps: 1000,
            equilibrium_ratio: 1e-2,
            max_relax_steps: 10_000,
            max_servo_steps: 6000,
            stress_tolerance: 0.05,
            max_floater_rounds: 20,
            friction: 0.0,
            overcompression: 0.04,
            hold_steps: 1000,
            fire: true,
            timestep_safety: default_timestep_safety(),
            skin_fraction: default_genesis_skin(),
        }
    }
}

/// A specimen request. Defaults: the paper's 2 x 4 mm UCS specimen at Table 2 resolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackSpec {
    /// Specimen width (m).
    pub width: f64,
    /// Specimen height (m).
    pub height: f64,
    /// Smallest radius at resolution 1 (m); Table 2: 4.5 um.
    pub r_min: f64,
    /// Radius ratio `n = r_max / r_min` (-), `>= 1`; Table 2: 1.5.
    pub radius_ratio: f64,
    /// Radius distribution between `r_min` and `n r_min`.
    pub distribution: RadiusDistribution,
    /// Coarsening `F` multiplying every radius (-); 1 is the paper, 4 a ~16x coarser preview
    /// (larger is coarser). Files may call it `coarsening` or `resolution`; the field keeps
    /// its old name so that serialised specs, and the fingerprints made from them, stay the same.
    #[serde(alias = "coarsening")]
    pub resolution: f64,
    /// Target 2D porosity `1 - sum(pi R^2) / A` (-); Table 2: 0.16.
    pub porosity: f64,
    /// Isotropic stress installed before bonding (Pa, compression positive); ~1 % of UCS.
    pub isotropic_stress: f64,
    /// Micro-parameters (the contact friction is switched off during genesis).
    pub material: Material,
    /// Seed of the radius draw and placement.
    pub seed: u64,
    /// Stage caps and tolerances.
    pub control: GenesisControl,
}

impl Default for PackSpec {
    fn default() -> Self {
        PackSpec {
            width: 2e-3,
            height: 4e-3,
            r_min: 4.5e-6,
            radius_ratio: 1.5,
            distribution: RadiusDistribution::Uniform,
            resolution: 1.0,
            porosity: 0.16,
            isotropic_stress: 20e6,
            material: Material::table2(),
            seed: 1,
            control: GenesisControl::default(),
        }
    }
}

/// Largest number of particles a request may need (about 4 GB of state).
pub const MAX_PARTICLES: f64 = 2e7;

fn check(field: &'static str, value: f64, ok: bool, allowed: impl Into<String>) -> Result<()> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(PackError::InvalidParameter { field, value, allowed: allowed.into() })
    }
}

impl PackSpec {
    /// The 3.6 x 0.75 mm beam of the three-point bending and SENB tests.
    pub fn beam() -> PackSpec {
        PackSpec { width: 3.6e-3, height: 0.75e-3, ..PackSpec::default() }
    }

    /// Smallest radius at this resolution (m).
    pub fn r_min_scaled(&self) -> f64 {
        self.r_min * self.resolution
    }

    /// Largest radius at this resolution (m).
    pub fn r_max_scaled(&self) -> f64 {
        self.r_min * self.resolution * self.radius_ratio
    }

    /// Checks the request; unachievable requests are refused here rather than in a stage.
    pub fn validate(&self) -> Result<()> {
        check("width", self.width, self.width > 0.0, "> 0 m")?;
        check("height", self.height, self.height > 0.0, "> 0 m")?;
        check("r_min", self.r_min, self.r_min > 0.0, "> 0 m")?;
        check("radius_ratio", self.radius_ratio, self.radius_ratio >= 1.0, ">= 1 (r_max / r_min)")?;
        check("resolution", self.resolution, self.resolution > 0.0, "> 0")?;
        // Dense random disk packings jam near 1 - 0.84 = 0.16 (frictionless, polydisperse);
        // much below ~0.1 is out of reach without heavy overlap.
        check("porosity", self.porosity, (0.1..0.6).contains(&self.porosity), "in [0.1, 0.6)")?;
        check("isotropic_stress", self.isotropic_stress, self.isotropic_stress >= 0.0, ">= 0 Pa")?;
        let d = 2.0 * self.r_max_scaled();
        let small = self.width.min(self.height);
        check(
            "width/height",
            small,
            small >= 5.0 * d,
            format!(">= 5 largest particle diameters ({:e} m)", 5.0 * d),
        )?;
        // Upper bound of the particle count (every disk at the smallest radius): a request
        // that cannot fit in memory is refused here, not by an allocation failure.
        let count = self.width * self.height * (1.0 - self.porosity) / (PI * self.r_min_scaled().powi(2));
        check(
            "particle_count",
            count,
            count <= MAX_PARTICLES,
            format!(
                "<= {MAX_PARTICLES:e} (width x height x (1 - porosity) / (pi r_min^2) at this resolution)"
            ),
        )?;
        let c = &self.control;
        check(
            "control.initial_fraction",
            c.initial_fraction,
            (0.05..=0.5).contains(&c.initial_fraction),
            "in [0.05, 0.5]",
        )?;
        check("control.equilibrium_ratio", c.equilibrium_ratio, c.equilibrium_ratio > 0.0, "> 0")?;
        check("control.stress_tolerance", c.stress_tolerance, c.stress_tolerance > 0.0, "> 0")?;
        check(
            "control.overcompression",
            c.overcompression,
            (0.0..=0.15).contains(&c.overcompression),
            "in [0, 0.15]",
        )?;
        check("control.friction", c.friction, c.friction >= 0.0, ">= 0")?;
        check("control.growth_steps", c.growth_steps as f64, c.growth_steps >= 10, ">= 10")?;
        check(
            "control.timestep_safety",
            c.timestep_safety,
            c.timestep_safety > 0.0 && c.timestep_safety <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "control.skin_fraction",
            c.skin_fraction,
            c.skin_fraction > 0.0 && c.skin_fraction <= 2.0,
            "in (0, 2]",
        )?;
        self.material.validate().map_err(|e| PackError::Engine { stage: "validate", source: e })?;
        Ok(())
    }
}
