//! # dem-defects
//!
//! Random elliptical pores carved into bonded-particle specimens, after the paper's sections
//! 3.1-3.2 (eqs 9-13, Tables 3-4):
//!
//! - [`Ellipse`]: a pore, with point membership by eqs 11-12, extents and a conservative
//!   proximity test;
//! - [`PoreSpec`]: `N` equal pores of aspect ratio `Ar = b/a`, by size or by content `p`,
//!   with `p` (eq 9), `q` (eq 13), density `3p + q` and eq 10's equal-content sizes;
//! - [`table4()`]: the paper's Table 4 (`Ar = 0.5`, `A = 8 mm^2`);
//! - [`place()`]: seeded random placement with explicit [`OverlapPolicy`] and
//!   [`BoundaryPolicy`] (the paper states neither);
//! - [`carve()`]: deletes the particles whose centres lie in a pore and returns a
//!   [`CarveReport`] of nominal `p`, `q` and the solid area actually removed;
//! - [`union_area()`]: the area covered by overlapping pores.
//!
//! Units are SI (m, m^2). Every input is validated; errors ([`DefectError`]) name the field,
//! the value and the allowed range.
//!
//! ```
//! use dem_core::{DVec2, Material, World, WorldConfig};
//! use dem_defects::{carve, place, BoundaryPolicy, OverlapPolicy, Placement, PoreSpec, Rect};
//!
//! // A 0.4 mm x 0.4 mm square packing of 5 um disks.
//! let (r, n) = (5e-6, 40);
//! let mut world = World::new(Material::table2(), WorldConfig::default())?;
//! for i in 0..n {
//!     for j in 0..n {
//!         world.add_particle(DVec2::new((2 * i + 1) as f64 * r, (2 * j + 1) as f64 * r), r)?;
//!     }
//! }
//! world.install_bonds();
//! let specimen = Rect::from_size(2.0 * r * n as f64, 2.0 * r * n as f64)?;
//!
//! // Three 40 um x 20 um pores, fully inside and at least one particle diameter apart.
//! let spec = PoreSpec::new(3, 0.5, 20e-6)?;
//! let placement = Placement::new(specimen)
//!     .with_overlap(OverlapPolicy::Reject { min_gap: 2.0 * r })
//!     .with_boundary(BoundaryPolicy::FullyInside);
//! let pores = place(&spec, &placement, 42)?;
//! let report = carve(&mut world, &pores, specimen.area())?;
//!
//! assert_eq!(report.pore_count, 3);
//! assert!((report.content - 3.0 * spec.pore_area() / specimen.area()).abs() < 1e-12);
//! assert_eq!(report.overlapping_pairs, 0);
//! assert_eq!(world.particles().len(), n * n - report.removed_particles);
//! # Ok::<(), dem_defects::DefectError>(())
//! ```
#![warn(missing_docs)]

pub mod carve;
pub mod ellipse;
pub mod error;
pub mod place;
pub mod poreset;
pub mod table4;
pub mod union;

pub use carve::{carve, carve_mask, CarveReport};
pub use dem_core::Rect;
pub use ellipse::Ellipse;
pub use error::{DefectError, Result};
pub use place::{place, BoundaryPolicy, OverlapPolicy, Placement};
pub use poreset::{equal_content_semi_minor, PoreSpec};
pub use table4::{table4, Table4Row};
pub use union::{overlapping_pairs, union_area};
