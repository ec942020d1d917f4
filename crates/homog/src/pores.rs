//! Kachanov's pore parameters of a set of elliptical holes: the content `p` (paper eq 9) and
//! the eccentricity `q` (paper eq 13), and the schemes evaluated on them.

use crate::error::{HomogError, Result};
use crate::scheme::Scheme;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Pore content and eccentricity of a pore set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoreMeasures {
    /// Pore content `p = pi sum(a b) / A` (paper eq 9).
    pub p: f64,
    /// Eccentricity `q = pi sum((a - b)^2) / A` (paper eq 13).
    pub q: f64,
}

impl PoreMeasures {
    /// Pore density `3p + q` (paper, after eq 15).
    pub fn density(&self) -> f64 {
        3.0 * self.p + self.q
    }

    /// `E/E0` of `scheme` at these measures (see [`crate::effective_modulus_ratio`]).
    pub fn modulus_ratio(&self, scheme: Scheme) -> Result<f64> {
        scheme.evaluate(self.p, self.q)
    }
}

/// `p` (eq 9) and `q` (eq 13) of holes with semi-axes `(a, b)` (either order; `b = 0` is a
/// slit) in a specimen of area `area`. Overlaps are not accounted for: the sums count every
/// hole in full, as the paper does.
///
/// Errors for a non-finite or non-positive `area` and a non-finite or negative semi-axis.
/// The result may have `p >= 1` (e.g. overlapping holes); the schemes then reject it.
pub fn pore_measures(pores: &[(f64, f64)], area: f64) -> Result<PoreMeasures> {
    if !(area.is_finite() && area > 0.0) {
        return Err(HomogError::InvalidParameter { field: "area", value: area, allowed: "finite, > 0" });
    }
    let (mut sab, mut sq) = (0.0, 0.0);
    for (index, &(a, b)) in pores.iter().enumerate() {
        for (field, value) in [("a", a), ("b", b)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(HomogError::InvalidPore { index, field, value, allowed: "finite, >= 0" });
            }
        }
        sab += a * b;
        sq += (a - b) * (a - b);
    }
    Ok(PoreMeasures { p: PI * sab / area, q: PI * sq / area })
}

/// `E/E0` predicted by `scheme` for holes with semi-axes `(a, b)` in area `area`: eqs 9 and
/// 13 give `p` and `q` ([`pore_measures`]), then the scheme is evaluated
/// ([`crate::effective_modulus_ratio`]).
pub fn effective_modulus_ratio_of_pores(scheme: Scheme, pores: &[(f64, f64)], area: f64) -> Result<f64> {
    pore_measures(pores, area)?.modulus_ratio(scheme)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn eq_9_and_13_for_a_mixed_set() {
        let pores = [(2.0, 1.0), (1.0, 1.0), (0.5, 0.0)];
        let m = pore_measures(&pores, 100.0).unwrap();
        assert_relative_eq!(m.p, PI * 3.0 / 100.0, max_relative = 1e-15);
        assert_relative_eq!(m.q, PI * 1.25 / 100.0, max_relative = 1e-15);
        assert_relative_eq!(m.density(), PI * (9.0 + 1.25) / 100.0, max_relative = 1e-15);
        // (a, b) and (b, a) are the same hole.
        assert_eq!(
            pore_measures(&[(1.0, 2.0)], 100.0).unwrap(),
            pore_measures(&[(2.0, 1.0)], 100.0).unwrap()
        );
    }

    #[test]
    fn density_is_the_orientation_averaged_compliance() {
        // E0/E - 1 of the NIA = (pi/A) sum(a^2 + b^2 + ab) = 3p + q.
        let pores = [(3.0, 1.0), (2.0, 2.0)];
        let area = 1000.0;
        let m = pore_measures(&pores, area).unwrap();
        let direct: f64 = pores.iter().map(|&(a, b)| PI * (a * a + b * b + a * b) / area).sum();
        assert_relative_eq!(m.density(), direct, max_relative = 1e-14);
        let nia = effective_modulus_ratio_of_pores(Scheme::NonInteraction, &pores, area).unwrap();
        assert_relative_eq!(1.0 / nia - 1.0, direct, max_relative = 1e-12);
    }

    #[test]
    fn empty_set_is_intact() {
        let m = pore_measures(&[], 1.0).unwrap();
        assert_eq!((m.p, m.q), (0.0, 0.0));
        for s in Scheme::ALL {
            assert_eq!(effective_modulus_ratio_of_pores(s, &[], 1.0).unwrap(), 1.0);
        }
    }

    #[test]
    fn bad_pores_and_areas_are_named() {
        let e = pore_measures(&[(1.0, 1.0), (1.0, -0.5)], 10.0).unwrap_err();
        assert_eq!(e, HomogError::InvalidPore { index: 1, field: "b", value: -0.5, allowed: "finite, >= 0" });
        assert!(e.to_string().contains("pores[1].b"));
        for area in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                pore_measures(&[], area),
                Err(HomogError::InvalidParameter { field: "area", .. })
            ));
        }
        // Holes covering more than the specimen: p >= 1 is rejected by the schemes.
        let e = effective_modulus_ratio_of_pores(Scheme::MoriTanaka, &[(1.0, 1.0)], 1.0).unwrap_err();
        assert!(matches!(e, HomogError::InvalidParameter { field: "p", .. }));
    }
}
