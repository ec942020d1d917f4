//! `World::set_material_keeping_strains`: a specimen re-materialised with every stiffness and
//! strength doubled is the same specimen at twice the forces, exactly.

mod common;

use dem_core::{DVec2, Stepper, TimeStep, Wall, World, WorldConfig};

/// A 400-disk bonded block squeezed by two platens for 300 steps (contacts, wall contacts and
/// bonds all carry load).
fn loaded() -> World {
    let s = 11.25e-6;
    let mut w = common::lattice_world(20, 20, s, 3, WorldConfig::default());
    common::shake(&mut w, 0.5, 4);
    let top = 19.0 * s * 3f64.sqrt() / 2.0 + 0.5 * s;
    let wt = Wall::segment(DVec2::new(-s, top), DVec2::new(21.0 * s, top)).unwrap();
    let wb = Wall::segment(DVec2::new(-s, -0.5 * s), DVec2::new(21.0 * s, -0.5 * s)).unwrap();
    w.add_wall(wt.with_velocity(DVec2::new(0.0, -2.0))).unwrap();
    w.add_wall(wb.with_velocity(DVec2::new(0.0, 2.0))).unwrap();
    let mut st = Stepper::new();
    st.step(&mut w).unwrap();
    // A fixed step below the critical step of the stiffer material too.
    let mut c = *w.config();
    c.timestep = TimeStep::Fixed(0.5 * w.clock().dt);
    w.set_config(c).unwrap();
    st.run(&mut w, 300).unwrap();
    w
}

#[test]
fn doubling_every_stiffness_and_strength_doubles_every_force_exactly() {
    let a0 = loaded();
    let mut m = *a0.material();
    m.contact.emod *= 2.0;
    m.bond.emod *= 2.0;
    m.bond.tensile_strength *= 2.0;
    m.bond.cohesion *= 2.0;
    let mut b = a0.clone();
    b.set_material_keeping_strains(m).unwrap();
    for (x, y) in a0.bonds().iter().zip(b.bonds()) {
        assert_eq!((2.0 * x.normal, 2.0 * x.shear, 2.0 * x.moment), (y.normal, y.shear, y.moment));
    }
    let mut a = a0.clone();
    Stepper::new().step(&mut a).unwrap();
    Stepper::new().step(&mut b).unwrap();
    let (fa, fb) = (a.particles().force(), b.particles().force());
    let loaded = fa.iter().filter(|f| f.length() > 0.0).count();
    assert!(loaded > 300, "only {loaded} particles carry force");
    for (k, (x, y)) in fa.iter().zip(fb).enumerate() {
        assert_eq!(2.0 * *x, *y, "force on particle {k}");
    }
    assert!(a.walls()[0].force.y > 0.0);
    assert_eq!(2.0 * a.walls()[0].force, b.walls()[0].force);
}

#[test]
fn stiffness_ratio_and_radius_multiplier_rescale_each_bond_component() {
    let a = loaded();
    let mut m = *a.material();
    m.bond.kratio *= 1.5;
    m.bond.radius_multiplier *= 0.5;
    m.contact.kratio *= 2.0;
    let mut b = a.clone();
    b.set_material_keeping_strains(m).unwrap();
    let loaded = a.bonds().iter().filter(|x| x.moment != 0.0 && x.shear != 0.0).count();
    assert!(loaded > 100);
    for (x, y) in a.bonds().iter().zip(b.bonds()) {
        assert_eq!(y.normal, x.normal * 0.5);
        assert_eq!(y.shear, x.shear * (0.5 / 1.5));
        assert_eq!(y.moment, x.moment * (0.5 * 0.5 * 0.5));
    }
    for (x, y) in a.pairs().iter().zip(b.pairs()) {
        assert_eq!(y.shear(), x.shear() * 0.5);
    }
    let mut bad = m;
    bad.bond.kratio = -1.0;
    assert!(b.set_material_keeping_strains(bad).is_err());
}

#[test]
fn a_new_thickness_rescales_the_masses_and_leaves_the_motion_unchanged() {
    // Masses, stiffnesses, bond sections and damping forces all scale with t (docs/model.md,
    // section 1), and doubling is exact in floating point: a slab twice as thick moves
    // bit-identically, with every force doubled. Without the mass update of `set_config`
    // the thicker slab would be twice as stiff for the same mass and move differently.
    let s = 11.25e-6;
    let mut thin = common::lattice_world(12, 12, s, 5, WorldConfig::default());
    common::shake(&mut thin, 0.5, 6);
    let mut thick = thin.clone();
    let c = WorldConfig { thickness: 2.0, ..*thin.config() };
    thick.set_config(c).unwrap();
    for (m1, m2) in thin.particles().mass().iter().zip(thick.particles().mass()) {
        assert_eq!(2.0 * m1, *m2);
    }
    let top = 11.0 * s * 3f64.sqrt() / 2.0 + 0.5 * s;
    for w in [&mut thin, &mut thick] {
        let wt = Wall::segment(DVec2::new(-s, top), DVec2::new(13.0 * s, top)).unwrap();
        w.add_wall(wt.with_velocity(DVec2::new(0.0, -2.0))).unwrap();
        Stepper::new().run(w, 400).unwrap();
    }
    assert!(thin.cracks().len() < thin.bonds().len(), "the specimen holds together");
    assert_eq!(thin.particles().pos(), thick.particles().pos());
    assert_eq!(2.0 * thin.walls()[0].force.y, thick.walls()[0].force.y);
    assert!(thin.walls()[0].force.y > 0.0, "the platen pressed on the slab");
}
