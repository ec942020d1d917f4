//! The loading schedule shared by the displacement-controlled tests: a linear ramp-up of the
//! loading speed, then optionally an adaptive phase that loads faster while the specimen is
//! still intact (linear elastic) and slows down to the nominal speed from the first bond
//! break on, so that the damage and the peak are reached at the quasi-static nominal speed.
//! Where the first break comes close to the peak (bending), the run can instead go back to a
//! state saved before it and reload from there at the nominal speed ([`AdaptivePhase`]).

use crate::error::{check, Result};
use dem_core::World;
use serde::{Deserialize, Serialize};

/// Faster loading through the undamaged, elastic range.
///
/// Until the first bond breaks the loading speed is `elastic_factor` times the nominal one;
/// after the first break it falls linearly to the nominal speed over `slowdown_steps`. With a
/// `damage_allowance`, the fast speed is kept until that fraction of the initial bonds has
/// broken, instead of until the first break (an experiment, off by default). The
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
    /// first bond break (0 = at once); a UCS run stretches it to one axial period of the
    /// specimen if that is longer ([`crate::ucs::UcsRun::adaptive`]).
    pub slowdown_steps: u64,
    /// Rewind: at the first bond break, go back to the last saved state whose load was at
    /// most this fraction of the load at the break, and slow down from there (in `(0, 1)`);
    /// `None` slows down from the break itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rewind_to: Option<f64>,
    /// Fraction of the initial bonds (-) that may break at the elastic speed before the
    /// slowdown starts, in `[0, 0.05]`; 0 (the default, and every recommended setting) slows
    /// down at the first break. Sparse early microcracks do not interact, so loading them
    /// faster may leave the result unchanged; whether it does is measured, not assumed
    /// (`docs/validation.md`). Not combined with `rewind_to`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub damage_allowance: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for AdaptiveLoading {
    /// [`AdaptiveLoading::OFF`].
    fn default() -> Self {
        AdaptiveLoading::OFF
    }
}

impl AdaptiveLoading {
    /// Constant nominal speed (after the ramp).
    pub const OFF: AdaptiveLoading =
        AdaptiveLoading { elastic_factor: 1.0, slowdown_steps: 0, rewind_to: None, damage_allowance: 0.0 };

    /// The setting validated for UCS runs to failure at the default platen speed (x8 until
    /// the first break, i.e. 2 m/s at 0.25 m/s, slowing down over 500 steps or one axial
    /// period, see [`crate::ucs::UcsRun::adaptive`]): at F = 4, E and nu within 0.2 % and
    /// the strength within the seed-to-seed noise of constant-speed runs; at F = 2 and
    /// F = 1, E about 1 % low (`docs/validation.md`). Table 1, the calibration, `cargo xtask
    /// lab ucs` without pores and `cargo xtask bench ucs` use it (specimens with pores:
    /// [`AdaptiveLoading::RECOMMENDED_POROUS`]); [`crate::ucs::UcsConfig::default`] does
    /// not, so that a speed set by hand is the speed the test runs at.
    pub const RECOMMENDED: AdaptiveLoading =
        AdaptiveLoading { elastic_factor: 8.0, slowdown_steps: 500, rewind_to: None, damage_allowance: 0.0 };

    /// The setting validated for UCS runs of specimens with pores: [`AdaptiveLoading::RECOMMENDED`]
    /// at x4. A porous specimen is weak, so at x8 its modulus window (10-50 % of the peak) is
    /// crossed within about one axial period, partly during the speed ramp: over 20 pore
    /// specimens (quick scale, 1 x 2 mm at F = 2) x8 gave E 1.9 % low, x4 0.3 % low, against
    /// constant speed; UCS +0.5 % and +1.1 % on the mean, crack initiation +1.7 % and +1.1 %,
    /// in 52 % and 63 % of the constant-speed steps (`docs/validation.md`). The pore studies
    /// and `cargo xtask lab ucs --pores` use it.
    pub const RECOMMENDED_POROUS: AdaptiveLoading =
        AdaptiveLoading { elastic_factor: 4.0, ..AdaptiveLoading::RECOMMENDED };

    /// The validated UCS schedule of a specimen: [`AdaptiveLoading::RECOMMENDED_POROUS`] with
    /// pores, [`AdaptiveLoading::RECOMMENDED`] without (the one choice the lab command, the
    /// Python module and the studies share).
    pub const fn recommended_ucs(porous: bool) -> AdaptiveLoading {
        if porous {
            AdaptiveLoading::RECOMMENDED_POROUS
        } else {
            AdaptiveLoading::RECOMMENDED
        }
    }

    /// The setting validated for bending (3PB, SENB) at the default pin speed (x16 until the
    /// first break, i.e. 0.8 m/s at 0.05 m/s, then a rewind to 80 % of the load at the first
    /// break and a slowdown over 500 steps): the first break comes at 92-100 % of the peak
    /// load, too late to slow down from, so the run goes back to a saved state and loads the
    /// last part at the nominal speed. Bending strengths within 0.6 % of constant-speed runs
    /// in a quarter of the steps (`docs/validation.md`).
    pub const RECOMMENDED_BENDING: AdaptiveLoading = AdaptiveLoading {
        elastic_factor: 16.0,
        slowdown_steps: 500,
        rewind_to: Some(0.8),
        damage_allowance: 0.0,
    };

    /// This schedule with another elastic factor, if one is given (e.g. a `--elastic-factor`
    /// or a study file's `elastic_factor` over [`AdaptiveLoading::RECOMMENDED`]).
    pub fn with_elastic_factor(self, elastic_factor: Option<f64>) -> AdaptiveLoading {
        AdaptiveLoading { elastic_factor: elastic_factor.unwrap_or(self.elastic_factor), ..self }
    }

    /// Checks every field (named as the `adaptive` field of a test's settings).
    pub fn validate(&self) -> Result<()> {
        let f = self.elastic_factor;
        check("adaptive.elastic_factor", f, (1.0..=100.0).contains(&f), "in [1, 100]")?;
        if let Some(r) = self.rewind_to {
            check("adaptive.rewind_to", r, r > 0.0 && r < 1.0, "in (0, 1)")?;
        }
        let d = self.damage_allowance;
        check("adaptive.damage_allowance", d, (0.0..=0.05).contains(&d), "in [0, 0.05]")?;
        if self.rewind_to.is_some() {
            check("adaptive.damage_allowance", d, d == 0.0, "0 when adaptive.rewind_to is set")?;
        }
        Ok(())
    }

    /// Broken bonds (at least 1) after which the slowdown starts, in a specimen that had
    /// `initial_bonds` intact bonds: `max(1, ceil(damage_allowance * initial_bonds))`.
    pub fn slowdown_threshold(&self, initial_bonds: usize) -> u64 {
        ((self.damage_allowance * initial_bonds as f64).ceil() as u64).max(1)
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

/// Growth of the load between two saved states of the fast phase (-). A rewind lands at
/// most 10 % below the load it aims at; `ln(1 / rewind_to) / ln(1.1) + 2` states are kept
/// (4 at `rewind_to = 0.8`).
const SNAPSHOT_GROWTH: f64 = 1.1;

/// A state of the fast phase that a rewind can return to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The world then.
    pub world: World,
    /// Steps taken then.
    pub steps: u64,
    /// Samples recorded then (the later ones are dropped on a rewind).
    pub samples: usize,
    /// The load then (the test's own measure: stress or force).
    pub load: f64,
}

impl Snapshot {
    /// Puts a run back into this state: `world`, the step count and the samples recorded up
    /// to then; returns the largest `load` of the samples kept (the run's new peak).
    pub fn restore<S>(
        self,
        world: &mut World,
        steps: &mut u64,
        samples: &mut Vec<S>,
        load: impl Fn(&S) -> f64,
    ) -> f64 {
        *world = self.world;
        *steps = self.steps;
        samples.truncate(self.samples);
        samples.iter().map(load).fold(0.0, f64::max)
    }
}

/// The state of the adaptive phase of one run; serialises with the run, so a checkpoint
/// resumes it bit-identically.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AdaptivePhase {
    /// Step count from which the speed falls to the nominal one: that of the first bond
    /// break (of the break that used up the damage allowance, if there is one), or of the
    /// state a rewind returned to.
    pub first_break_step: Option<u64>,
    /// Saved states while rewinding is possible, oldest first.
    pub snapshots: Vec<Snapshot>,
    /// Steps computed and then discarded by a rewind.
    pub discarded_steps: u64,
}

impl AdaptivePhase {
    /// Whether the slowdown is due now, with `broken` bonds broken in a specimen that started
    /// with `initial_bonds` intact ones: not yet started and at least
    /// [`AdaptiveLoading::slowdown_threshold`] broken.
    pub fn slowdown_due(&self, loading: &AdaptiveLoading, broken: u64, initial_bonds: usize) -> bool {
        self.first_break_step.is_none() && broken >= loading.slowdown_threshold(initial_bonds)
    }

    /// The speed multiplier of the next step (see [`AdaptiveLoading::speed_factor`]).
    pub fn speed_factor(&self, loading: &AdaptiveLoading, step: u64, ramp_steps: u64) -> f64 {
        loading.speed_factor(step, ramp_steps, self.first_break_step)
    }

    fn saving(&self, loading: &AdaptiveLoading) -> bool {
        self.first_break_step.is_none() && loading.elastic_factor > 1.0 && loading.rewind_to.is_some()
    }

    /// After a sample at `load`: saves the state if rewinding is configured, no bond has broken
    /// yet and the load has grown by 10 % since the last saved state. A saved state is dropped
    /// once a newer one also lies below `rewind_to` times the current load: the load at the
    /// first break will be at least the current one, so the newer state is the better target.
    pub fn after_sample(
        &mut self,
        loading: &AdaptiveLoading,
        world: &World,
        steps: u64,
        samples: usize,
        load: f64,
    ) {
        let Some(fraction) = loading.rewind_to.filter(|_| self.saving(loading)) else {
            return;
        };
        if load <= 0.0 || self.snapshots.last().is_some_and(|s| load < SNAPSHOT_GROWTH * s.load) {
            return;
        }
        self.snapshots.push(Snapshot { world: world.clone(), steps, samples, load });
        while self.snapshots.len() > 1 && self.snapshots[1].load <= fraction * load {
            self.snapshots.remove(0);
        }
    }

    /// Call once, after the step (`steps` counted) at which [`AdaptivePhase::slowdown_due`]
    /// first holds (the first break, without a damage allowance), at `load`.
    /// Returns the state to go back to when rewinding applies (the newest saved state with a
    /// load of at most `rewind_to` times `load`); otherwise records the break and returns
    /// `None`.
    pub fn first_break(&mut self, loading: &AdaptiveLoading, steps: u64, load: f64) -> Option<Snapshot> {
        let target = loading.rewind_to.filter(|_| self.saving(loading)).map(|r| r * load);
        let saved = std::mem::take(&mut self.snapshots);
        let back = target.and_then(|t| saved.into_iter().rev().find(|s| s.load <= t));
        match back {
            Some(s) => {
                self.first_break_step = Some(s.steps);
                self.discarded_steps += steps - s.steps;
                Some(s)
            }
            None => {
                self.first_break_step = Some(steps);
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_then_fast_then_linear_slowdown_to_nominal() {
        let a = AdaptiveLoading { elastic_factor: 4.0, slowdown_steps: 100, ..AdaptiveLoading::OFF };
        assert_eq!(a.speed_factor(0, 10, None), 0.4);
        assert_eq!(a.speed_factor(9, 10, None), 4.0);
        assert_eq!(a.speed_factor(500, 10, None), 4.0);
        assert_eq!(a.speed_factor(1000, 10, Some(1000)), 4.0);
        assert_eq!(a.speed_factor(1050, 10, Some(1000)), 2.5);
        assert_eq!(a.speed_factor(1100, 10, Some(1000)), 1.0);
        assert_eq!(a.speed_factor(5000, 10, Some(1000)), 1.0);
        let sudden = AdaptiveLoading { elastic_factor: 4.0, ..AdaptiveLoading::OFF };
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
        let e = AdaptiveLoading { elastic_factor: 0.5, ..AdaptiveLoading::OFF }.validate().unwrap_err();
        assert!(e.to_string().contains("adaptive.elastic_factor"), "{e}");
        let nan = AdaptiveLoading { elastic_factor: f64::NAN, ..AdaptiveLoading::OFF };
        assert!(nan.validate().is_err());
        let e =
            AdaptiveLoading { rewind_to: Some(1.0), ..AdaptiveLoading::RECOMMENDED }.validate().unwrap_err();
        assert!(e.to_string().contains("adaptive.rewind_to"), "{e}");
    }

    #[test]
    fn damage_allowance_sets_the_threshold_and_is_checked() {
        let a = AdaptiveLoading { damage_allowance: 0.005, ..AdaptiveLoading::RECOMMENDED };
        assert_eq!(a.slowdown_threshold(9005), 46); // ceil(45.025)
        assert_eq!(a.slowdown_threshold(10), 1);
        assert_eq!(AdaptiveLoading::RECOMMENDED.slowdown_threshold(9005), 1);
        let phase = AdaptivePhase::default();
        assert!(!phase.slowdown_due(&a, 45, 9005));
        assert!(phase.slowdown_due(&a, 46, 9005));
        let started = AdaptivePhase { first_break_step: Some(3), ..AdaptivePhase::default() };
        assert!(!started.slowdown_due(&a, 100, 9005), "the slowdown starts once");
        for bad in [-0.01, 0.06, f64::NAN] {
            let e = AdaptiveLoading { damage_allowance: bad, ..a }.validate().unwrap_err();
            assert!(e.to_string().contains("adaptive.damage_allowance"), "{e}");
        }
        let both = AdaptiveLoading { damage_allowance: 0.01, ..AdaptiveLoading::RECOMMENDED_BENDING };
        assert!(both.validate().unwrap_err().to_string().contains("rewind_to"));
        // The default field is not written, so earlier settings serialise as they did.
        let json = serde_json::to_string(&AdaptiveLoading::RECOMMENDED).unwrap();
        assert!(!json.contains("damage_allowance"), "{json}");
    }

    fn world() -> World {
        World::new(dem_core::Material::table2(), dem_core::WorldConfig::default()).unwrap()
    }

    #[test]
    fn rewind_returns_to_the_newest_state_below_the_fraction_and_counts_the_discarded_steps() {
        let loading = AdaptiveLoading {
            elastic_factor: 8.0,
            slowdown_steps: 10,
            ..AdaptiveLoading::RECOMMENDED_BENDING
        };
        let mut phase = AdaptivePhase::default();
        let w = world();
        // Loads 1.0 .. 2.0 every 100 steps, a state saved whenever the load grew by 10 %.
        for k in 0..=10 {
            let load = 1.0 + 0.1 * k as f64;
            phase.after_sample(&loading, &w, 100 * k, k as usize + 1, load);
        }
        let kept: Vec<f64> = phase.snapshots.iter().map(|s| s.load).collect();
        assert!(kept.windows(2).all(|p| p[1] >= 1.1 * p[0]), "{kept:?}");
        // Only the newest state below 0.8 x 2.0 and the ones above it are kept.
        assert_eq!(kept.iter().filter(|&&l| l <= 1.6).count(), 1, "{kept:?}");
        assert!(kept.len() <= 4, "{kept:?}");
        // First break at step 1050 under load 2.0: back to the newest state with load <= 1.6.
        let back = phase.first_break(&loading, 1050, 2.0).expect("a state to return to");
        assert!(back.load <= 1.6 && kept.contains(&back.load), "{} of {kept:?}", back.load);
        assert!(kept.iter().all(|&l| l <= back.load || l > 1.6));
        assert_eq!(phase.first_break_step, Some(back.steps));
        assert_eq!(phase.discarded_steps, 1050 - back.steps);
        assert!(phase.snapshots.is_empty());
        // Nothing is saved after the break.
        phase.after_sample(&loading, &w, 2000, 30, 5.0);
        assert!(phase.snapshots.is_empty());
    }

    #[test]
    fn without_rewind_or_a_state_low_enough_the_break_itself_starts_the_slowdown() {
        let w = world();
        let plain = AdaptiveLoading::RECOMMENDED;
        let mut phase = AdaptivePhase::default();
        phase.after_sample(&plain, &w, 100, 1, 1.0);
        assert!(phase.snapshots.is_empty(), "no rewind configured: nothing saved");
        assert!(phase.first_break(&plain, 150, 1.0).is_none());
        assert_eq!(phase.first_break_step, Some(150));
        let rewinding = AdaptiveLoading { rewind_to: Some(0.5), ..plain };
        let mut phase = AdaptivePhase::default();
        phase.after_sample(&rewinding, &w, 100, 1, 1.0);
        assert!(phase.first_break(&rewinding, 150, 1.5).is_none(), "1.0 > 0.5 x 1.5");
        assert_eq!((phase.first_break_step, phase.discarded_steps), (Some(150), 0));
    }
}
