//! Critical time step by PFC's stiffness constraint: per particle `sqrt(m / k_tran)` and
//! `sqrt(I / k_rot)` with the stiffnesses summed over its neighbour pairs (contacts and
//! near-contacts within the skin), intact bonds and wall candidates; the minimum over all
//! particles. This estimate already carries a margin of 2 below the stability limit of a
//! single spring (`2 sqrt(m/k)`).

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
