//! ParaView output: VTK XML PolyData (`.vtp`) snapshots of a [`World`](crate::World)
//! (particles, intact bonds, cracks, walls; ASCII or inline base64) and `.pvd` collections
//! for time series. Written without external crates; see `docs/io.md` for the arrays.

mod base64;
mod collection;
mod polydata;
mod snapshot;

pub use collection::{PvdEntry, VtkSeries};
pub use polydata::{DataArray, Encoding, PolyData, Values};
pub use snapshot::{part_path, write_snapshot, Part};
