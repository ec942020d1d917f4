//! Effective Young's modulus ratio `E/E0` of an isotropic plate (plane stress) with randomly
//! oriented elliptical holes, as a function of the pore content `p` and the eccentricity `q`
//! (Kachanov's parameters; paper eqs 9, 13-15).

use crate::error::{HomogError, Result};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Checks `p` (finite, in `[0, 1)`) and `q` (finite, `>= 0`).
fn check(p: f64, q: f64) -> Result<()> {
    if !(p.is_finite() && (0.0..1.0).contains(&p)) {
        return Err(HomogError::InvalidParameter { field: "p", value: p, allowed: "finite, in [0, 1)" });
    }
    if !(q.is_finite() && q >= 0.0) {
        return Err(HomogError::InvalidParameter { field: "q", value: q, allowed: "finite, >= 0" });
    }
    Ok(())
}

/// Pore density `3p + q` (paper text after eq 15; Kachanov, Tsukrov & Shafiro 1994, Appl.
/// Mech. Rev. 47(1S):S151).
///
/// In plane stress one elliptical hole with semi-axes `a, b` in area `A` adds, averaged over
/// orientation, the compliance `(pi / A) (a^2 + b^2 + ab) / E0`, so the non-interaction
/// estimate is `E0/E = 1 + (pi/A) sum(a^2 + b^2 + ab) = 1 + 3p + q` with
/// `p = pi sum(ab)/A` and `q = pi sum((a - b)^2)/A`.
///
/// Errors unless `p` is finite in `[0, 1)` and `q` finite and `>= 0`.
pub fn density(p: f64, q: f64) -> Result<f64> {
    check(p, q)?;
    Ok(3.0 * p + q)
}

/// Non-interaction approximation: `E/E0 = 1 / (1 + 3p + q)` (Kachanov, Tsukrov & Shafiro
/// 1994, Appl. Mech. Rev. 47(1S):S151, plane stress, randomly oriented holes).
///
/// Each hole is loaded by the remote stress as if it were alone. Defined for every valid
/// `(p, q)`.
pub fn non_interaction(p: f64, q: f64) -> Result<f64> {
    let d = density(p, q)?;
    Ok(1.0 / (1.0 + d))
}

/// Mori-Tanaka scheme, paper eq 14: `E/E0 = 1 / (1 + (3p + q) / (1 - p))`, i.e.
/// `(1 - p) / (1 + 2p + q)` (Kachanov, Tsukrov & Shafiro 1994).
///
/// Each hole sees the average stress in the matrix, `sigma / (1 - p)`. Defined for every
/// valid `(p, q)`.
pub fn mori_tanaka(p: f64, q: f64) -> Result<f64> {
    check(p, q)?;
    Ok((1.0 - p) / (1.0 + 2.0 * p + q))
}

/// Self-consistent scheme, paper eq 15: `E/E0 = 1 - (3p + q)` (Kachanov, Tsukrov & Shafiro
/// 1994).
///
/// Each hole sits in the effective medium. The prediction reaches zero at `3p + q = 1`, so
/// densities `>= 1` are an [`HomogError::OutOfDomain`] error.
pub fn self_consistent(p: f64, q: f64) -> Result<f64> {
    let d = density(p, q)?;
    let e = 1.0 - d;
    if e > 0.0 {
        Ok(e)
    } else {
        Err(HomogError::OutOfDomain {
            scheme: Scheme::SelfConsistent.name(),
            density: d,
            allowed: "3p + q < 1",
        })
    }
}

/// Differential scheme for holes of fixed shape: `E/E0 = (1 - p)^(3 + q/p)` (circles:
/// `(1 - p)^3`).
///
/// Holes are added in small increments, each one dilute in the current effective medium:
/// `dE/E = -(3 + q/p) dp / (1 - p)` with the shape ratio `q/p = (a - b)^2 / (ab)` held fixed
/// (McLaughlin 1977 for the method; Kachanov, Tsukrov & Shafiro 1994 for the hole
/// densities). Evaluated as `exp((3p + q) ln(1 - p) / p)`, whose limit at `p = 0` is
/// `exp(-q)`: 1 for an empty plate, and the differential-scheme result for randomly oriented
/// slits (`b = 0`, `q = pi sum(a^2)/A`). Defined for every valid `(p, q)`.
pub fn differential(p: f64, q: f64) -> Result<f64> {
    let d = density(p, q)?;
    // ln(1 - p) / p, -> -1 as p -> 0.
    let g = if p > 0.0 { (-p).ln_1p() / p } else { -1.0 };
    Ok((d * g).exp())
}

/// A homogenisation scheme for the effective Young's modulus of a plate with holes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Scheme {
    /// Mori-Tanaka, paper eq 14, [`mori_tanaka`].
    MoriTanaka,
    /// Self-consistent, paper eq 15, [`self_consistent`].
    SelfConsistent,
    /// Non-interaction approximation, [`non_interaction`].
    NonInteraction,
    /// Differential scheme for fixed pore shape, [`differential`].
    Differential,
}

impl Scheme {
    /// All schemes, softest prediction last: NIA >= MT >= DS >= SCS for every valid `(p, q)`.
    pub const ALL: [Scheme; 4] =
        [Scheme::NonInteraction, Scheme::MoriTanaka, Scheme::Differential, Scheme::SelfConsistent];

    /// Human-readable name, e.g. `"Mori-Tanaka"`.
    pub fn name(self) -> &'static str {
        match self {
            Scheme::MoriTanaka => "Mori-Tanaka",
            Scheme::SelfConsistent => "self-consistent",
            Scheme::NonInteraction => "non-interaction",
            Scheme::Differential => "differential",
        }
    }

    /// `E/E0` of this scheme at pore content `p` and eccentricity `q`; see
    /// [`effective_modulus_ratio`].
    pub fn evaluate(self, p: f64, q: f64) -> Result<f64> {
        match self {
            Scheme::MoriTanaka => mori_tanaka(p, q),
            Scheme::SelfConsistent => self_consistent(p, q),
            Scheme::NonInteraction => non_interaction(p, q),
            Scheme::Differential => differential(p, q),
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `E/E0` predicted by `scheme` at pore content `p` (eq 9) and eccentricity `q` (eq 13).
///
/// Errors for `p` outside `[0, 1)`, `q < 0`, non-finite inputs, and the self-consistent
/// scheme at `3p + q >= 1`.
pub fn effective_modulus_ratio(scheme: Scheme, p: f64, q: f64) -> Result<f64> {
    scheme.evaluate(p, q)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    /// Rounds to 3 decimals, as the reference values are printed.
    fn r3(x: f64) -> f64 {
        (x * 1000.0).round() / 1000.0
    }

    #[test]
    fn reference_values_for_circles_at_p_0_10() {
        let v = |s: Scheme| r3(s.evaluate(0.10, 0.0).unwrap());
        assert_eq!(v(Scheme::NonInteraction), 0.769);
        assert_eq!(v(Scheme::MoriTanaka), 0.750);
        assert_eq!(v(Scheme::Differential), 0.729);
        assert_eq!(v(Scheme::SelfConsistent), 0.700);
    }

    #[test]
    fn mori_tanaka_matches_both_forms_of_eq_14() {
        for &(p, q) in &[(0.0, 0.0), (0.1, 0.0), (0.05, 0.3), (0.4, 2.0)] {
            let eq14 = 1.0 / (1.0 + (3.0 * p + q) / (1.0 - p));
            assert_abs_diff_eq!(mori_tanaka(p, q).unwrap(), eq14, epsilon = 1e-15);
        }
    }

    #[test]
    fn empty_plate_is_intact_and_slits_follow_their_limits() {
        for s in Scheme::ALL {
            assert_eq!(s.evaluate(0.0, 0.0).unwrap(), 1.0, "{s}");
        }
        // Slits (b = 0): p = 0, q = pi sum(a^2)/A; MT = NIA and DS -> exp(-q).
        let q = 0.2;
        assert_abs_diff_eq!(differential(0.0, q).unwrap(), (-q).exp(), epsilon = 1e-15);
        assert_abs_diff_eq!(differential(1e-12, q).unwrap(), (-q).exp(), epsilon = 1e-9);
        assert_abs_diff_eq!(mori_tanaka(0.0, q).unwrap(), non_interaction(0.0, q).unwrap());
    }

    #[test]
    fn differential_is_the_fixed_shape_power_law() {
        let (p, q) = (0.08, 0.12);
        assert_abs_diff_eq!(differential(p, q).unwrap(), (1.0f64 - p).powf(3.0 + q / p), epsilon = 1e-14);
        assert_abs_diff_eq!(differential(0.2, 0.0).unwrap(), 0.8f64.powi(3), epsilon = 1e-14);
    }

    #[test]
    fn bad_inputs_are_errors_naming_the_field() {
        for p in [-0.1, 1.0, 1.5, f64::NAN, f64::INFINITY] {
            for s in Scheme::ALL {
                match s.evaluate(p, 0.0) {
                    Err(HomogError::InvalidParameter { field: "p", .. }) => {}
                    other => panic!("{s} at p = {p}: {other:?}"),
                }
            }
        }
        for q in [-1e-9, f64::NAN, f64::INFINITY] {
            match mori_tanaka(0.1, q) {
                Err(HomogError::InvalidParameter { field: "q", .. }) => {}
                other => panic!("q = {q}: {other:?}"),
            }
        }
        let e = self_consistent(0.2, 0.4).unwrap_err();
        assert!(matches!(e, HomogError::OutOfDomain { .. }));
        let text = e.to_string();
        assert!(text.contains("self-consistent") && text.contains("3p + q < 1"), "{text}");
        assert!(self_consistent(0.25, 0.25).is_err(), "exactly zero modulus is rejected too");
        let text = density(f64::NAN, 0.0).unwrap_err().to_string();
        assert!(text.contains("p = NaN") && text.contains("[0, 1)"), "{text}");
    }

    #[test]
    fn names_are_distinct() {
        let names: std::collections::HashSet<_> = Scheme::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names.len(), 4);
        assert_eq!(Scheme::MoriTanaka.to_string(), "Mori-Tanaka");
    }

    /// A ray direction `(p0, q0)` in the `(p, q)` quarter plane, normalised so `3 p0 + q0 = 1`;
    /// the angle covers circles (`q0 = 0`) to slits (`p0 = 0`).
    fn ray() -> impl Strategy<Value = (f64, f64)> {
        (0.0..=1.0f64).prop_map(|w| (w / 3.0, 1.0 - w))
    }

    proptest! {
        /// Every scheme -> 1 with slope -1 in the density `3p + q` at zero density.
        #[test]
        fn dilute_limit_has_unit_slope((p0, q0) in ray()) {
            let h = 1e-6; // density step
            for s in Scheme::ALL {
                let e = s.evaluate(h * p0, h * q0).unwrap();
                let slope = (e - 1.0) / h;
                prop_assert!((slope + 1.0).abs() < 1e-4, "{} slope {} on ray ({}, {})", s, slope, p0, q0);
                let e0 = s.evaluate(0.0, 0.0).unwrap();
                prop_assert_eq!(e0, 1.0);
            }
        }

        /// SCS <= DS <= MT <= NIA wherever SCS is defined, and DS <= MT <= NIA everywhere.
        ///
        /// This holds on the whole valid domain, by Bernoulli's inequality with exponent
        /// `r = 3 + q/p >= 1`: `(1 - p)^r >= 1 - r p` gives SCS <= DS; with `x = p/(1-p)`,
        /// `(1 + x)^r >= 1 + r x` gives DS = `(1+x)^-r` <= `1/(1 + r x)` = MT; and
        /// `1 - p <= 1` gives MT <= NIA. At `p = 0` the chain reads
        /// `1 - q <= exp(-q) <= 1/(1 + q) = 1/(1 + q)`. So no region (large `q/p` included)
        /// needs excluding; the tolerance only absorbs rounding where two schemes coincide.
        #[test]
        fn ordering_of_schemes(p in 0.0..0.999f64, q in 0.0..50.0f64) {
            let tol = 1e-12;
            let nia = non_interaction(p, q).unwrap();
            let mt = mori_tanaka(p, q).unwrap();
            let ds = differential(p, q).unwrap();
            prop_assert!(ds <= mt + tol, "DS {} > MT {} at ({}, {})", ds, mt, p, q);
            prop_assert!(mt <= nia + tol, "MT {} > NIA {} at ({}, {})", mt, nia, p, q);
            if 3.0 * p + q < 1.0 {
                let scs = self_consistent(p, q).unwrap();
                prop_assert!(scs <= ds + tol, "SCS {} > DS {} at ({}, {})", scs, ds, p, q);
            } else {
                prop_assert!(self_consistent(p, q).is_err());
            }
        }

        /// The same ordering near the dilute limit and for extreme shapes (q/p up to 1e6).
        #[test]
        fn ordering_for_extreme_shapes(d in 1e-9..0.999f64, logk in -6.0..6.0f64) {
            let ratio = 10f64.powf(logk); // q / p
            let p = d / (3.0 + ratio);
            let q = p * ratio;
            let tol = 1e-12;
            let scs = self_consistent(p, q).unwrap();
            let ds = differential(p, q).unwrap();
            let mt = mori_tanaka(p, q).unwrap();
            let nia = non_interaction(p, q).unwrap();
            prop_assert!(scs <= ds + tol && ds <= mt + tol && mt <= nia + tol,
                "{} {} {} {} at ({}, {})", scs, ds, mt, nia, p, q);
        }

        /// Every scheme decreases strictly along a ray as the density grows.
        #[test]
        fn monotone_along_rays((p0, q0) in ray(), t1 in 0.0..0.9f64, dt in 1e-3..0.09f64) {
            let t2 = t1 + dt; // densities t1 < t2 < 1, so p = t p0 < 1/3 stays valid
            for s in Scheme::ALL {
                let e1 = s.evaluate(t1 * p0, t1 * q0).unwrap();
                let e2 = s.evaluate(t2 * p0, t2 * q0).unwrap();
                prop_assert!(e2 < e1, "{} not decreasing: {} -> {} on ray ({}, {})", s, e1, e2, p0, q0);
            }
        }
    }
}
