//! The contact frame of two disks (or a disk and a wall) and the relative motion at the
//! contact point, shared by the contact law and the parallel bond.
//! Convention: the normal `n` points from body `i` to body `j`, the tangent is `t = perp(n)`
//! (counter-clockwise), and forces are reported as the force on `j` (the force on `i` is
//! its negation).

use glam::DVec2;

/// Rotates a vector by +90 degrees: `perp(x, y) = (-y, x)`.
#[inline]
pub fn perp(v: DVec2) -> DVec2 {
    DVec2::new(-v.y, v.x)
}

/// The frame of a pair at the current positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairFrame {
    /// Unit normal from `i` to `j`.
    pub normal: DVec2,
    /// Unit tangent, `perp(normal)`.
    pub tangent: DVec2,
    /// Centre distance (m).
    pub distance: f64,
    /// Overlap `R_i + R_j - d` (m): positive in contact, negative for a gap.
    pub overlap: f64,
    /// Lever arm from the centre of `i` to the contact point (m), 0 for a wall.
    pub arm_i: f64,
    /// Lever arm from the centre of `j` to the contact point (m).
    pub arm_j: f64,
}

impl PairFrame {
    /// Frame of two disks. The contact point lies in the middle of the overlap (or gap), so
    /// `arm_i = (d + R_i - R_j) / 2` and `arm_i + arm_j = d`. Coincident centres get the
    /// normal `+x` (a degenerate case that only a blown-up run produces).
    #[inline]
    pub fn ball_ball(xi: DVec2, xj: DVec2, ri: f64, rj: f64) -> PairFrame {
        let delta = xj - xi;
        let d = delta.length();
        let normal = if d > 0.0 { delta * (1.0 / d) } else { DVec2::X };
        let arm_i = 0.5 * (d + ri - rj);
        PairFrame {
            normal,
            tangent: perp(normal),
            distance: d,
            overlap: ri + rj - d,
            arm_i,
            arm_j: d - arm_i,
        }
    }

    /// Frame of a disk `j` of radius `r` at `x` against a wall whose closest point to `x` is
    /// `closest` (the wall is body `i`). `fallback_normal` is used when `x` lies on the wall.
    #[inline]
    pub fn ball_wall(closest: DVec2, x: DVec2, r: f64, fallback_normal: DVec2) -> PairFrame {
        let delta = x - closest;
        let d = delta.length();
        let normal = if d > 0.0 { delta / d } else { fallback_normal };
        let overlap = r - d;
        PairFrame {
            normal,
            tangent: perp(normal),
            distance: d,
            overlap,
            arm_i: 0.0,
            arm_j: r - 0.5 * overlap,
        }
    }

    /// Velocity of `j`'s contact point relative to `i`'s: `v_j - v_i - (w_i a_i + w_j a_j) t`.
    #[inline]
    pub fn relative_velocity(&self, vi: DVec2, vj: DVec2, wi: f64, wj: f64) -> DVec2 {
        vj - vi - (wi * self.arm_i + wj * self.arm_j) * self.tangent
    }
}

/// A pair interaction's result: force on `j` (the force on `i` is `-force_j`) and the
/// moments on each body about its own centre. Moments balance: summed with the force
/// couple they give zero about any point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairForce {
    /// Force on body `j` (N).
    pub force_j: DVec2,
    /// Moment on body `i` (N m).
    pub moment_i: f64,
    /// Moment on body `j` (N m).
    pub moment_j: f64,
}

impl PairForce {
    /// Force on `j` from normal and shear components in `frame`, plus a pure couple on `j`
    /// (`-couple` on `i`), with the lever-arm moments of the shear force.
    #[inline]
    pub fn from_components(
        frame: &PairFrame,
        normal_on_j: f64,
        shear_on_j: f64,
        couple_on_j: f64,
    ) -> PairForce {
        PairForce {
            force_j: normal_on_j * frame.normal + shear_on_j * frame.tangent,
            moment_i: -frame.arm_i * shear_on_j - couple_on_j,
            moment_j: -frame.arm_j * shear_on_j + couple_on_j,
        }
    }
}
