//! The stages of a compression curve (paper Sec. 4.2 and the sketch of Fig. 10): the linear
//! stage O-A, the nonlinear hardening to the peak, a pre-peak softening, the post-peak drop;
//! and the three stages of the crack count (quiet, stable growth, unstable growth).
//!
//! Every stage point is read from secants and fits over many samples, never from a
//! two-point tangent: a 120-point curve of a porous specimen fluctuates too much for that
//! (the 5-point tangent modulus scatters by up to 30 % of E inside the fit window). The
//! definitions and their reasons are in `docs/studies.md` ("Stages of a curve").

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One sample of a compression curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Axial strain (compression positive).
    pub strain: f64,
    /// Axial stress (Pa, compression positive).
    pub stress: f64,
    /// Broken bonds so far.
    pub cracks: u64,
}

/// The settings of the stage reading; [`StageConfig::default`] is the reading of the
/// documentation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StageConfig {
    /// The linear fit of E_lin runs over the pre-peak points between these fractions of the
    /// peak stress (Table 1's E window: 10-50 %).
    pub fit_window: (f64, f64),
    /// End of the linear stage A: from A to the peak the stress stays more than this fraction
    /// of the peak stress below the fitted line.
    pub departure: f64,
    /// Onset of the pre-peak softening S: the first point at or after A whose secant to the
    /// peak is below this fraction of E_lin.
    pub softening_slope: f64,
    /// The post-peak drop is read only when the curve ends at or below this fraction of the
    /// peak stress.
    pub post_peak_below: f64,
    /// The post-peak drop is stated as the strain to fall to this fraction of the peak.
    pub drop_to: f64,
    /// Crack initiation I: the count first reaches this fraction of its value at the peak
    /// (the definition of the crack-initiation stress, Fig 12).
    pub initiation_fraction: f64,
    /// Onset of unstable crack growth U: the count's rate first exceeds this multiple of its
    /// mean rate since I.
    pub acceleration: f64,
    /// Half-width, in samples, of the centred secant that gives the count's rate.
    pub rate_half_width: usize,
}

impl Default for StageConfig {
    fn default() -> Self {
        Self {
            fit_window: (0.1, 0.5),
            departure: 0.02,
            softening_slope: 0.5,
            post_peak_below: 0.9,
            drop_to: 0.8,
            initiation_fraction: 0.01,
            acceleration: 3.0,
            rate_half_width: 2,
        }
    }
}

/// A point of the curve at which a stage begins or ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StagePoint {
    /// Index of the sample.
    pub index: usize,
    /// Axial strain.
    pub strain: f64,
    /// Axial stress (Pa).
    pub stress: f64,
    /// Broken bonds so far.
    pub cracks: u64,
}

/// The stages of one curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurveStages {
    /// Slope of the linear stage, fitted over [`StageConfig::fit_window`] (Pa).
    pub linear_modulus: f64,
    /// End of the linear stage (paper's A).
    pub linear_end: StagePoint,
    /// Onset of the pre-peak softening; the peak itself when the curve has none.
    pub softening_onset: StagePoint,
    /// The peak (paper's B, sigma_m).
    pub peak: StagePoint,
    /// The last sample (the test stops at 80 % post-peak).
    pub end: StagePoint,
    /// Secant modulus of the post-peak drop, from the peak to the end (Pa); `None` when the
    /// curve does not fall below [`StageConfig::post_peak_below`] of the peak.
    pub post_peak_modulus: Option<f64>,
    /// Strain to fall from the peak to [`StageConfig::drop_to`] of it at the post-peak secant.
    pub drop_strain: Option<f64>,
    /// Crack initiation (the quiet stage ends); `None` without a crack before the end.
    pub crack_initiation: Option<StagePoint>,
    /// Onset of unstable crack growth; `None` when the count never accelerates.
    pub unstable_growth: Option<StagePoint>,
}

impl CurveStages {
    /// Strain of the nonlinear hardening, from A to the peak (Fig 10's A-B).
    pub fn hardening_strain(&self) -> f64 {
        self.peak.strain - self.linear_end.strain
    }

    /// Strain of the pre-peak softening, from S to the peak.
    pub fn softening_strain(&self) -> f64 {
        self.peak.strain - self.softening_onset.strain
    }

    /// Post-peak secant modulus over the linear-stage slope: the larger, the more brittle.
    pub fn brittleness(&self) -> Option<f64> {
        self.post_peak_modulus.map(|m| m / self.linear_modulus)
    }

    /// Whether the count has all three stages, in order: quiet, stable, unstable.
    pub fn three_crack_stages(&self) -> bool {
        matches!((self.crack_initiation, self.unstable_growth), (Some(i), Some(u)) if i.index < u.index)
    }
}

/// Why a curve has no stages.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StageError {
    /// Too few samples for the fits.
    #[error("curve: {samples} samples, at least {needed} needed")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A sample is not finite.
    #[error("curve: sample {index} is not finite (strain {strain}, stress {stress} Pa)")]
    NotFinite {
        /// Index of the sample.
        index: usize,
        /// Its strain.
        strain: f64,
        /// Its stress.
        stress: f64,
    },
    /// The peak stress is not positive.
    #[error("curve: peak stress {0} Pa, must be > 0")]
    NoPeak(f64),
    /// Fewer than three samples in the fit window, or they do not fit a rising line.
    #[error("curve: {0} samples between {1} and {2} of the peak stress, no rising line through them")]
    NoLinearStage(usize, f64, f64),
    /// A setting is out of its range.
    #[error("stage setting {field} = {value}: allowed {allowed}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
}

impl StageConfig {
    fn validate(&self) -> Result<(), StageError> {
        let bad = |field, value: f64, allowed| Err(StageError::InvalidSetting { field, value, allowed });
        let (lo, hi) = self.fit_window;
        if !(lo >= 0.0 && lo < hi && hi < 1.0) {
            return bad("fit_window.1", hi, "0 <= fit_window.0 < fit_window.1 < 1");
        }
        for (field, v) in [
            ("departure", self.departure),
            ("softening_slope", self.softening_slope),
            ("post_peak_below", self.post_peak_below),
            ("drop_to", self.drop_to),
            ("initiation_fraction", self.initiation_fraction),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return bad(field, v, "in (0, 1)");
            }
        }
        if !(self.acceleration.is_finite() && self.acceleration > 1.0) {
            return bad("acceleration", self.acceleration, "> 1");
        }
        if self.rate_half_width == 0 {
            return bad("rate_half_width", 0.0, ">= 1");
        }
        Ok(())
    }
}

/// Reads the stages of `curve` (samples in loading order).
pub fn read_stages(curve: &[CurvePoint], cfg: &StageConfig) -> Result<CurveStages, StageError> {
    cfg.validate()?;
    let needed = 4 * cfg.rate_half_width + 4;
    if curve.len() < needed {
        return Err(StageError::TooShort { samples: curve.len(), needed });
    }
    if let Some((index, p)) =
        curve.iter().enumerate().find(|(_, p)| !(p.strain.is_finite() && p.stress.is_finite()))
    {
        return Err(StageError::NotFinite { index, strain: p.strain, stress: p.stress });
    }
    let point = |index: usize| {
        let p = curve[index];
        StagePoint { index, strain: p.strain, stress: p.stress, cracks: p.cracks }
    };
    // The first sample of the greatest stress.
    let ip = (0..curve.len()).fold(0, |best, i| if curve[i].stress > curve[best].stress { i } else { best });
    let peak = curve[ip];
    if peak.stress <= 0.0 {
        return Err(StageError::NoPeak(peak.stress));
    }
    // The linear stage: least squares over the window, before the peak.
    let (lo, hi) = (cfg.fit_window.0 * peak.stress, cfg.fit_window.1 * peak.stress);
    let window: Vec<&CurvePoint> = curve[..ip].iter().filter(|p| p.stress > lo && p.stress < hi).collect();
    let (slope, intercept) = fit_line(&window).filter(|(s, _)| *s > 0.0).ok_or(StageError::NoLinearStage(
        window.len(),
        cfg.fit_window.0,
        cfg.fit_window.1,
    ))?;
    // A: searched above the fit window (the window is assumed linear, as the fit of E is);
    // from A to the peak the stress stays below the line by more than `departure`.
    let start = curve[..=ip].iter().position(|p| p.stress >= hi).unwrap_or(ip);
    let below = |p: &CurvePoint| slope * p.strain + intercept - p.stress > cfg.departure * peak.stress;
    let mut ia = ip;
    while ia > start && below(&curve[ia - 1]) {
        ia -= 1;
    }
    if !below(&curve[ia]) {
        ia = ip;
    }
    // S: the first point at or after A whose secant to the peak is below the threshold.
    let is = (ia..ip)
        .find(|&i| {
            let (de, ds) = (peak.strain - curve[i].strain, peak.stress - curve[i].stress);
            de > 0.0 && ds < cfg.softening_slope * slope * de
        })
        .unwrap_or(ip);
    // The post-peak drop, from the peak to the last sample.
    let last = curve[curve.len() - 1];
    let post_peak_modulus = (last.stress <= cfg.post_peak_below * peak.stress && last.strain > peak.strain)
        .then(|| (peak.stress - last.stress) / (last.strain - peak.strain));
    let drop_strain = post_peak_modulus.map(|m| (1.0 - cfg.drop_to) * peak.stress / m);
    // The crack stages.
    let first = ((cfg.initiation_fraction * peak.cracks as f64).ceil() as u64).max(1);
    let ii = curve.iter().position(|p| p.cracks >= first);
    let h = cfg.rate_half_width;
    let iu = ii.and_then(|ii| {
        let i0 = curve[ii];
        (ii + 2 * h..curve.len() - h).find(|&k| {
            let (a, b, p) = (curve[k - h], curve[k + h], curve[k]);
            let (de, dm) = (b.strain - a.strain, p.strain - i0.strain);
            if de <= 0.0 || dm <= 0.0 || p.cracks <= i0.cracks {
                return false;
            }
            let rate = (b.cracks - a.cracks) as f64 / de;
            rate > cfg.acceleration * (p.cracks - i0.cracks) as f64 / dm
        })
    });
    Ok(CurveStages {
        linear_modulus: slope,
        linear_end: point(ia),
        softening_onset: point(is),
        peak: point(ip),
        end: point(curve.len() - 1),
        post_peak_modulus,
        drop_strain,
        crack_initiation: ii.map(point),
        unstable_growth: iu.map(point),
    })
}

/// Least-squares line `stress = slope * strain + intercept` through at least three points
/// ([`crate::fit::slope`], with the intercept through the means).
fn fit_line(points: &[&CurvePoint]) -> Option<(f64, f64)> {
    let (x, y): (Vec<f64>, Vec<f64>) = points.iter().map(|p| (p.strain, p.stress)).unzip();
    let slope = crate::fit::slope(&x, &y)?;
    let n = x.len() as f64;
    Some((slope, y.iter().sum::<f64>() / n - slope * x.iter().sum::<f64>() / n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const E: f64 = 400e9;

    /// A synthetic curve sampled every `ep / n` (so that the peak is a sample) up to the first
    /// sample at or past `end`, piecewise linear: slope `E` to `ea`,
    /// 0.7 E to `eb`, 0.2 E to the peak at `ep`, then a drop at slope `-m`; cracks: none
    /// before `ei`, a constant rate to `eu`, then growing ten times faster.
    #[allow(clippy::too_many_arguments)]
    fn curve(n: usize, ea: f64, eb: f64, ep: f64, m: f64, end: f64, ei: f64, eu: f64) -> Vec<CurvePoint> {
        let sigma = |e: f64| {
            let s = E * e.min(ea) + 0.7 * E * (e.min(eb) - ea).max(0.0) + 0.2 * E * (e.min(ep) - eb).max(0.0);
            s - m * (e - ep).max(0.0)
        };
        let h = ep / n as f64;
        let samples = (end / h - 1e-9).ceil() as usize + 1;
        (0..samples)
            .map(|i| {
                let e = h * i as f64;
                let rate = 1e5;
                let cracks = rate * (e.min(eu) - ei).max(0.0) + 10.0 * rate * (e - eu).max(0.0);
                CurvePoint { strain: e, stress: sigma(e), cracks: cracks.round() as u64 }
            })
            .collect()
    }

    /// The peak stress of [`curve`].
    fn peak(ea: f64, eb: f64, ep: f64) -> f64 {
        E * (ea + 0.7 * (eb - ea) + 0.2 * (ep - eb))
    }

    #[test]
    fn a_curve_with_known_stage_points_reads_them_within_a_sample() {
        let (ea, eb, ep, m) = (3e-3, 4e-3, 4.2e-3, 4.0 * E);
        let sp = peak(ea, eb, ep);
        // End at 80 % of the peak.
        let end = ep + 0.2 * sp / m;
        let c = curve(200, ea, eb, ep, m, end, 2e-3, 3.5e-3);
        let s = read_stages(&c, &StageConfig::default()).unwrap();
        let step = ep / 200.0;
        assert_relative_eq!(s.linear_modulus, E, max_relative = 1e-9);
        assert_relative_eq!(s.peak.stress, sp, max_relative = 1e-9);
        assert!((s.peak.strain - ep).abs() <= step);
        // A: at 0.7 E the curve falls 2 % of the peak below the line at e - ea = 0.02 sp / (0.3 E).
        let ea_read = ea + 0.02 * sp / (0.3 * E);
        assert!((s.linear_end.strain - ea_read).abs() <= step, "{} against {ea_read}", s.linear_end.strain);
        // S: the secant to the peak, (0.7 E x + 0.2 E (ep - eb)) / (x + ep - eb) with x = eb - e,
        // is E / 2 at x = 0.3 (ep - eb) / 0.2.
        let es = eb - 1.5 * (ep - eb);
        assert!((s.softening_onset.strain - es).abs() <= step, "{} against {es}", s.softening_onset.strain);
        assert_relative_eq!(s.post_peak_modulus.unwrap(), m, max_relative = 1e-6);
        assert_relative_eq!(s.drop_strain.unwrap(), 0.2 * sp / m, max_relative = 1e-6);
        assert_relative_eq!(s.brittleness().unwrap(), 4.0, max_relative = 1e-6);
        assert_relative_eq!(s.hardening_strain(), ep - ea_read, epsilon = 2.0 * step);
        assert_relative_eq!(s.softening_strain(), ep - es, epsilon = step);
        // Cracks: 1 % of the count at the peak (150 + 700) is 9 cracks, at 2e-3 + 9 / 1e5; the
        // tenfold rate exceeds three times the mean rate since I within the rate's window of 3.5e-3.
        assert_eq!(s.peak.cracks, 850);
        let init = s.crack_initiation.unwrap();
        assert!((init.strain - 2.09e-3).abs() <= step, "{}", init.strain);
        let unstable = s.unstable_growth.unwrap();
        let window = StageConfig::default().rate_half_width as f64 * step;
        assert!((unstable.strain - 3.5e-3).abs() <= window + step, "{}", unstable.strain);
        assert!(s.three_crack_stages());
    }

    #[test]
    fn a_linear_curve_with_a_sudden_drop_has_no_softening_and_a_steep_fall() {
        // Linear to the peak, then a drop at ten times E: brittle.
        let (ep, m) = (4e-3, 10.0 * E);
        let c: Vec<CurvePoint> = (0..200)
            .map(|i| {
                let e = 4.1e-3 * i as f64 / 199.0;
                let s = if e <= ep { E * e } else { E * ep - m * (e - ep) };
                CurvePoint { strain: e, stress: s, cracks: (e * 1e5) as u64 }
            })
            .collect();
        let s = read_stages(&c, &StageConfig::default()).unwrap();
        assert_eq!(s.linear_end.index, s.peak.index);
        assert_eq!(s.softening_onset.index, s.peak.index);
        assert_eq!(s.softening_strain(), 0.0);
        assert!(s.brittleness().unwrap() > 9.0);
        // A count growing at a constant rate never accelerates.
        assert!(s.unstable_growth.is_none() && !s.three_crack_stages());
    }

    #[test]
    fn noise_inside_the_linear_stage_does_not_end_it() {
        let (ea, eb, ep, m) = (3e-3, 4e-3, 4.2e-3, 2.0 * E);
        let sp = peak(ea, eb, ep);
        let mut c = curve(200, ea, eb, ep, m, ep + 0.2 * sp / m, 2e-3, 3.5e-3);
        // Alternating +-1 % of the peak on every sample: a tangent would swing by far more
        // than 10 %; the departure from the line never reaches 2 % before the bend at ea.
        for (i, p) in c.iter_mut().enumerate() {
            p.stress += if i % 2 == 0 { 0.01 } else { -0.01 } * sp;
        }
        let s = read_stages(&c, &StageConfig::default()).unwrap();
        assert!(s.linear_end.strain > ea, "{} before {ea}", s.linear_end.strain);
        assert_relative_eq!(s.linear_modulus, E, max_relative = 0.02);
    }

    #[test]
    fn a_curve_that_does_not_fall_after_its_peak_has_no_post_peak_measures() {
        let c: Vec<CurvePoint> = (0..50)
            .map(|i| CurvePoint { strain: i as f64 * 1e-4, stress: E * i as f64 * 1e-4, cracks: 0 })
            .collect();
        let s = read_stages(&c, &StageConfig::default()).unwrap();
        assert!(s.post_peak_modulus.is_none() && s.drop_strain.is_none() && s.crack_initiation.is_none());
    }

    #[test]
    fn bad_curves_and_settings_are_refused_with_their_reason() {
        let flat: Vec<CurvePoint> =
            (0..50).map(|i| CurvePoint { strain: i as f64, stress: 0.0, cracks: 0 }).collect();
        assert_eq!(read_stages(&flat, &StageConfig::default()), Err(StageError::NoPeak(0.0)));
        assert!(matches!(read_stages(&flat[..5], &StageConfig::default()), Err(StageError::TooShort { .. })));
        let mut nan = flat.clone();
        nan[7].stress = f64::NAN;
        assert!(matches!(
            read_stages(&nan, &StageConfig::default()),
            Err(StageError::NotFinite { index: 7, .. })
        ));
        let cfg = StageConfig { acceleration: 0.5, ..StageConfig::default() };
        let err = read_stages(&flat, &cfg).unwrap_err();
        assert!(err.to_string().contains("acceleration = 0.5"), "{err}");
    }
}
