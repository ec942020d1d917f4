//! A packed, bonded specimen: the world, the specimen rectangle and the genesis report,
//! saved and loaded as JSON (every `f64` round-trips exactly).

use crate::error::{PackError, Result};
use dem_core::files::{is_sealed, read_text, seal, unseal, write_atomic_shared};
use dem_core::Material;
use dem_core::{CoreError, Rect, World};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What one genesis stage did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// Stage name.
    pub name: String,
    /// Engine steps taken.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Why the stage stopped (goal reached or cap hit).
    pub stop: String,
    /// Unbalanced-force ratio at the end of the stage.
    pub unbalanced_ratio: f64,
}

/// Figures of a finished genesis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisReport {
    /// Number of particles.
    pub particles: usize,
    /// Number of parallel bonds installed.
    pub bonds: usize,
    /// Achieved porosity `1 - sum(pi R^2) / A` over the specimen rectangle.
    pub porosity: f64,
    /// Mean contacts per particle (overlapping ball-ball contacts), `2 Nc / N`.
    pub coordination_contacts: f64,
    /// Mean bonds per particle, `2 Nb / N`.
    pub bonds_per_particle: f64,
    /// Fraction of particles with fewer than 3 bondable neighbours (particles or vessel walls
    /// within the bond gap) when bonds were installed.
    pub floater_fraction: f64,
    /// Fabric anisotropy `lambda_max - lambda_min` of contact and bond normals.
    pub fabric_anisotropy: f64,
    /// Mean stress installed before bonding (Pa, compression positive).
    pub installed_stress_pa: f64,
    /// Residual mean stress of the released, bonded specimen (Pa, tension positive).
    pub residual_mean_stress_pa: f64,
    /// Smallest and largest radius (m).
    pub radius_range: (f64, f64),
    /// Total wall-clock seconds.
    pub seconds: f64,
    /// The seed.
    pub seed: u64,
    /// Resolution factor.
    pub resolution: f64,
    /// Per-stage figures.
    pub stages: Vec<StageReport>,
}

/// A bonded specimen ready for a virtual test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Assembly {
    /// Particles, bonds and their state (walls removed).
    pub world: World,
    /// The specimen rectangle (the vessel when bonds were installed).
    pub specimen: Rect,
    /// Genesis figures.
    pub report: GenesisReport,
}

/// Format name of sealed assembly files.
pub const ASSEMBLY_FORMAT: &str = "ceramdem-assembly";
/// Version of the assembly file format.
pub const ASSEMBLY_VERSION: u32 = 1;

impl Assembly {
    /// A specimen from a world built elsewhere (one's own positions, radii and bonds): the
    /// specimen rectangle `specimen` (m) and the resolution factor the material's bond gap
    /// is scaled by (1 for the paper's radii). The report is measured from the world as it
    /// is: porosity over `specimen`, contacts of its current pair list (none for a world
    /// never stepped), bonds per particle, and as floaters the particles with fewer than 3
    /// intact bonds; no genesis stages, seed 0. An error for a world with walls (the tests
    /// add their own platens), without particles, with a particle centre outside
    /// `specimen`, or for a resolution factor that is not positive.
    pub fn from_world(world: World, specimen: Rect, resolution: f64) -> Result<Assembly> {
        let invalid = |field: &'static str, value: f64, allowed: &str| PackError::InvalidParameter {
            field,
            value,
            allowed: allowed.to_string(),
        };
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(invalid("resolution", resolution, "> 0 (the factor the radii were multiplied by)"));
        }
        if !world.walls().is_empty() {
            return Err(invalid(
                "world.walls",
                world.walls().len() as f64,
                "0 (a specimen's world has no walls: the tests add their own platens)",
            ));
        }
        let p = world.particles();
        if p.is_empty() {
            return Err(invalid("world.particles", 0.0, ">= 1"));
        }
        if let Some(k) = (0..p.len()).find(|&k| !specimen.contains(p.pos()[k])) {
            return Err(invalid("particle centre index", k as f64, "centres inside the specimen rectangle"));
        }
        let n = p.len() as f64;
        let mut bonds_of = vec![0u32; p.len()];
        for b in world.bonds().iter().filter(|b| !b.broken) {
            bonds_of[b.i as usize] += 1;
            bonds_of[b.j as usize] += 1;
        }
        let contacts: u32 = dem_core::measure::contacts_per_particle(&world).iter().sum();
        let report = GenesisReport {
            particles: p.len(),
            bonds: world.intact_bonds(),
            porosity: 1.0 - p.solid_area() / specimen.area(),
            coordination_contacts: contacts as f64 / n,
            bonds_per_particle: 2.0 * world.intact_bonds() as f64 / n,
            floater_fraction: bonds_of.iter().filter(|&&b| b < 3).count() as f64 / n,
            fabric_anisotropy: dem_core::measure::fabric(&world, true).anisotropy,
            installed_stress_pa: 0.0,
            residual_mean_stress_pa: dem_core::measure::average_stress(&world, &specimen).mean(),
            radius_range: (p.min_radius(), p.max_radius()),
            seconds: 0.0,
            seed: 0,
            resolution,
            stages: Vec::new(),
        };
        Ok(Assembly { world, specimen, report })
    }

    /// Gives the specimen another material (the micro-parameters of a calibration, say),
    /// keeping its strains (`World::set_material_keeping_strains`). `material.bond_gap` is at
    /// resolution 1, like a [`crate::PackSpec`]'s: scaled by the specimen's resolution, a gap
    /// larger than the one the genesis bonded with bonds, without load, the further pairs it
    /// reaches; a smaller one is an error (bonds are not removed). Returns the bonds added.
    pub fn apply_material(&mut self, material: Material) -> Result<usize> {
        let genesis_gap = self.world.material().bond_gap;
        let gap = material.bond_gap * self.report.resolution;
        if gap < genesis_gap * (1.0 - 1e-9) || !gap.is_finite() {
            return Err(PackError::InvalidParameter {
                field: "material.bond_gap",
                value: material.bond_gap,
                allowed: format!(
                    ">= {:e} m, the gap the specimen was bonded with (bonds are added, not removed)",
                    genesis_gap / self.report.resolution
                ),
            });
        }
        let mut m = material;
        m.bond_gap = gap.max(genesis_gap);
        let stage = "apply material";
        self.world.set_material_keeping_strains(m).map_err(|source| PackError::Engine { stage, source })?;
        Ok(if gap > genesis_gap { self.world.install_bonds() } else { 0 })
    }

    /// Writes the assembly atomically (temporary file, flush, rename) as a sealed file: a
    /// header line with the payload's length and checksum, then the JSON.
    pub fn save(&self, path: &Path) -> Result<()> {
        let err = |e: String| PackError::File { path: path.display().to_string(), reason: e };
        let text = serde_json::to_string(self).map_err(|e| err(e.to_string()))?;
        let sealed = seal(ASSEMBLY_FORMAT, ASSEMBLY_VERSION, &text);
        // Several cluster shards may save the same specimen at once.
        write_atomic_shared(path, sealed.as_bytes()).map_err(|e| err(reason(e)))
    }

    /// Reads an assembly written by [`Assembly::save`] (or a plain-JSON assembly of earlier
    /// versions). A missing, truncated, corrupted or inconsistent file gives an error naming
    /// the file and the problem.
    pub fn load(path: &Path) -> Result<Assembly> {
        let text = read_text(path)
            .map_err(|e| PackError::File { path: path.display().to_string(), reason: reason(e) })?;
        Assembly::from_text(&text, path)
    }

    /// Reads an assembly from the text of a file as [`Assembly::load`] does (sealed, or plain
    /// JSON of earlier versions), without touching the disk; `path` only names the source in
    /// the errors.
    pub fn from_text(text: &str, path: &Path) -> Result<Assembly> {
        let err = |e: String| PackError::File { path: path.display().to_string(), reason: e };
        let json = if is_sealed(text) {
            unseal(path, text, ASSEMBLY_FORMAT, ASSEMBLY_VERSION).map_err(|e| err(reason(e)))?
        } else {
            text
        };
        let a: Assembly = serde_json::from_str(json).map_err(|e| err(format!("unreadable assembly: {e}")))?;
        a.world.check().map_err(|e| err(format!("inconsistent world: {e}")))?;
        Ok(a)
    }
}

/// The reason of a file error without the path (the caller's error names it).
fn reason(e: CoreError) -> String {
    match e {
        CoreError::File { reason, .. } => reason,
        other => other.to_string(),
    }
}
