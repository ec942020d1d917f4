//! The pairs' links to their bonds after each edit of the bonds or particles, between the
//! edit and the next neighbour-list rebuild: every link names the intact bond of the pair's
//! own two particles, and a pair with an intact bond links it. Before these edits relinked
//! the pairs, a removal or an added bond shifted the bond list under the links.

mod common;

use dem_core::{DVec2, Stepper, World, WorldConfig};

const S: f64 = 11.25e-6;

/// Checks every pair's link against a binary search of the bond list; returns how many
/// pairs link a bond.
fn assert_links_right(world: &World, after: &str) -> usize {
    let bonds = world.bonds();
    let mut linked = 0;
    for pair in world.pairs() {
        let own = bonds
            .binary_search_by(|b| (b.i, b.j).cmp(&(pair.i(), pair.j())))
            .ok()
            .filter(|&k| !bonds[k].broken);
        let link = pair.bond().map(|b| b as usize);
        assert_eq!(
            link,
            own,
            "after {after}: pair ({}, {}) links {:?}, its intact bond is {own:?}",
            pair.i(),
            pair.j(),
            link
        );
        linked += usize::from(link.is_some());
    }
    linked
}

#[test]
fn every_edit_leaves_each_pair_linked_to_its_own_bond() {
    let mut world = common::lattice_world(16, 16, S, 11, WorldConfig::default());
    world.install_bonds();
    common::shake(&mut world, 0.05, 3);
    let mut stepper = Stepper::new();
    stepper.run(&mut world, 20).unwrap();
    let intact = world.bonds().iter().filter(|b| !b.broken).count();
    assert!(intact > 600, "{intact} intact bonds");
    assert_eq!(assert_links_right(&world, "stepping"), intact, "a fresh list links every intact bond");

    // A bond between two far particles (not a pair of the list) lands in the middle of the
    // bond list and shifts every later index.
    let n = world.particles().len();
    assert!(world.add_bond(3, n - 5).unwrap());
    assert_eq!(assert_links_right(&world, "add_bond"), intact, "the new bond's pair is not listed yet");

    // Removing every seventh particle drops bonds and pairs and renumbers both.
    let mask: Vec<bool> = (0..n).map(|k| k % 7 == 3).collect();
    world.remove_particles(&mask).unwrap();
    let linked = assert_links_right(&world, "remove_particles");
    assert!(linked > 0 && linked < intact, "{linked} of {intact}");

    // A cut through the middle.
    let cut = world.cut_bonds(DVec2::new(7.6 * S, -S), DVec2::new(7.6 * S, 20.0 * S)).unwrap();
    assert!(cut > 10, "{cut}");
    assert_links_right(&world, "cut_bonds");

    // Renumbering in cell order sorts both lists again; install_bonds with a larger gap adds
    // bonds for listed pairs.
    world.sort_by_cell();
    assert_links_right(&world, "sort_by_cell");
    let before = world.bonds().len();
    let mut material = *world.material();
    material.bond_gap = 0.2 * S;
    world.set_material_keeping_strains(material).unwrap();
    let added = world.install_bonds();
    assert!(added > 0, "a larger gap bonds more pairs");
    let linked = assert_links_right(&world, "install_bonds");
    assert!(linked > before - 10, "{linked} links, {before} bonds before");

    // The next step rebuilds the list; it links every intact bond, and stepping goes on.
    stepper.run(&mut world, 5).unwrap();
    let intact = world.bonds().iter().filter(|b| !b.broken).count();
    assert_eq!(assert_links_right(&world, "the rebuild"), intact);
}
