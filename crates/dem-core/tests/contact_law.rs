//! Property tests of the linear contact law (eq 4): never tensile, Coulomb cap, no force
//! once separated; and the deformability stiffnesses.

use dem_core::contact::{ball_ball_stiffness, ball_wall_stiffness, linear_contact, ContactInput};
use dem_core::kinematics::PairFrame;
use dem_core::{ContactParams, DVec2, Material};
use proptest::prelude::*;

fn input(p: &ContactParams, ri: f64, rj: f64, v: DVec2, dn: f64, ds: f64) -> ContactInput {
    ContactInput {
        stiffness: ball_ball_stiffness(p, ri, rj, 1.0),
        friction: p.friction,
        relative_velocity: v,
        dt: 1e-10,
        dashpot_normal: dn,
        dashpot_shear: ds,
    }
}

proptest! {
    #[test]
    fn contact_force_is_never_tensile_and_obeys_coulomb(
        ri in 4.5e-6..6.75e-6f64, rj in 4.5e-6..6.75e-6f64, overlap in -5e-7..5e-7f64,
        angle in -3.2..3.2f64, vx in -10.0..10.0f64, vy in -10.0..10.0f64,
        shear_old in -1e5..1e5f64, mu in 0.0..2.0f64, c_n in 0.0..10.0f64, steps in 1usize..20,
    ) {
        let p = ContactParams { friction: mu, ..Material::table2().contact };
        let xj = (ri + rj - overlap) * DVec2::from_angle(angle);
        let f = PairFrame::ball_ball(DVec2::ZERO, xj, ri, rj);
        let inp = input(&p, ri, rj, DVec2::new(vx, vy), c_n, 0.0);
        let mut shear = shear_old;
        for _ in 0..steps {
            let out = linear_contact(&f, shear, &inp);
            let fnormal = out.force.force_j.dot(f.normal);
            let fshear = out.force.force_j.dot(f.tangent);
            // Each projection picks up the other component times `tangent . normal`, which is
            // zero only to a few ulp: a dashpot-clamped zero normal force with a shear force
            // reads as about -1e-16 |F|. Anything beyond rounding is a violation.
            let rounding = 4.0 * f64::EPSILON * out.force.force_j.length();
            prop_assert!(fnormal >= -rounding, "tensile normal force {fnormal:e}");
            prop_assert!(out.shear.abs() <= mu * out.normal * (1.0 + 1e-12) + 1e-300);
            prop_assert!(fshear.abs() <= mu * out.normal * (1.0 + 1e-12) + rounding);
            if overlap <= 0.0 {
                prop_assert_eq!(out.force.force_j, DVec2::ZERO);
                prop_assert_eq!(out.shear, 0.0);
            } else {
                prop_assert!((out.normal - inp.stiffness.kn * f.overlap).abs() <= 1e-12 * out.normal);
            }
            shear = out.shear;
        }
    }
}

#[test]
fn deformability_stiffness_of_ball_ball_and_ball_wall() {
    let p = Material::table2().contact;
    let k = ball_ball_stiffness(&p, 5e-6, 5e-6, 1.0);
    approx::assert_relative_eq!(k.kn, 211e9, max_relative = 1e-15); // A = 2R, L = 2R
    approx::assert_relative_eq!(k.ks, 211e9 / 1.21, max_relative = 1e-15);
    let k = ball_ball_stiffness(&p, 4.5e-6, 6.75e-6, 1.0);
    approx::assert_relative_eq!(k.kn, 2.0 * 4.5e-6 * 211e9 / 11.25e-6, max_relative = 1e-15);
    let kw = ball_wall_stiffness(&p, 1.0);
    approx::assert_relative_eq!(
        kw.kn,
        2.0 * ball_ball_stiffness(&p, 5e-6, 5e-6, 1.0).kn,
        max_relative = 1e-15
    );
}

#[test]
fn shear_spring_then_slip() {
    // Slide j tangentially: the shear force grows by ks v dt per step, then sticks at mu Fn.
    let p = Material::table2().contact;
    let (ri, rj) = (5e-6, 5e-6);
    let f = PairFrame::ball_ball(DVec2::ZERO, DVec2::new(ri + rj - 1e-8, 0.0), ri, rj);
    let v = 0.1;
    let inp = input(&p, ri, rj, DVec2::new(0.0, v), 0.0, 0.0);
    let out = linear_contact(&f, 0.0, &inp);
    approx::assert_relative_eq!(out.shear, -inp.stiffness.ks * v * inp.dt, max_relative = 1e-12);
    let mut s = 0.0;
    for _ in 0..100_000 {
        s = linear_contact(&f, s, &inp).shear;
    }
    approx::assert_relative_eq!(s, -p.friction * inp.stiffness.kn * 1e-8, max_relative = 1e-9);
}
