//! Pore-set definitions (paper section 3.1, eqs 9-10 and 13, Table 3): `N` equal pores of
//! aspect ratio `Ar = b/a`, their nominal content `p`, eccentricity `q` and density `3p + q`.

use crate::ellipse::Ellipse;
use crate::error::{positive, DefectError, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Checks `Ar` in `(0, 1]`.
fn aspect_ratio(field: &'static str, ar: f64) -> Result<f64> {
    if ar.is_finite() && ar > 0.0 && ar <= 1.0 {
        Ok(ar)
    } else {
        Err(DefectError::InvalidParameter { field, value: ar, allowed: "finite, in (0, 1]" })
    }
}

/// `N` identical elliptical pores: count, aspect ratio `Ar = b/a` in `(0, 1]` and semi-minor
/// axis `b` (m). `N = 0` is allowed: the intact reference specimen (`p = q = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PoreSpecData")]
pub struct PoreSpec {
    count: usize,
    aspect_ratio: f64,
    semi_minor: f64,
}

/// Unvalidated serde form of [`PoreSpec`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoreSpecData {
    count: usize,
    aspect_ratio: f64,
    semi_minor: f64,
}

impl TryFrom<PoreSpecData> for PoreSpec {
    type Error = DefectError;
    fn try_from(d: PoreSpecData) -> Result<PoreSpec> {
        PoreSpec::new(d.count, d.aspect_ratio, d.semi_minor)
    }
}

impl PoreSpec {
    /// `count` pores of aspect ratio `aspect_ratio` in `(0, 1]` and semi-minor axis
    /// `semi_minor > 0` (m), i.e. semi-major axis `semi_minor / aspect_ratio` (must be finite,
    /// as must the pore area).
    pub fn new(count: usize, aspect_ratio: f64, semi_minor: f64) -> Result<PoreSpec> {
        let ar = self::aspect_ratio("spec.aspect_ratio", aspect_ratio)?;
        let b = positive("spec.semi_minor", semi_minor)?;
        positive("spec.semi_major", b / ar)?;
        if !(PI * b * (b / ar)).is_finite() {
            return Err(DefectError::InvalidParameter {
                field: "spec.semi_minor",
                value: b,
                allowed: "finite, > 0, with a finite pore area pi b^2 / Ar",
            });
        }
        Ok(PoreSpec { count, aspect_ratio: ar, semi_minor: b })
    }

    /// `count >= 1` pores of aspect ratio `aspect_ratio` whose nominal content is `p` in
    /// `(0, 1)` in a specimen of area `area` (m^2): inverts Table 3, `p = N pi b^2 / (Ar A)`,
    /// so `b = sqrt(p Ar A / (N pi))`. For an intact specimen use [`PoreSpec::new`] with
    /// `count = 0`.
    pub fn from_content(count: usize, aspect_ratio: f64, p: f64, area: f64) -> Result<PoreSpec> {
        if count == 0 {
            return Err(DefectError::InvalidParameter {
                field: "spec.count",
                value: 0.0,
                allowed: ">= 1 to reach a content p > 0",
            });
        }
        let ar = self::aspect_ratio("spec.aspect_ratio", aspect_ratio)?;
        if !(p.is_finite() && p > 0.0 && p < 1.0) {
            return Err(DefectError::InvalidParameter { field: "p", value: p, allowed: "finite, in (0, 1)" });
        }
        let area = positive("area", area)?;
        PoreSpec::new(count, ar, (p * ar * area / (count as f64 * PI)).sqrt())
    }

    /// Number of pores `N`.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Aspect ratio `Ar = b / a`.
    pub fn aspect_ratio(&self) -> f64 {
        self.aspect_ratio
    }

    /// Semi-minor axis `b` (m).
    pub fn semi_minor(&self) -> f64 {
        self.semi_minor
    }

    /// Semi-major axis `a = b / Ar` (m).
    pub fn semi_major(&self) -> f64 {
        self.semi_minor / self.aspect_ratio
    }

    /// Area `pi a b` of one pore (m^2).
    pub fn pore_area(&self) -> f64 {
        PI * self.semi_major() * self.semi_minor
    }

    /// Nominal pore content (eq 9 / Table 3): `p = N pi a b / A = N pi b^2 / (Ar A)`; Table 3's
    /// `5N pi b1^2/A`, `2N pi b2^2/A`, `N pi b3^2/A` for `Ar = 0.2, 0.5, 1`.
    pub fn content(&self, area: f64) -> Result<f64> {
        let area = positive("area", area)?;
        Ok(self.count as f64 * self.pore_area() / area)
    }

    /// Eccentricity (eq 13): `q = N pi (a - b)^2 / A`.
    pub fn eccentricity(&self, area: f64) -> Result<f64> {
        let area = positive("area", area)?;
        let d = self.semi_major() - self.semi_minor;
        Ok(self.count as f64 * PI * d * d / area)
    }

    /// Pore density `3p + q` (paper, after eq 15).
    pub fn density(&self, area: f64) -> Result<f64> {
        Ok(3.0 * self.content(area)? + self.eccentricity(area)?)
    }

    /// The same count and content at another aspect ratio (eq 10 generalised):
    /// `b' = b sqrt(Ar' / Ar)` keeps `pi a b = pi b^2 / Ar`.
    pub fn with_aspect_ratio(&self, aspect_ratio: f64) -> Result<PoreSpec> {
        let b = equal_content_semi_minor(self.semi_minor, self.aspect_ratio, aspect_ratio)?;
        PoreSpec::new(self.count, aspect_ratio, b)
    }

    /// One pore of this spec at `centre`, inclined at `theta` (rad).
    pub fn pore(&self, centre: DVec2, theta: f64) -> Result<Ellipse> {
        Ellipse::new(centre, self.semi_major(), self.semi_minor, theta)
    }
}

/// Semi-minor axis at aspect ratio `ar_target` giving the same pore area (so the same `p` at
/// equal `N`) as semi-minor axis `b_ref` at `ar_ref`: `b_ref sqrt(ar_target / ar_ref)`.
///
/// For `Ar = 0.2, 0.5, 1` this gives `b1 = (sqrt(10)/5) b2` and `b3 = sqrt(2) b2`. The paper's
/// eq 10, `(sqrt(10)/5) b1 = b2 = sqrt(2) b3`, holds for the semi-major axes
/// (`(sqrt(10)/5) a1 = a2 = sqrt(2) a3`), not for the semi-minor axes as printed.
pub fn equal_content_semi_minor(b_ref: f64, ar_ref: f64, ar_target: f64) -> Result<f64> {
    let b = positive("b_ref", b_ref)?;
    let r = aspect_ratio("ar_ref", ar_ref)?;
    let t = aspect_ratio("ar_target", ar_target)?;
    Ok(b * (t / r).sqrt())
}

/// Nominal pore content of a set of pores (eq 9): `p = pi sum(a b) / A`. Overlapping parts
/// count twice; see [`crate::union_area`] for the covered area.
pub fn content(pores: &[Ellipse], area: f64) -> Result<f64> {
    let area = positive("area", area)?;
    Ok(pores.iter().map(Ellipse::area).sum::<f64>() / area)
}

/// Eccentricity of a set of pores (eq 13): `q = pi sum((a - b)^2) / A`.
pub fn eccentricity(pores: &[Ellipse], area: f64) -> Result<f64> {
    let area = positive("area", area)?;
    Ok(PI * pores.iter().map(|e| (e.a() - e.b()).powi(2)).sum::<f64>() / area)
}

/// Pore density `3p + q` of a set of pores (paper, after eq 15).
pub fn density(pores: &[Ellipse], area: f64) -> Result<f64> {
    Ok(3.0 * content(pores, area)? + eccentricity(pores, area)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const A: f64 = 8e-6;

    #[test]
    fn table_3_formulas() {
        let (n, b) = (30usize, 25e-6);
        let nf = n as f64;
        let p1 = PoreSpec::new(n, 0.2, b).unwrap().content(A).unwrap();
        let p2 = PoreSpec::new(n, 0.5, b).unwrap().content(A).unwrap();
        let p3 = PoreSpec::new(n, 1.0, b).unwrap().content(A).unwrap();
        assert_relative_eq!(p1, 5.0 * nf * PI * b * b / A, max_relative = 1e-14);
        assert_relative_eq!(p2, 2.0 * nf * PI * b * b / A, max_relative = 1e-14);
        assert_relative_eq!(p3, nf * PI * b * b / A, max_relative = 1e-14);
    }

    #[test]
    fn eq_10_equal_content_across_aspect_ratios() {
        let s2 = PoreSpec::new(20, 0.5, 30e-6).unwrap();
        let s1 = s2.with_aspect_ratio(0.2).unwrap();
        let s3 = s2.with_aspect_ratio(1.0).unwrap();
        let (b1, b2, b3) = (s1.semi_minor(), s2.semi_minor(), s3.semi_minor());
        for s in [s1, s3] {
            assert_relative_eq!(s.content(A).unwrap(), s2.content(A).unwrap(), max_relative = 1e-14);
        }
        // Semi-minor axes: b1 = (sqrt(10)/5) b2 and b3 = sqrt(2) b2, i.e. 5 b1^2 = 2 b2^2 = b3^2.
        let k = 10f64.sqrt() / 5.0;
        assert_relative_eq!(b1, k * b2, max_relative = 1e-14);
        assert_relative_eq!(b3, 2f64.sqrt() * b2, max_relative = 1e-14);
        // The printed eq 10, (sqrt(10)/5) b1 = b2 = sqrt(2) b3, is off for b (it would need
        // b1 > b2 > b3, yet a thinner pore of the same area has the smaller b)...
        assert!((k * b1 - b2).abs() > 0.5 * b2 && (2f64.sqrt() * b3 - b2).abs() > 0.5 * b2);
        // ...and holds for the semi-major axes.
        let (a1, a2, a3) = (s1.semi_major(), s2.semi_major(), s3.semi_major());
        assert_relative_eq!(k * a1, a2, max_relative = 1e-14);
        assert_relative_eq!(a2, 2f64.sqrt() * a3, max_relative = 1e-14);
    }

    #[test]
    fn from_content_inverts_content() {
        let s = PoreSpec::from_content(40, 0.5, 0.0283, A).unwrap();
        assert_relative_eq!(s.content(A).unwrap(), 0.0283, max_relative = 1e-14);
        assert_relative_eq!(s.semi_minor(), 30e-6, max_relative = 1e-3);
        assert!(PoreSpec::from_content(0, 0.5, 0.01, A).is_err());
        assert!(PoreSpec::from_content(10, 0.5, 1.0, A).is_err());
    }

    #[test]
    fn q_and_density() {
        let s = PoreSpec::new(10, 0.5, 20e-6).unwrap();
        let p = s.content(A).unwrap();
        let q = s.eccentricity(A).unwrap();
        // a = 2b: (a - b)^2 = b^2 = ab / 2, so q = p / 2.
        assert_relative_eq!(q, p / 2.0, max_relative = 1e-14);
        assert_relative_eq!(s.density(A).unwrap(), 3.5 * p, max_relative = 1e-14);
        let pores: Vec<Ellipse> =
            (0..10).map(|k| s.pore(DVec2::new(k as f64, 0.0), 0.1 * k as f64).unwrap()).collect();
        assert_relative_eq!(content(&pores, A).unwrap(), p, max_relative = 1e-14);
        assert_relative_eq!(eccentricity(&pores, A).unwrap(), q, max_relative = 1e-14);
        assert_relative_eq!(density(&pores, A).unwrap(), 3.5 * p, max_relative = 1e-14);
        let c = PoreSpec::new(3, 1.0, 1e-5).unwrap();
        assert_eq!(c.eccentricity(A).unwrap(), 0.0);
        let none = PoreSpec::new(0, 0.5, 1e-5).unwrap();
        assert_eq!((none.content(A).unwrap(), none.density(A).unwrap()), (0.0, 0.0));
    }

    #[test]
    fn bad_specs_name_the_field() {
        let field = |r: Result<PoreSpec>| match r {
            Err(DefectError::InvalidParameter { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(field(PoreSpec::new(1, 0.0, 1e-5)), "spec.aspect_ratio");
        assert_eq!(field(PoreSpec::new(1, 1.5, 1e-5)), "spec.aspect_ratio");
        assert_eq!(field(PoreSpec::new(1, f64::NAN, 1e-5)), "spec.aspect_ratio");
        assert_eq!(field(PoreSpec::new(1, 0.5, -1e-5)), "spec.semi_minor");
        assert_eq!(field(PoreSpec::new(1, 1e-320, 1e-5)), "spec.semi_major");
        assert_eq!(field(PoreSpec::from_content(1, 0.5, f64::NAN, A)), "p");
        assert_eq!(field(PoreSpec::from_content(1, 0.5, 0.1, 0.0)), "area");
        let s = PoreSpec::new(1, 0.5, 1e-5).unwrap();
        assert!(s.content(-1.0).is_err() && content(&[], f64::NAN).is_err());
        let text = PoreSpec::new(1, 2.0, 1e-5).unwrap_err().to_string();
        assert!(text.contains("spec.aspect_ratio") && text.contains("(0, 1]"), "{text}");
    }

    #[test]
    fn serde_round_trip_and_validation() {
        let s = PoreSpec::new(30, 0.5, 30e-6).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<PoreSpec>(&json).unwrap(), s);
        let bad = r#"{"count":3,"aspect_ratio":2.0,"semi_minor":1e-5}"#;
        assert!(serde_json::from_str::<PoreSpec>(bad).is_err());
    }
}
