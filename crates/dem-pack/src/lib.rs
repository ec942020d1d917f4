//! # dem-pack
//!
//! Dense polydisperse bonded specimens for `dem-core`, made the way PFC's bonded-material
//! genesis makes them (Potyondy & Cundall 2004): random placement in a vessel, radius
//! expansion to the target porosity, isotropic stress, floater elimination, parallel bonds,
//! release. The result is an [`Assembly`] with a [`GenesisReport`].
//!
//! ```
//! use dem_pack::{pack, PackSpec};
//!
//! // A coarse 0.5 x 0.5 mm block (resolution 4: radii 18-27 um): ~250 disks.
//! let spec = PackSpec { width: 0.5e-3, height: 0.5e-3, resolution: 4.0, ..PackSpec::default() };
//! let a = pack(&spec)?;
//! // A small block in a rigid vessel is looser than the bulk (wall layer).
//! assert!(a.report.porosity > 0.15 && a.report.porosity < 0.2);
//! assert!(a.report.bonds > a.report.particles);
//! # Ok::<(), dem_pack::PackError>(())
//! ```
#![warn(missing_docs)]

pub mod assembly;
pub mod error;
pub mod genesis;
pub mod lammps;
pub mod place;
pub mod radii;
pub mod spec;

pub use assembly::{Assembly, GenesisReport, StageReport};
pub use error::{PackError, Result};
pub use genesis::{pack, pack_with_progress};
pub use lammps::{lammps_data, write_lammps_data};
pub use radii::RadiusDistribution;
pub use spec::{GenesisControl, PackSpec};
