//! Critical time step by PFC's stiffness constraint: per particle `sqrt(m / k_tran)` and
//! `sqrt(I / k_rot)` with the stiffnesses summed over its neighbour pairs (contacts and
//! near-contacts within the skin), intact bonds and wall candidates; the minimum over all
//! particles. This estimate already carries a margin of 2 below the stability limit of a
//! single spring (`2 sqrt(m/k)`).
//!
//! The [`TimeStep`] rule turns that estimate into the step size at each neighbour rebuild.

use crate::bond::BondSection;
use crate::bond_record::Bond;
use crate::contact::{ball_ball_stiffness, ball_wall_stiffness};
use crate::error::{CoreError, Result};
use crate::pairs::Pair;
use crate::params::Material;
use crate::particles::Particles;
use crate::wall::WallContact;
use serde::{Deserialize, Serialize};

/// How the step size is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum TimeStep {
    /// `dt = safety * critical`, recomputed at every neighbour rebuild; `safety` in `(0, 1]`.
    Auto {
        /// Safety factor (PFC scripts often use 0.8 - 1.0 of their already halved estimate).
        safety: f64,
    },
    /// A fixed step (s); refused with an error if it exceeds the critical step.
    Fixed(f64),
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::Auto { safety: 0.8 }
    }
}

impl TimeStep {
    /// The step size for a neighbour list whose critical step is `critical` (s): `safety *
    /// critical`, or the fixed step if it does not exceed `critical`. `step` is the clock's
    /// step counter, named by the error.
    pub(crate) fn step_size(self, critical: f64, step: u64) -> Result<f64> {
        match self {
            TimeStep::Auto { safety } => Ok(safety * critical),
            TimeStep::Fixed(dt) => {
                if dt > critical {
                    return Err(CoreError::TimeStepTooLarge { dt, critical, step });
                }
                Ok(dt)
            }
        }
    }
}

/// Accumulates one particle's translational and rotational stiffness.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StiffnessSum {
    /// Translational stiffness (N/m).
    pub translation: f64,
    /// Rotational stiffness (N m/rad).
    pub rotation: f64,
}

impl StiffnessSum {
    /// Adds an interaction of normal `kn`, shear `ks`, lever arm `arm` and bending `kr`.
    #[inline]
    pub fn add(&mut self, kn: f64, ks: f64, arm: f64, kr: f64) {
        self.translation += kn + ks;
        self.rotation += ks * arm * arm + kr;
    }

    /// The particle's own critical step `min(sqrt(m/k_t), sqrt(I/k_r))`, infinite if free.
    #[inline]
    pub fn critical(&self, mass: f64, inertia: f64) -> f64 {
        let t = if self.translation > 0.0 { (mass / self.translation).sqrt() } else { f64::INFINITY };
        let r = if self.rotation > 0.0 { (inertia / self.rotation).sqrt() } else { f64::INFINITY };
        t.min(r)
    }
}

/// PFC's critical time-step estimate for a neighbour list `pairs`, the `bonds` (intact ones
/// count) and the wall candidates `wall_contacts` of particles `p` of thickness `t`
/// ([`World::critical_timestep`](crate::World::critical_timestep)). Each particle counts at
/// least one ball-ball contact with a twin, so free particles get a sensible value too.
pub(crate) fn critical_timestep(
    p: &Particles,
    pairs: &[Pair],
    bonds: &[Bond],
    wall_contacts: &[Vec<WallContact>],
    material: &Material,
    t: f64,
) -> f64 {
    let mut sums = vec![StiffnessSum::default(); p.len()];
    let cp = &material.contact;
    for c in pairs {
        let (i, j) = (c.i as usize, c.j as usize);
        let k = ball_ball_stiffness(cp, p.radius[i], p.radius[j], t);
        sums[i].add(k.kn, k.ks, p.radius[i], 0.0);
        sums[j].add(k.kn, k.ks, p.radius[j], 0.0);
    }
    for b in bonds.iter().filter(|b| !b.broken) {
        let (i, j) = (b.i as usize, b.j as usize);
        let s = BondSection::new(&material.bond, p.radius[i], p.radius[j], t);
        let (kn, ks, kr) = (s.kn * s.area, s.ks * s.area, s.kn * s.inertia);
        sums[i].add(kn, ks, p.radius[i], kr);
        sums[j].add(kn, ks, p.radius[j], kr);
    }
    let kw = ball_wall_stiffness(cp, t);
    for list in wall_contacts {
        for c in list {
            let q = c.particle as usize;
            sums[q].add(kw.kn, kw.ks, p.radius[q], 0.0);
        }
    }
    let mut dt = f64::INFINITY;
    for q in 0..p.len() {
        let own = ball_ball_stiffness(cp, p.radius[q], p.radius[q], t);
        let mut s = sums[q];
        s.translation = s.translation.max(own.kn + own.ks);
        s.rotation = s.rotation.max(own.ks * p.radius[q] * p.radius[q]);
        dt = dt.min(s.critical(p.mass[q], p.inertia[q]));
    }
    dt
}
