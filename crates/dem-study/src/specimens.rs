//! The intact specimens of a pore study, one per seed, packed on first use (or reloaded from
//! `<cache>/specimens/seed<k>.json`) and shared by that seed's runs; planning a submission
//! or running a shard that needs no run of a seed never packs it.

use crate::events::ObserverHandle;
use crate::recipe::SpecimenRecipe;
use crate::spec::PoreScale;
use crate::specimen_material::SpecimenMaterial;
use dem_pack::{Assembly, PackSpec};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The specimen of one seed, packed when a run first asks for it.
pub struct LazySpecimen {
    scale: PoreScale,
    material: Option<SpecimenMaterial>,
    seed: u64,
    dir: PathBuf,
    observer: ObserverHandle,
    cell: OnceLock<Result<Arc<Assembly>, Arc<crate::StudyError>>>,
}

impl LazySpecimen {
    /// The specimen of `seed` at `scale` of `material` (`None`: Table 2), cached in `dir`;
    /// nothing is packed yet.
    pub fn new(
        scale: &PoreScale,
        material: Option<SpecimenMaterial>,
        seed: u64,
        dir: &Path,
    ) -> Arc<LazySpecimen> {
        Self::observed(scale, material, seed, dir, ObserverHandle::default())
    }

    /// As [`LazySpecimen::new`], telling `observer` when it packs.
    pub fn observed(
        scale: &PoreScale,
        material: Option<SpecimenMaterial>,
        seed: u64,
        dir: &Path,
        observer: ObserverHandle,
    ) -> Arc<LazySpecimen> {
        Arc::new(LazySpecimen {
            scale: scale.clone(),
            material,
            seed,
            dir: dir.to_path_buf(),
            observer,
            cell: OnceLock::new(),
        })
    }

    /// Packs or reloads the specimen on the first call; later calls share it.
    pub fn get(&self) -> Result<Arc<Assembly>, crate::StudyError> {
        self.cell
            .get_or_init(|| {
                specimen(&self.scale, self.material.as_ref(), self.seed, &self.dir, &self.observer)
                    .map(Arc::new)
                    .map_err(Arc::new)
            })
            .clone()
            // Every run of the seed sees the packing's failure, in words.
            .map_err(|e| crate::StudyError::Failed(e.to_string()))
    }
}

/// Packs (or reloads) the intact specimen of a seed. Concurrent shards may pack the same seed;
/// packing is deterministic and the file is written atomically, so any copy serves.
fn specimen(
    scale: &PoreScale,
    material: Option<&SpecimenMaterial>,
    seed: u64,
    dir: &Path,
    observer: &ObserverHandle,
) -> Result<Assembly, crate::StudyError> {
    let path = dir.join(format!("seed{seed}.json"));
    if let Ok(a) = Assembly::load(&path) {
        return Ok(a);
    }
    let spec = PackSpec {
        width: scale.specimen.width,
        height: scale.specimen.height,
        resolution: scale.specimen.resolution,
        seed,
        ..PackSpec::default()
    };
    observer.note(format!("  packing specimen seed {seed} ..."));
    let recipe = SpecimenRecipe::intact(material.copied().unwrap_or_else(SpecimenMaterial::table2), spec);
    let (a, added) = recipe.pack().map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let r = &a.report;
    observer.note(format!(
        "  packed {} particles, {} bonds, porosity {:.4} in {:.1} s",
        r.particles, r.bonds, r.porosity, r.seconds
    ));
    if material.is_some_and(|m| m.genesis.is_some()) {
        observer.note(format!(
            "  packed with the genesis material, then given the study's ({added} bonds added)"
        ));
    }
    a.save(&path).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::SpecimenSpec;

    #[test]
    fn the_study_material_reaches_the_specimen_packed_with_its_genesis() {
        let scale = PoreScale {
            specimen: SpecimenSpec { width: 1e-3, height: 2e-3, resolution: 8.0 },
            seeds: vec![1],
            count_scale: 0.25,
            counts: vec![10],
            b2_um: vec![40.0],
            platen_speed: None,
            material: None,
            records: false,
            static_check: false,
        };
        let file = crate::project_root().join("studies/fig11.json");
        let cal = crate::material::resolve(Some("calibrated"), &file).unwrap().unwrap();
        let dir = std::env::temp_dir().join(format!("xtask-specimens-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for sub in ["table2", "cal"] {
            std::fs::create_dir_all(dir.join(sub)).unwrap();
        }
        let plain = LazySpecimen::new(&scale, None, 1, &dir.join("table2")).get().unwrap();
        let given = LazySpecimen::new(&scale, Some(cal), 1, &dir.join("cal")).get().unwrap();
        // Same genesis (Table 2), so the same disks; then the set's parameters, and the
        // further pairs within its larger bond gap bonded.
        assert_eq!(plain.world.particles().len(), given.world.particles().len());
        assert_eq!(plain.world.material().bond, dem_core::Material::table2().bond);
        assert_eq!(given.world.material().bond, cal.material.bond);
        assert_eq!(given.world.material().contact, cal.material.contact);
        assert!(given.world.bonds().len() > plain.world.bonds().len());
        // The reloaded specimen is the one packed.
        let again = LazySpecimen::new(&scale, Some(cal), 1, &dir.join("cal")).get().unwrap();
        assert_eq!(again.world.bonds().len(), given.world.bonds().len());
        assert_eq!(again.world.material(), given.world.material());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
