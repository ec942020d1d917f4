//! Central-difference (leapfrog) integration of translation and rotation (paper eqs 1-2)
//! with Cundall's local non-viscous damping and mass-proportional viscous damping.
//! Velocities live at half steps: `v(t + dt/2) = v(t - dt/2) + (F + F_d) dt / m`,
//! `x(t + dt) = x(t) + v(t + dt/2) dt`.

use crate::params::DampingParams;

/// Local damping force of one component: `-alpha |F| sign(v)`, zero for `v = 0` (PFC).
#[inline]
pub fn local_damping(alpha: f64, force: f64, velocity: f64) -> f64 {
    if velocity == 0.0 {
        0.0
    } else {
        -alpha * force.abs() * velocity.signum()
    }
}

/// One degree of freedom's update. Returns `(new velocity, damping force used)`.
/// `inertia` is the mass or the moment of inertia, `dt_over_inertia` is `dt / inertia`
/// (passed in so that callers share the division), `fixed` keeps the velocity as it is.
#[inline]
pub(crate) fn advance(
    damping: &DampingParams,
    force: f64,
    velocity: f64,
    inertia: f64,
    dt_over_inertia: f64,
    fixed: bool,
) -> (f64, f64) {
    if fixed {
        return (velocity, 0.0);
    }
    let fd = local_damping(damping.local, force, velocity) - damping.viscous * inertia * velocity;
    (velocity + (force + fd) * dt_over_inertia, fd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_damping_opposes_velocity_with_fraction_of_force() {
        assert_eq!(local_damping(0.7, -10.0, 2.0), -7.0);
        assert_eq!(local_damping(0.7, 10.0, -2.0), 7.0);
        assert_eq!(local_damping(0.7, 10.0, 0.0), 0.0);
    }

    #[test]
    fn undamped_free_body_moves_by_force_over_mass() {
        let (v, fd) = advance(&DampingParams::NONE, 2.0, 1.0, 4.0, 0.5 / 4.0, false);
        assert_eq!((v, fd), (1.25, 0.0));
        let (v, _) = advance(&DampingParams::NONE, 2.0, 1.0, 4.0, 0.5 / 4.0, true);
        assert_eq!(v, 1.0);
    }
}
