//! The intact specimens of a pore study, one per seed, packed on first use (or reloaded from
//! `<cache>/specimens/seed<k>.json`) and shared by that seed's runs; planning a submission
//! or running a shard that needs no run of a seed never packs it.

use super::spec::PoreScale;
use dem_pack::{Assembly, PackSpec};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// The specimen of one seed, packed when a run first asks for it.
pub struct LazySpecimen {
    scale: PoreScale,
    seed: u64,
    dir: PathBuf,
    cell: OnceLock<Result<Arc<Assembly>, String>>,
}

impl LazySpecimen {
    /// The specimen of `seed` at `scale`, cached in `dir`; nothing is packed yet.
    pub fn new(scale: &PoreScale, seed: u64, dir: &Path) -> Arc<LazySpecimen> {
        Arc::new(LazySpecimen { scale: scale.clone(), seed, dir: dir.to_path_buf(), cell: OnceLock::new() })
    }

    /// Packs or reloads the specimen on the first call; later calls share it.
    pub fn get(&self) -> Result<Arc<Assembly>, String> {
        self.cell.get_or_init(|| specimen(&self.scale, self.seed, &self.dir).map(Arc::new)).clone()
    }
}

/// Packs (or reloads) the intact specimen of a seed. Concurrent shards may pack the same seed;
/// packing is deterministic and the file is written atomically, so any copy serves.
fn specimen(scale: &PoreScale, seed: u64, dir: &Path) -> Result<Assembly, String> {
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
    eprintln!("  packing specimen seed {seed} ...");
    let a = dem_pack::pack(&spec).map_err(|e| e.to_string())?;
    let r = &a.report;
    eprintln!(
        "  packed {} particles, {} bonds, porosity {:.4} in {:.1} s",
        r.particles, r.bonds, r.porosity, r.seconds
    );
    a.save(&path).map_err(|e| e.to_string())?;
    Ok(a)
}
