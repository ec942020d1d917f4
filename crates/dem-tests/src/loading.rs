//! The loading schedule shared by the displacement-controlled tests: a linear ramp-up of the
//! loading speed, then optionally an adaptive phase that loads faster while the specimen is
//! still intact (linear elastic) and slows down to the nominal speed from the first bond
//! break on, so that the damage and the peak are reached at the quasi-static nominal speed.

use crate::error::{check, Result};
use serde::{Deserialize, Serialize};

/// Faster loading through the undamaged, elastic range.
///
/// Until the first bond breaks the loading speed is `elastic_factor` times the nominal one;
/// after the first break it falls linearly to the nominal speed over `slowdown_steps`. The
/// modulus window and every measurement from the first crack on see the nominal speed (or
/// the transition), so the quasi-static check of the nominal speed still holds; the
/// comparison with constant-speed runs is in `docs/validation.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveLoading {
    /// Speed multiplier while no bond has broken (-), `>= 1`; 1 switches the adaptive
    /// phase off.
    pub elastic_factor: f64,
    /// Steps over which the speed falls from the elastic to the nominal speed after the
    /// first bond break (0 = at once).
    pub slowdown_steps: u64,
}

impl Default for AdaptiveLoading {
    /// [`AdaptiveLoading::OFF`].
    fn default() -> Self {
        AdaptiveLoading::OFF
    }
}

impl AdaptiveLoading {
    /// Constant nominal speed (after the ramp).
    pub const OFF: AdaptiveLoading = AdaptiveLoading { elastic_factor: 1.0, slowdown_steps: 0 };

    /// The setting validated for UCS runs to failure at the default platen speed (x8 until
    /// the first break, i.e. 2 m/s at 0.25 m/s, slowing down over 500 steps): E and nu within
    /// 0.2 % and the strength within the seed-to-seed noise of constant-speed runs
    /// (`docs/validation.md`). The studies, `cargo xtask lab` and `cargo xtask bench ucs` use
    /// it; [`crate::ucs::UcsConfig::default`] does not, so that a speed set by hand is the
    /// speed the test runs at.
    pub const RECOMMENDED: AdaptiveLoading = AdaptiveLoading { elastic_factor: 8.0, slowdown_steps: 500 };

    /// [`AdaptiveLoading::RECOMMENDED`] with another elastic factor, if one is given.
    pub fn recommended_with(elastic_factor: Option<f64>) -> AdaptiveLoading {
        let r = AdaptiveLoading::RECOMMENDED;
        AdaptiveLoading { elastic_factor: elastic_factor.unwrap_or(r.elastic_factor), ..r }
    }

    /// Checks every field (named as the `adaptive` field of a test's settings).
    pub fn validate(&self) -> Result<()> {
        let f = self.elastic_factor;
        check("adaptive.elastic_factor", f, (1.0..=100.0).contains(&f), "in [1, 100]")
    }

    /// Multiplier of the nominal speed at `step` (0-based, the step about to be taken), with
    /// a linear ramp-up over `ramp_steps` and `first_break`, the step count at which the
    /// first bond break was seen (if any).
    pub fn speed_factor(&self, step: u64, ramp_steps: u64, first_break: Option<u64>) -> f64 {
        let ramp = if ramp_steps == 0 { 1.0 } else { ((step + 1) as f64 / ramp_steps as f64).min(1.0) };
        let boost = match first_break {
            None => self.elastic_factor,
            Some(s0) if self.slowdown_steps > 0 => {
                let progress = (step.saturating_sub(s0) as f64 / self.slowdown_steps as f64).min(1.0);
                self.elastic_factor + (1.0 - self.elastic_factor) * progress
            }
            Some(_) => 1.0,
        };
        ramp * boost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_then_fast_then_linear_slowdown_to_nominal() {
        let a = AdaptiveLoading { elastic_factor: 4.0, slowdown_steps: 100 };
        assert_eq!(a.speed_factor(0, 10, None), 0.4);
        assert_eq!(a.speed_factor(9, 10, None), 4.0);
        assert_eq!(a.speed_factor(500, 10, None), 4.0);
        assert_eq!(a.speed_factor(1000, 10, Some(1000)), 4.0);
        assert_eq!(a.speed_factor(1050, 10, Some(1000)), 2.5);
        assert_eq!(a.speed_factor(1100, 10, Some(1000)), 1.0);
        assert_eq!(a.speed_factor(5000, 10, Some(1000)), 1.0);
        let sudden = AdaptiveLoading { elastic_factor: 4.0, slowdown_steps: 0 };
        assert_eq!(sudden.speed_factor(1000, 10, Some(1000)), 1.0);
    }

    #[test]
    fn off_is_the_plain_ramp() {
        for step in [0, 5, 10, 99, 1000] {
            let plain = ((step + 1) as f64 / 10.0).min(1.0);
            assert_eq!(AdaptiveLoading::OFF.speed_factor(step, 10, None), plain);
            assert_eq!(AdaptiveLoading::OFF.speed_factor(step, 10, Some(3)), plain);
        }
    }

    #[test]
    fn factor_out_of_range_is_refused_by_name() {
        let e = AdaptiveLoading { elastic_factor: 0.5, slowdown_steps: 0 }.validate().unwrap_err();
        assert!(e.to_string().contains("adaptive.elastic_factor"), "{e}");
        let nan = AdaptiveLoading { elastic_factor: f64::NAN, slowdown_steps: 0 };
        assert!(nan.validate().is_err());
    }
}
