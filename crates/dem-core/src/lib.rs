//! # dem-core
//!
//! A 2D bonded-particle discrete element engine in the style of PFC2D: disks with linear
//! contacts (paper eq 4) and linear parallel bonds (eqs 5-8), rigid segment walls,
//! central-difference integration with local or viscous damping (eqs 1-2), an automatic
//! critical time step, a Verlet-skin cell hash, and deterministic parallel stepping: the same
//! input gives bit-identical results for any number of rayon threads.
//!
//! Units are SI throughout (m, kg, s, N, Pa); disks have out-of-plane thickness `t`
//! (1 m by default, as PFC2D), so forces are per unit thickness.
//!
//! The state lives in a serialisable [`World`]; a [`Stepper`] holds scratch buffers and
//! advances it. A reloaded [`World`] continues bit-identically.
//!
//! ```
//! use dem_core::{DampingParams, Material, Stepper, World, WorldConfig};
//! use glam::DVec2;
//!
//! // Two touching SiC grains (Table 2 micro-parameters), bonded, pulled apart slowly.
//! let mut world = World::new(Material::table2(), WorldConfig {
//!     damping: DampingParams::NONE,
//!     ..WorldConfig::default()
//! })?;
//! let r = 5e-6;
//! let a = world.add_particle(DVec2::new(0.0, 0.0), r)?;
//! let b = world.add_particle(DVec2::new(2.0 * r, 0.0), r)?;
//! assert_eq!(world.install_bonds(), 1);
//! world.set_velocity(b as usize, DVec2::new(0.01, 0.0))?;
//!
//! let mut stepper = Stepper::new();
//! stepper.run(&mut world, 100)?;
//! let bond = world.bonds()[0];
//! assert!(bond.normal > 0.0, "an opening bond carries tension");
//! assert!(world.particles().vel()[a as usize].x > 0.0, "and pulls the other grain along");
//! # Ok::<(), dem_core::CoreError>(())
//! ```
#![warn(missing_docs)]

pub mod bond;
pub mod contact;
pub mod error;
pub mod files;
pub mod fire;
pub mod grid;
pub mod integrate;
pub mod kinematics;
pub mod measure;
pub mod pairs;
pub mod par;
pub mod params;
pub mod particle_stress;
pub mod particles;
pub mod stepper;
pub mod timestep;
pub mod vtk;
pub mod wall;
pub mod world;

pub use bond::{Bond, BondSection, BreakEvent, BreakMode};
pub use error::{CoreError, Result};
pub use fire::Fire;
pub use glam::DVec2;
pub use measure::Rect;
pub use params::{BondParams, ContactParams, DampingParams, Material};
pub use particles::{Fixity, Particles};
pub use stepper::{StageTimes, Stepper};
pub use timestep::TimeStep;
pub use wall::Wall;
pub use world::{Clock, Energies, World, WorldConfig};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
