//! What a world keeps of its bonds: each bond's force state ([`Bond`]) and, once one breaks,
//! its microcrack ([`BreakEvent`], [`BreakMode`]). Re-exported at the crate root; the law
//! that updates and breaks bonds is [`bond`](crate::bond).

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// One parallel bond between particles `i < j`, with its elastic state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bond {
    /// Lower particle index.
    pub i: u32,
    /// Higher particle index.
    pub j: u32,
    /// Normal force `Fn_bar` (N), tension positive.
    pub normal: f64,
    /// Shear force `Fs_bar` on `j` along the current tangent (N).
    pub shear: f64,
    /// Bending moment `Mb_bar` on `j` (N m).
    pub moment: f64,
    /// True once the bond has failed; a broken bond carries no load.
    pub broken: bool,
}

impl Bond {
    /// A fresh bond with zero force and moment (PFC zeroes them on creation).
    pub fn new(i: u32, j: u32) -> Bond {
        let (i, j) = if i < j { (i, j) } else { (j, i) };
        Bond { i, j, normal: 0.0, shear: 0.0, moment: 0.0, broken: false }
    }
}

/// How a bond failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BreakMode {
    /// Peak tensile stress reached `sigma_c`.
    Tensile,
    /// Shear stress reached `tau_c = c - sigma_n tan(phi)`.
    Shear,
}

/// A microcrack: one broken bond, as recorded when it broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BreakEvent {
    /// Index of the bond in the world's bond list at the time of breaking (later bond
    /// installation, particle removal or reordering renumber the list).
    pub bond: u32,
    /// Lower particle index (at the time of breaking).
    pub i: u32,
    /// Higher particle index (at the time of breaking).
    pub j: u32,
    /// Step counter at the break.
    pub step: u64,
    /// Simulated time at the break (s).
    pub time: f64,
    /// Crack midpoint: the bond's contact point (m).
    pub midpoint: DVec2,
    /// Crack orientation: angle of the crack line (normal to the bond axis) from +x, in
    /// `(-pi/2, pi/2]` (rad).
    pub orientation: f64,
    /// Crack length `2 Rbar` (m).
    pub length: f64,
    /// Failure mode.
    pub mode: BreakMode,
}
