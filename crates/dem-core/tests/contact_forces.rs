//! `contact_forces` against the linear contact law by hand (`kn = t E*` for equal disks,
//! PFC's deformability method) and against the stepper's own force on each disk.

use dem_core::contact_forces::contact_forces;
use dem_core::{DVec2, DampingParams, Fixity, Material, Stepper, TimeStep, World, WorldConfig};

fn pair_world(r: f64, overlap: f64, angle: f64) -> World {
    let config = WorldConfig {
        damping: DampingParams::NONE,
        timestep: TimeStep::Fixed(1e-12),
        ..WorldConfig::default()
    };
    let mut w = World::new(Material::table2(), config).unwrap();
    let d = 2.0 * r - overlap;
    w.add_particle(DVec2::ZERO, r).unwrap();
    w.add_particle(DVec2::new(d * angle.cos(), d * angle.sin()), r).unwrap();
    for k in 0..2 {
        w.set_fixity(k, Fixity::ALL).unwrap();
    }
    w
}

#[test]
fn an_overlapping_pair_carries_kn_times_the_overlap_along_its_normal() {
    let (r, overlap, angle) = (5e-6, 2e-8, 0.6);
    let mut w = pair_world(r, overlap, angle);
    Stepper::new().step(&mut w).unwrap();
    let forces = contact_forces(&w);
    assert_eq!(forces.len(), 1);
    let c = forces[0];
    let m = Material::table2();
    let t = w.config().thickness;
    // Equal disks: A = 2 t R, L = 2 R, so kn = t E*.
    let expected = t * m.contact.emod * overlap;
    approx::assert_relative_eq!(c.normal_force, expected, max_relative = 1e-9);
    assert_eq!(c.shear_force, 0.0);
    approx::assert_relative_eq!(c.normal.x, angle.cos(), max_relative = 1e-12);
    approx::assert_relative_eq!(c.normal.y, angle.sin(), max_relative = 1e-12);
    // The contact point is midway between equal disks.
    let mid = 0.5 * (w.particles().pos()[0] + w.particles().pos()[1]);
    assert!(c.point.distance(mid) < 1e-15);
    // The stepper's force on disk j is the same push, away from i.
    let on_j = w.particles().force()[1];
    approx::assert_relative_eq!(c.force_on_j().x, on_j.x, max_relative = 1e-9);
    approx::assert_relative_eq!(c.force_on_j().y, on_j.y, max_relative = 1e-9);
}

#[test]
fn disks_apart_carry_no_contact_force() {
    let mut w = pair_world(5e-6, -1e-7, 0.0);
    Stepper::new().step(&mut w).unwrap();
    assert!(contact_forces(&w).is_empty());
}
