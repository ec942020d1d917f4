//! The interaction stage's pair loop: the contact (eq 4) and bond (eqs 5-8) forces of one
//! particle chunk's pairs, with bond failure. The scalar loop ([`scalar`]) and its four-lane
//! AVX2 twin (`avx`, x86-64) sit side by side and give the same bits.

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx;
pub(crate) mod scalar;

use crate::bond::BondLaw;
use crate::kinematics::PairFrame;
use crate::params::ContactParams;
use glam::DVec2;

/// What the pair loop reads: particle state (read-only in this stage) and the laws.
pub(crate) struct PairInput<'a> {
    pub pos: &'a [DVec2],
    pub vel: &'a [DVec2],
    pub omega: &'a [f64],
    pub radius: &'a [f64],
    /// Masses, for the dashpots of damped contacts (the AVX2 loop runs undamped only).
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    pub mass: &'a [f64],
    pub contact: ContactParams,
    pub law: BondLaw,
    pub thickness: f64,
    pub dt: f64,
}

/// The part of a pair's force that acts on its higher particle `j` when `j` lies in a later
/// chunk than `i`: force and moment.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct JSlot {
    pub(crate) force: DVec2,
    pub(crate) moment: f64,
}

/// Pairs per block of the interaction loop (frames first, then the laws).
pub(crate) const BLOCK: usize = 16;

/// Placeholder of the frame buffer.
pub(crate) const FRAME_ZERO: PairFrame = PairFrame {
    normal: DVec2::ZERO,
    tangent: DVec2::ZERO,
    distance: 0.0,
    overlap: 0.0,
    arm_i: 0.0,
    arm_j: 0.0,
};

/// Whether particle `j` lies in the chunk of particles `base..base + len` (its force and
/// moment are then added directly), rather than in a later one (through a slot).
#[inline]
pub(crate) fn in_chunk(j: usize, base: usize, len: usize) -> bool {
    j.wrapping_sub(base) < len
}
