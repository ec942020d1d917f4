//! Linear contact law (paper eq 4, PFC's `linear` model): compressive normal spring,
//! incremental shear spring capped by Coulomb slip, optional normal and shear dashpots.
//! Pure functions; the persistent shear force lives in the pair list ([`crate::Pair`]).

use crate::kinematics::{PairForce, PairFrame};
use crate::params::ContactParams;

/// Normal and shear stiffness of one contact (N/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactStiffness {
    /// Normal stiffness `kn`.
    pub kn: f64,
    /// Shear stiffness `ks = kn / kappa*`.
    pub ks: f64,
}

/// Ball-ball stiffness by the deformability method: `kn = A E* / L` with
/// `A = 2 t min(R1, R2)` and `L = R1 + R2` (PFC `deform` method).
#[inline]
pub fn ball_ball_stiffness(p: &ContactParams, ri: f64, rj: f64, thickness: f64) -> ContactStiffness {
    ball_ball_stiffness_with(p.emod, 1.0 / p.kratio, ri.min(rj), 1.0 / (ri + rj), thickness)
}

/// [`ball_ball_stiffness`] from precomputed reciprocals: `1/kappa*` and `1/(R1 + R2)`
/// (the stepper shares `1/(R1 + R2)` with the bond).
#[inline]
pub fn ball_ball_stiffness_with(
    emod: f64,
    inv_kratio: f64,
    r_small: f64,
    inv_sum: f64,
    thickness: f64,
) -> ContactStiffness {
    let kn = 2.0 * thickness * r_small * emod * inv_sum;
    ContactStiffness { kn, ks: kn * inv_kratio }
}

/// Ball-wall stiffness by the deformability method: `A = 2 R t`, `L = R`, so `kn = 2 t E*`
/// (twice an equal ball-ball contact).
#[inline]
pub fn ball_wall_stiffness(p: &ContactParams, thickness: f64) -> ContactStiffness {
    let kn = 2.0 * thickness * p.emod;
    ContactStiffness { kn, ks: kn / p.kratio }
}

/// Inputs of one contact update besides the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactInput {
    /// Stiffnesses of this contact.
    pub stiffness: ContactStiffness,
    /// Friction coefficient `mu`.
    pub friction: f64,
    /// Relative velocity of `j`'s contact point w.r.t. `i`'s (m/s).
    pub relative_velocity: glam::DVec2,
    /// Time step (m/s -> m).
    pub dt: f64,
    /// Normal dashpot coefficient `c_n = 2 beta_n sqrt(m_eff kn)` (N s/m), 0 = off.
    pub dashpot_normal: f64,
    /// Shear dashpot coefficient `c_s = 2 beta_s sqrt(m_eff ks)` (N s/m), 0 = off.
    pub dashpot_shear: f64,
}

/// Outcome of a contact update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOutput {
    /// Force and moments on the pair.
    pub force: PairForce,
    /// Linear (spring) normal force magnitude, `>= 0` (compressive).
    pub normal: f64,
    /// New persistent linear shear force on `j` along the tangent.
    pub shear: f64,
    /// True if the contact slid this step (Coulomb cap active).
    pub sliding: bool,
}

/// Linear contact update (eq 4). The normal force is `kn * overlap` (the total form of eq 4's
/// increments for constant `kn`, free of drift); the shear force on `j` is incremented by
/// `-ks * ds` with `ds = v_rel . t dt` and capped at `mu Fn`. Separated pairs (overlap <= 0)
/// carry no force and lose their shear history. Dashpot forces are added after the cap and the
/// total normal force is never tensile.
#[inline]
pub fn linear_contact(frame: &PairFrame, shear_old: f64, inp: &ContactInput) -> ContactOutput {
    if frame.overlap <= 0.0 {
        return ContactOutput { force: PairForce::default(), normal: 0.0, shear: 0.0, sliding: false };
    }
    let k = inp.stiffness;
    let normal = k.kn * frame.overlap;
    let vn = inp.relative_velocity.dot(frame.normal);
    let vs = inp.relative_velocity.dot(frame.tangent);
    let mut shear = shear_old - k.ks * vs * inp.dt;
    let cap = inp.friction * normal;
    let sliding = shear.abs() > cap;
    if sliding {
        shear = cap.copysign(shear);
    }
    // Dashpots (PFC's dashpot on full contact): opposing approach and shear sliding rate.
    let total_normal = (normal - inp.dashpot_normal * vn).max(0.0);
    let total_shear = if sliding { shear } else { shear - inp.dashpot_shear * vs };
    ContactOutput {
        force: PairForce::from_components(frame, total_normal, total_shear, 0.0),
        normal,
        shear,
        sliding,
    }
}

/// Strain energy stored in a linear contact: `Fn^2 / (2 kn) + Fs^2 / (2 ks)` (J).
#[inline]
pub fn contact_strain_energy(stiffness: ContactStiffness, normal: f64, shear: f64) -> f64 {
    0.5 * normal * normal / stiffness.kn + 0.5 * shear * shear / stiffness.ks
}
