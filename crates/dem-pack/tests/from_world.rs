//! `Assembly::from_world`: a packed specimen's own world and rectangle give back its counts
//! and porosity (measured independently by the genesis), and bad worlds are refused naming
//! what is wrong.

use dem_core::{DVec2, Rect, Wall};
use dem_pack::{pack, Assembly, PackSpec};

fn small() -> Assembly {
    pack(&PackSpec { width: 0.5e-3, height: 1e-3, resolution: 4.0, seed: 3, ..PackSpec::default() }).unwrap()
}

#[test]
fn a_packed_world_measures_as_its_genesis_reported() {
    let a = small();
    let b = Assembly::from_world(a.world.clone(), a.specimen, a.report.resolution).unwrap();
    assert_eq!(b.report.particles, a.report.particles);
    assert_eq!(b.report.bonds, a.world.intact_bonds());
    approx::assert_relative_eq!(b.report.porosity, a.report.porosity, max_relative = 1e-12);
    approx::assert_relative_eq!(
        b.report.bonds_per_particle,
        a.report.bonds_per_particle,
        max_relative = 1e-12
    );
    assert_eq!(b.report.radius_range, a.report.radius_range);
    assert_eq!(b.world, a.world);
    assert!(b.report.stages.is_empty() && b.report.seed == 0);
}

#[test]
fn worlds_that_are_no_specimen_are_refused_naming_the_field() {
    let a = small();
    let err = |w, r: Rect, f| Assembly::from_world(w, r, f).unwrap_err().to_string();
    let mut walled = a.world.clone();
    walled.add_wall(Wall::segment(DVec2::ZERO, DVec2::X).unwrap()).unwrap();
    assert!(err(walled, a.specimen, 4.0).contains("world.walls"));
    let inside = Rect::new(DVec2::ZERO, DVec2::splat(1e-4));
    assert!(err(a.world.clone(), inside, 4.0).contains("particle centre"));
    assert!(err(a.world.clone(), a.specimen, 0.0).contains("resolution"));
}
