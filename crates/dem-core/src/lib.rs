//! # dem-core
//!
//! A 2D bonded-particle discrete element engine in the style of PFC2D: disks with linear
//! contacts (paper eq 4) and linear parallel bonds (eqs 5-8), rigid segment walls,
//! central-difference integration with local or viscous damping (eqs 1-2), an automatic
//! critical time step, a Verlet-skin cell hash, and deterministic parallel stepping: the same
//! input gives bit-identical results for any number of rayon threads.
//!
//! Units are SI throughout (m, kg, s, N, Pa). Disks are slabs of out-of-plane thickness `t`
//! ([`WorldConfig::thickness`], 1 m by default as in PFC2D): forces, moments, stiffnesses and
//! energies are those of the slab (N, N m, N/m, J), so at the default they are per metre of
//! thickness; stresses and motion do not depend on `t`.
//!
//! The state lives in a serialisable [`World`]; a [`Stepper`] holds scratch buffers and
//! advances it. A reloaded [`World`] continues bit-identically.
//!
//! ```
//! use dem_core::{DVec2, DampingParams, Material, Stepper, World, WorldConfig};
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
//!
//! # Where things are
//!
//! Each public type has one path. The state and its parts are at the crate root, with
//! [`Rect`], the rectangle every crate uses; a public module holds a law or a tool: its
//! functions and the types of their inputs and results (e.g. [`bond::BondSection`],
//! [`contact::ContactStiffness`], [`measure::Tensor2`], [`vtk::Encoding`]).
//!
//! | where | what it holds |
//! |---|---|
//! | [`World`], [`WorldConfig`], [`Clock`], [`Energies`] | the whole serialisable state; building it (particles, bonds, walls), checkpoints |
//! | [`Stepper`], [`StageTimes`] | one step (rebuild, interactions, gather, walls, integrate), stage timings |
//! | [`Material`], [`ContactParams`], [`BondParams`], [`DampingParams`] | micro-parameters with `validate()` |
//! | [`Particles`], [`Fixity`], [`Pair`], [`Wall`], [`WallContact`] | struct-of-arrays disks, the pair list with contact history, rigid segment walls |
//! | [`Bond`], [`BreakEvent`], [`BreakMode`] | a bond's force state; the microcrack of a broken bond |
//! | [`Rect`] | an axis-aligned rectangle: a specimen's box, a measuring region |
//! | [`TimeStep`], [`Fire`], [`CoreError`] | the time-step rule (PFC's stiffness estimate), the FIRE minimiser, errors (field, value, range; step, particle) |
//! | [`contact`] | the linear contact law (eq 4) and the deformability stiffness `kn = A E* / L` |
//! | [`bond`] | the linear parallel bond (eqs 5-8): its section, update and failure |
//! | [`kinematics`] | contact frames and relative motion, shared by both laws |
//! | [`bonded_lattice`], [`LatticeSpec`], [`shake`] | a bonded block on a jittered triangular lattice (benchmarks, examples, tests) |
//! | [`grid`] | the cell hash |
//! | [`measure`], [`particle_stress`], [`contact_forces`] | average stress of a region, fabric, coordination, unbalanced force; [`measure::Tensor2`]; per-particle stress; contact forces |
//! | [`vtk`], [`files`] | ParaView snapshots; atomic, checksummed files |
//!
//! Inside, the step pipeline has one module per stage: the pair loop (`interactions`, its
//! scalar and AVX2 loops side by side) and the integration (`integration`, likewise).
#![warn(missing_docs)]

pub mod bond;
mod bond_record;
pub mod contact;
pub mod contact_forces;
mod error;
pub mod files;
mod fire;
pub mod grid;
pub(crate) mod integration;
pub(crate) mod interactions;
pub mod kinematics;
#[cfg(target_arch = "x86_64")]
mod lanes;
mod lattice;
pub mod measure;
mod pairs;
pub(crate) mod par;
mod params;
pub mod particle_stress;
mod particles;
mod rect;
mod stepper;
mod timestep;
pub mod vtk;
mod wall;
mod world;

pub use bond_record::{Bond, BreakEvent, BreakMode};
pub use error::{CoreError, Result};
pub use fire::Fire;
pub use glam::DVec2;
pub use lattice::{bonded_lattice, shake, LatticeSpec};
pub use pairs::Pair;
pub use params::{BondParams, ContactParams, DampingParams, Material};
pub use particles::{Fixity, Particles};
pub use rect::Rect;
pub use stepper::{StageTimes, Stepper};
pub use timestep::TimeStep;
pub use wall::{Wall, WallContact};
pub use world::{Clock, Energies, World, WorldConfig};

/// The README's examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
