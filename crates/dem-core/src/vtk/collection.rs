//! A ParaView `.pvd` collection: the time series of snapshots, one `DataSet` per part and
//! time, rewritten atomically after each snapshot so that a killed run leaves a valid file.
//! Serialisable, so a checkpoint can carry it and a resumed run extends it.

use super::polydata::Encoding;
use super::snapshot::{write_snapshot, Part};
use crate::error::Result;
use crate::world::World;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One snapshot in a collection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PvdEntry {
    /// Simulated time (s).
    pub time: f64,
    /// Step counter.
    pub step: u64,
    /// Snapshot stem; its parts are `<stem>_<part>.vtp` next to the `.pvd`.
    pub stem: String,
}

/// A named series of snapshots in one directory: `<dir>/<name>.pvd` plus the `.vtp` parts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VtkSeries {
    /// Directory of the `.pvd` and the parts.
    pub dir: PathBuf,
    /// Collection name (`<name>.pvd`).
    pub name: String,
    /// Array encoding.
    pub encoding: Encoding,
    /// Snapshots so far, in the order written.
    pub entries: Vec<PvdEntry>,
}

impl VtkSeries {
    /// An empty series; nothing is written until the first snapshot.
    pub fn new(dir: &Path, name: &str, encoding: Encoding) -> VtkSeries {
        VtkSeries { dir: dir.to_path_buf(), name: name.into(), encoding, entries: Vec::new() }
    }

    /// Path of the `.pvd` file.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.name))
    }

    /// Writes a snapshot `<stem>_<part>.vtp` of `world` and adds it to the collection (an
    /// entry with the same stem is replaced), then rewrites the `.pvd`.
    pub fn write(&mut self, world: &World, reference: Option<&[DVec2]>, stem: &str) -> Result<()> {
        std::fs::create_dir_all(&self.dir).map_err(|e| crate::CoreError::File {
            path: self.dir.display().to_string(),
            reason: e.to_string(),
        })?;
        write_snapshot(world, reference, &self.dir, stem, self.encoding)?;
        let clock = world.clock();
        let entry = PvdEntry { time: clock.time, step: clock.step, stem: stem.into() };
        match self.entries.iter_mut().find(|e| e.stem == stem) {
            Some(e) => *e = entry,
            None => self.entries.push(entry),
        }
        crate::files::write_atomic(&self.pvd_path(), self.to_xml().as_bytes())
    }

    /// The `.pvd` document: entries sorted by time (stable), one `DataSet` per part.
    pub fn to_xml(&self) -> String {
        let mut sorted: Vec<&PvdEntry> = self.entries.iter().collect();
        sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
        let mut out = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in sorted {
            for (k, part) in Part::ALL.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "    <DataSet timestep=\"{:?}\" group=\"{}\" part=\"{k}\" name=\"{}\" file=\"{}_{}.vtp\"/>",
                    e.time,
                    e.stem,
                    part.name(),
                    e.stem,
                    part.name()
                );
            }
        }
        out.push_str("  </Collection>\n</VTKFile>\n");
        out
    }
}
