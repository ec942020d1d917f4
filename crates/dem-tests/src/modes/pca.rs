//! Principal axes of a 2D point set: the eigen-decomposition of the covariance matrix of the
//! points, in closed form for the symmetric 2x2 case.

use dem_core::DVec2;
use serde::{Deserialize, Serialize};

/// Principal axes of a point set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrincipalAxes {
    /// Mean of the points (m).
    pub centroid: DVec2,
    /// Angle of the major axis from +x (rad), in `(-pi/2, pi/2]`.
    pub angle: f64,
    /// Larger eigenvalue of the covariance (m^2).
    pub major: f64,
    /// Smaller eigenvalue of the covariance (m^2).
    pub minor: f64,
}

impl PrincipalAxes {
    /// Unit vector of the major axis.
    pub fn direction(&self) -> DVec2 {
        DVec2::new(self.angle.cos(), self.angle.sin())
    }

    /// Anisotropy `(l1 - l2) / (l1 + l2)` in `[0, 1]`: 1 for collinear points, 0 for an
    /// isotropic cloud (the normalised eigenvalue difference, a structure-tensor coherence as
    /// in Bigun & Granlund 1987); 0 for coincident points.
    pub fn coherence(&self) -> f64 {
        let s = self.major + self.minor;
        if s > 0.0 {
            ((self.major - self.minor) / s).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

/// Principal axes of `points` (`None` if empty). For the covariance `[[sxx, sxy], [sxy, syy]]`
/// the major axis is at `0.5 atan2(2 sxy, sxx - syy)` and the eigenvalues are
/// `(sxx + syy) / 2 +- sqrt(((sxx - syy) / 2)^2 + sxy^2)` (symmetric 2x2 eigenproblem).
/// The mean is subtracted first and sums run in input order, so the result is deterministic.
pub fn principal_axes(points: impl Iterator<Item = DVec2> + Clone) -> Option<PrincipalAxes> {
    let (mut n, mut sum) = (0usize, DVec2::ZERO);
    for p in points.clone() {
        n += 1;
        sum += p;
    }
    if n == 0 {
        return None;
    }
    let c = sum / n as f64;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p - c;
        sxx += d.x * d.x;
        syy += d.y * d.y;
        sxy += d.x * d.y;
    }
    let (sxx, syy, sxy) = (sxx / n as f64, syy / n as f64, sxy / n as f64);
    let mean = 0.5 * (sxx + syy);
    let r = (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    let mut angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    if angle <= -std::f64::consts::FRAC_PI_2 {
        angle += std::f64::consts::PI;
    }
    Some(PrincipalAxes { centroid: c, angle, major: mean + r, minor: (mean - r).max(0.0) })
}
