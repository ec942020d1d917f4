//! FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gähler, Moseler & Gumbsch,
//! PRL 97 (2006) 170201), as an alternative to damping when only the equilibrium state
//! matters (specimen genesis). Each step the translational velocities are mixed towards the
//! force direction, `v <- (1 - alpha) v + alpha |v| F / |F|`, while the power `P = F . v` is
//! positive; when it turns negative every velocity is zeroed and `alpha` restarts. The time
//! step stays the world's (so contact and bond increments are unchanged); global sums are
//! taken in fixed chunk order, so FIRE is as deterministic as plain stepping.

use serde::{Deserialize, Serialize};

/// FIRE parameters and state (Bitzek et al. 2006 defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fire {
    /// Mixing factor after a restart (-); 0.1.
    pub alpha_start: f64,
    /// Factor applied to `alpha` after each step with `P > 0` beyond `n_min` (-); 0.99.
    pub f_alpha: f64,
    /// Steps with `P > 0` before `alpha` starts to shrink; 5.
    pub n_min: u32,
    /// Current mixing factor.
    pub alpha: f64,
    /// Consecutive steps with `P > 0`.
    pub n_positive: u32,
    /// Restarts so far (steps with `P <= 0`).
    pub restarts: u64,
}

impl Default for Fire {
    fn default() -> Self {
        Fire { alpha_start: 0.1, f_alpha: 0.99, n_min: 5, alpha: 0.1, n_positive: 0, restarts: 0 }
    }
}

/// What the integrator does with the old velocities in one FIRE step:
/// `v_mixed = keep * v + push * F` (translational components only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FireMix {
    /// Factor on the old velocity (`1 - alpha`, or 0 after a restart).
    pub keep: f64,
    /// Factor on the force (`alpha |v| / |F|`, or 0).
    pub push: f64,
}

impl Fire {
    /// Decides the mix of this step from the global power and norms, and updates the state.
    pub fn mix(&mut self, power: f64, v_norm: f64, f_norm: f64) -> FireMix {
        if power > 0.0 {
            let push = if f_norm > 0.0 { self.alpha * v_norm / f_norm } else { 0.0 };
            let m = FireMix { keep: 1.0 - self.alpha, push };
            self.n_positive += 1;
            if self.n_positive > self.n_min {
                self.alpha *= self.f_alpha;
            }
            m
        } else {
            self.n_positive = 0;
            self.alpha = self.alpha_start;
            self.restarts += 1;
            FireMix { keep: 0.0, push: 0.0 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_power_mixes_towards_the_force_and_negative_power_restarts() {
        let mut f = Fire::default();
        let m = f.mix(1.0, 2.0, 4.0);
        assert_eq!((m.keep, m.push), (0.9, 0.1 * 2.0 / 4.0));
        for _ in 0..10 {
            f.mix(1.0, 1.0, 1.0);
        }
        assert!(f.alpha < 0.1);
        let m = f.mix(-1.0, 1.0, 1.0);
        assert_eq!((m.keep, m.push), (0.0, 0.0));
        assert_eq!((f.alpha, f.n_positive, f.restarts), (0.1, 0, 1));
    }
}
