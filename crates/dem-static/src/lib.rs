//! # dem-static
//!
//! The small-strain static response of a [`dem_core::World`]'s bonded-particle network,
//! without time stepping. Each intact parallel bond (paper eqs 5-7) contributes its normal
//! `kn_bar A`, shear `ks_bar A` and bending `kn_bar I` springs, each contact (eq 4) its `kn`
//! and, while it sticks, `ks`, all linearised at the world's geometry: for the pair frame
//! (normal `n`, tangent `t`, lever arms `a_i`, `a_j` of [`dem_core::kinematics::PairFrame`])
//! the deformations are
//!
//! - `e_n = (u_j - u_i) . n` (opening),
//! - `e_s = (u_j - u_i) . t - a_i th_i - a_j th_j` (shear at the contact point),
//! - `e_r = th_j - th_i` (relative rotation),
//!
//! the increments that dem-core's stepper integrates, so the tangent stiffness is
//! `K = sum B^T diag(k) B` over the links. The frame is held at the world's geometry (no
//! geometric stiffness of the pre-stress, a term of relative size `F / (k d)`).
//!
//! Walls are bodies with a prescribed displacement, fixities and `held` degrees of freedom
//! keep zero displacement. The system is solved by faer's sparse Cholesky factorisation
//! (symbolic analysis once per run, a numeric factorisation per solve, sequential, so the
//! result does not depend on the thread count). With [`ContactMode::ActiveSet`] each load
//! step repeats the solve with the contact states updated until they settle: a contact
//! whose normal force would turn tensile opens, a gap that would overlap closes, and a
//! contact whose shear force would exceed `mu Fn` slides (its shear force held at `mu Fn`,
//! without shear stiffness). A state changes only when its condition holds by more than
//! [`StaticOptions::tolerance`] x the largest contact normal force (a sliding contact whose
//! shear falls below the limit sticks at once), and from the second load step on the states
//! start from a prediction extrapolated from the last step. [`ContactMode::InitialTangent`]
//! keeps the states of the start.
//!
//! Before each factorisation the network is checked: a particle with a free degree of
//! freedom that nothing holds, or a body whose rigid motion no wall or fixity resists, is
//! an error naming its particles.
//!
//! ```
//! use dem_core::{bonded_lattice, DVec2, Fixity, LatticeSpec, WorldConfig};
//! use dem_static::{solve_ramped, Load, PointLoad, StaticOptions};
//!
//! // A bonded block, its bottom row clamped, pulled sideways at one top particle.
//! let world = bonded_lattice(&LatticeSpec { nx: 6, ny: 4, ..LatticeSpec::default() }, WorldConfig::default())?;
//! let p = world.particles();
//! let ymin = p.pos().iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
//! let clamped: Vec<_> = (0..p.len())
//!     .filter(|&k| p.pos()[k].y < ymin + 0.5 * p.radius()[k])
//!     .map(|k| (k, Fixity::ALL))
//!     .collect();
//! let top = (0..p.len()).max_by(|&a, &b| p.pos()[a].y.total_cmp(&p.pos()[b].y)).unwrap();
//! let load = Load {
//!     point_loads: vec![PointLoad { particle: top, force: DVec2::new(1.0, 0.0), moment: 0.0 }],
//!     ..Load::default()
//! };
//! let run = solve_ramped(&world, &load, 1, StaticOptions::default(), &clamped)?;
//! assert!(run.displacement(top).x > 0.0, "the block leans with the load");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

mod checks;
mod error;
pub mod network;
mod solver;

pub use error::{Result, StaticError};

/// Revision of what the solver computes: bumped by any change that alters the result of the
/// same inputs (not by a change of speed alone). Caches of static results carry it in their
/// fingerprint, and a recorded static check names it.
pub const SOLVER_REVISION: u32 = 5;
pub use solver::{
    solve_ramped, BondForce, ContactForce, ContactMode, ContactState, FloatingPolicy, Load,
    ParticleDisplacement, PointLoad, StaticOptions, StaticRun, StepReport,
};
