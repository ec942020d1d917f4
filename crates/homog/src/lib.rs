//! # homog
//!
//! Effective Young's modulus of a 2D isotropic plate (plane stress) weakened by randomly
//! oriented elliptical holes, from Kachanov's two pore parameters (paper section 4.4):
//!
//! - pore content `p = pi sum(a b) / A` (paper eq 9),
//! - eccentricity `q = pi sum((a - b)^2) / A` (paper eq 13),
//! - pore density `3p + q`, the orientation-averaged extra compliance of the holes
//!   (Kachanov, Tsukrov & Shafiro 1994, Appl. Mech. Rev. 47(1S):S151).
//!
//! Four schemes give `E/E0` (see [`Scheme`]): non-interaction `1/(1 + 3p + q)`, Mori-Tanaka
//! `(1 - p)/(1 + 2p + q)` (paper eq 14), differential `(1 - p)^(3 + q/p)` and self-consistent
//! `1 - (3p + q)` (paper eq 15). For every valid `(p, q)`, SCS <= DS <= MT <= NIA.
//!
//! The formulas assume non-overlapping holes in an otherwise homogeneous matrix; `E0` is the
//! modulus of the intact specimen (for a DEM specimen, its packing porosity is part of `E0`).
//!
//! All functions are pure, never panic and reject inputs outside their domain with a
//! [`HomogError`] that names the field, the value and the allowed range.
//!
//! ```
//! use homog::{effective_modulus_ratio, pore_measures, Scheme};
//!
//! // Circles at p = 0.10.
//! let mt = effective_modulus_ratio(Scheme::MoriTanaka, 0.10, 0.0)?;
//! assert!((mt - 0.75).abs() < 1e-12);
//!
//! // Thirty 60 um x 30 um ellipses in 8 mm^2 (the paper's Table 4, N = 30, b2 = 30 um).
//! let pores = vec![(60e-6, 30e-6); 30];
//! let m = pore_measures(&pores, 8e-6)?;
//! assert_eq!(format!("{:.4}", m.p), "0.0212");
//! let scs = m.modulus_ratio(Scheme::SelfConsistent)?;
//! assert!(scs < m.modulus_ratio(Scheme::MoriTanaka)?);
//! # Ok::<(), homog::HomogError>(())
//! ```
#![warn(missing_docs)]

pub mod error;
pub mod pores;
pub mod scheme;

pub use error::{HomogError, Result};
pub use pores::{effective_modulus_ratio_of_pores, pore_measures, PoreMeasures};
pub use scheme::{
    density, differential, effective_modulus_ratio, mori_tanaka, non_interaction, self_consistent, Scheme,
};
