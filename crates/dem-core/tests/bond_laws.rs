//! Property tests of the linear parallel bond (eqs 5-8): increments, objectivity, balance,
//! and failure exactly at strength.

use dem_core::bond::{bond_stress, failure, update_bond, BondLaw, BondSection};
use dem_core::BreakMode;

/// Failure of a state, cross-checked against the stresses of eq 8 computed directly.
fn fails(law: &BondLaw, s: &BondSection, normal: f64, shear: f64, moment: f64) -> Option<BreakMode> {
    let st = bond_stress(law, s, normal, shear, moment);
    let direct = if st.sigma >= law.params.tensile_strength {
        Some(BreakMode::Tensile)
    } else if st.tau >= st.tau_strength {
        Some(BreakMode::Shear)
    } else {
        None
    };
    let fast = failure(law, s, normal, shear, moment);
    assert_eq!(fast, direct, "division-free check disagrees with eq 8 stresses");
    fast
}
use dem_core::kinematics::{perp, PairFrame};
use dem_core::{BondParams, DVec2, Material};
use proptest::prelude::*;

fn params() -> BondParams {
    Material::table2().bond
}

prop_compose! {
    /// A bonded pair: radii in [4.5, 6.75] um, gap in [-0.2, 0.2] um, arbitrary direction.
    fn pair()(ri in 4.5e-6..6.75e-6, rj in 4.5e-6..6.75e-6, gap in -2e-7..2e-7,
              angle in -3.2..3.2f64, cx in -1e-3..1e-3, cy in -1e-3..1e-3)
        -> (DVec2, DVec2, f64, f64) {
        let xi = DVec2::new(cx, cy);
        let xj = xi + (ri + rj + gap) * DVec2::from_angle(angle);
        (xi, xj, ri, rj)
    }
}

proptest! {
    #[test]
    fn pure_increments_follow_the_stiffnesses(
        (xi, xj, ri, rj) in pair(), dn in -1e-9..1e-9f64, ds in -1e-9..1e-9f64, dth in -1e-5..1e-5f64,
    ) {
        let law = BondLaw::new(BondParams { tensile_strength: 1e30, cohesion: 1e30, ..params() });
        let s = BondSection::new(&law.params, ri, rj, 1.0);
        let f = PairFrame::ball_ball(xi, xj, ri, rj);
        let dt = 1e-10;
        // A normal opening dn, a shear slip ds of j's contact point, no rotation.
        let v = (dn * f.normal + ds * f.tangent) / dt;
        let u = update_bond(&law, &s, &f, (0.0, 0.0, 0.0), v, 0.0, dt);
        let tol = 1e-9;
        prop_assert!((u.normal - s.kn * s.area * dn).abs() <= tol * (s.kn * s.area * dn).abs() + 1e-30);
        prop_assert!((u.shear + s.ks * s.area * ds).abs() <= tol * (s.ks * s.area * ds).abs() + 1e-30);
        prop_assert_eq!(u.moment, 0.0);
        // A pure relative rotation gives the bending moment kn I dtheta.
        let u = update_bond(&law, &s, &f, (0.0, 0.0, 0.0), DVec2::ZERO, dth / dt, dt);
        prop_assert!((u.moment + s.kn * s.inertia * dth).abs() <= tol * (s.kn * s.inertia * dth).abs() + 1e-300);
    }

    #[test]
    fn rigid_motion_leaves_the_bond_state_unchanged(
        (xi, xj, ri, rj) in pair(), vx in -1.0..1.0f64, vy in -1.0..1.0f64, w in -1e5..1e5f64,
        fnb in -1.0..1.0f64, fsb in -1.0..1.0f64, mb in -1e-6..1e-6f64,
    ) {
        let law = BondLaw::new(BondParams { tensile_strength: 1e30, cohesion: 1e30, ..params() });
        let s = BondSection::new(&law.params, ri, rj, 1.0);
        let f = PairFrame::ball_ball(xi, xj, ri, rj);
        // Rigid body: v_j = v_i + w perp(x_j - x_i), both spinning at w.
        let vi = DVec2::new(vx, vy);
        let vj = vi + w * perp(xj - xi);
        let vrel = f.relative_velocity(vi, vj, w, w);
        let u = update_bond(&law, &s, &f, (fnb, fsb, mb), vrel, 0.0, 1e-10);
        // Round-off of the relative velocity only: |v| ~ w d ~ 1e0, times k A dt ~ 20.
        prop_assert!((u.normal - fnb).abs() < 1e-12 * (1.0 + w.abs()));
        prop_assert!((u.shear - fsb).abs() < 1e-12 * (1.0 + w.abs()));
        prop_assert_eq!(u.moment, mb);
    }

    #[test]
    fn forces_are_equal_and_opposite_and_moments_balance(
        (xi, xj, ri, rj) in pair(), fnb in -1.0..1.0f64, fsb in -1.0..1.0f64, mb in -1e-5..1e-5f64,
        ox in -1e-2..1e-2f64, oy in -1e-2..1e-2f64,
    ) {
        let law = BondLaw::new(BondParams { tensile_strength: 1e30, cohesion: 1e30, ..params() });
        let s = BondSection::new(&law.params, ri, rj, 1.0);
        let f = PairFrame::ball_ball(xi, xj, ri, rj);
        let u = update_bond(&law, &s, &f, (fnb, fsb, mb), DVec2::ZERO, 0.0, 1e-10);
        let fj = u.force.force_j;
        let fi = -fj;
        prop_assert_eq!(fi + fj, DVec2::ZERO);
        // Moment about an arbitrary point O of both forces and both couples.
        let o = DVec2::new(ox, oy);
        let total = (xi - o).perp_dot(fi) + (xj - o).perp_dot(fj) + u.force.moment_i + u.force.moment_j;
        let scale = (fj.length() * (xj - o).length().max((xi - o).length())).max(mb.abs()) + 1e-30;
        prop_assert!(total.abs() <= 1e-12 * scale, "moment residual {total:e} of scale {scale:e}");
    }

    #[test]
    fn breaks_exactly_at_strength_and_not_before(
        ri in 4.5e-6..6.75e-6f64, rj in 4.5e-6..6.75e-6f64, sc in 1e8..1e10f64, c in 1e8..1e10f64,
        phi in 0.0..1.2f64, sigma_n_frac in -0.5..0.5f64, eps in 1e-9..1e-3f64,
    ) {
        // Tension only (with a shear strength out of reach): break iff sigma >= sigma_c.
        let law = BondLaw::new(BondParams { tensile_strength: sc, cohesion: 1e30, ..params() });
        let s = BondSection::new(&law.params, ri, rj, 1.0);
        prop_assert_eq!(fails(&law, &s, sc * s.area * (1.0 - eps), 0.0, 0.0), None);
        prop_assert_eq!(fails(&law, &s, sc * s.area * (1.0 + eps), 0.0, 0.0), Some(BreakMode::Tensile));
        // Bending alone: sigma = beta |M| R / I.
        let m_c = sc * s.inertia / s.radius;
        prop_assert_eq!(fails(&law, &s, 0.0, 0.0, m_c * (1.0 - eps)), None);
        prop_assert_eq!(fails(&law, &s, 0.0, 0.0, -m_c * (1.0 + eps)), Some(BreakMode::Tensile));
        // Shear at a normal stress below sigma_c: strength c - sigma_n tan(phi). (With friction,
        // enough tension makes tau_c negative: that is the law, so sigma_n stays below c/tan.)
        let law = BondLaw::new(BondParams { tensile_strength: sc, cohesion: c, friction_angle: phi, ..params() });
        let sigma_n = sigma_n_frac.min(0.9 * c / sc / phi.tan().max(1e-12)) * sc;
        let tau_c = c - sigma_n * phi.tan();
        let fnb = sigma_n * s.area;
        prop_assert_eq!(fails(&law, &s, fnb, tau_c * s.area * (1.0 - eps), 0.0), None);
        prop_assert_eq!(
            fails(&law, &s, fnb, -tau_c * s.area * (1.0 + eps), 0.0),
            Some(BreakMode::Shear)
        );
    }
}

#[test]
fn a_broken_bond_carries_no_load() {
    let law = BondLaw::new(params());
    let (ri, rj) = (5e-6, 5e-6);
    let s = BondSection::new(&law.params, ri, rj, 1.0);
    let f = PairFrame::ball_ball(DVec2::ZERO, DVec2::new(ri + rj, 0.0), ri, rj);
    let dt = 1e-10;
    // Opening that overshoots sigma_c in one step.
    let dn = 2.0 * law.params.tensile_strength / s.kn;
    let u = update_bond(&law, &s, &f, (0.0, 0.0, 0.0), dn / dt * f.normal, 0.0, dt);
    assert_eq!(u.broke, Some(BreakMode::Tensile));
    assert_eq!(u.force.force_j, DVec2::ZERO);
    assert_eq!((u.force.moment_i, u.force.moment_j), (0.0, 0.0));
}

#[test]
fn section_matches_the_physics_brief() {
    let p = params();
    let s = BondSection::new(&p, 4.5e-6, 6e-6, 1.0);
    assert_eq!(s.radius, 4.5e-6);
    assert_eq!(s.area, 9e-6);
    approx::assert_relative_eq!(s.inertia, 2.0 / 3.0 * 4.5e-6f64.powi(3), max_relative = 1e-15);
    approx::assert_relative_eq!(s.kn, 211e9 / 10.5e-6, max_relative = 1e-15);
    approx::assert_relative_eq!(s.ks, s.kn / 1.21, max_relative = 1e-15);
}
