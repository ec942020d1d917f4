//! `World::cut_bonds`: the bonds a straight cut removes, checked against an independent
//! count, and what a cut specimen does under load.

mod common;

use dem_core::{CoreError, DVec2, Stepper, World, WorldConfig};

const S: f64 = 11.25e-6;

/// Bonds whose centre line meets the vertical line `x = x0` at a height in `y0..=y1`, by
/// interpolation along each bond (a different computation from the cut's orientation test).
fn crossing_vertical(world: &World, x0: f64, y0: f64, y1: f64) -> usize {
    let pos = world.particles().pos();
    world
        .bonds()
        .iter()
        .filter(|b| {
            let (p, q) = (pos[b.i as usize], pos[b.j as usize]);
            if (p.x - x0) * (q.x - x0) >= 0.0 {
                return false;
            }
            let y = p.y + (q.y - p.y) * (x0 - p.x) / (q.x - p.x);
            (y0..=y1).contains(&y)
        })
        .count()
}

#[test]
fn a_cut_removes_exactly_the_bonds_that_cross_it() {
    let mut world = common::lattice_world(20, 20, S, 7, WorldConfig::default());
    world.install_bonds();
    let total = world.bonds().len();
    let (x0, y0, y1) = (9.7 * S, -S, 8.3 * S);
    let expected = crossing_vertical(&world, x0, y0, y1);
    assert!(expected >= 10, "the cut should meet a dozen bonds, met {expected}");
    let cut = world.cut_bonds(DVec2::new(x0, y0), DVec2::new(x0, y1)).unwrap();
    assert_eq!(cut, expected);
    assert_eq!(world.bonds().len(), total - cut);
    assert_eq!(crossing_vertical(&world, x0, y0, y1), 0);
    // The other bonds are untouched, and a second identical cut finds nothing.
    assert_eq!(world.cut_bonds(DVec2::new(x0, y1), DVec2::new(x0, y0)).unwrap(), 0);
    assert!(world.cracks().is_empty(), "a cut is not a break");
}

#[test]
fn a_cut_inside_the_block_stops_at_its_endpoints_and_keeps_the_pair_links_valid() {
    let mut world = common::lattice_world(20, 20, S, 5, WorldConfig::default());
    // One step builds the neighbour list, so that the pairs link to their bonds.
    Stepper::new().step(&mut world).unwrap();
    let (x0, y0, y1) = (9.7 * S, 4.1 * S, 11.6 * S);
    let expected = crossing_vertical(&world, x0, y0, y1);
    assert!(expected >= 8, "{expected}");
    let cut = world.cut_bonds(DVec2::new(x0, y0), DVec2::new(x0, y1)).unwrap();
    assert_eq!(cut, expected);
    // Bonds crossing the same line below and above the cut are still there.
    assert!(crossing_vertical(&world, x0, -S, y0 - 0.5 * S) > 0);
    assert!(crossing_vertical(&world, x0, y1 + 0.5 * S, 30.0 * S) > 0);
    // Every pair that links a bond links the bond of its own two particles.
    let bonds = world.bonds();
    let mut linked = 0;
    for pair in world.pairs() {
        if let Some(bond) = pair.bond() {
            let b = &bonds[bond as usize];
            assert_eq!((b.i, b.j), (pair.i(), pair.j()));
            linked += 1;
        }
    }
    assert_eq!(linked, bonds.len(), "each remaining bond is linked once");
}

#[test]
fn a_cut_through_the_whole_block_frees_one_half_from_the_other() {
    // Equal radii, no jitter: every neighbour gap is 0.1 S, so no contact and no initial bond
    // force; a force on the left half can only come through the cut.
    let mut world = common::lattice_world_with(12, 6, S, (0.9, 0.9), 0.0, 3, WorldConfig::default());
    let x0 = 5.7 * S;
    world.cut_bonds(DVec2::new(x0, -10.0 * S), DVec2::new(x0, 10.0 * S)).unwrap();
    // Pull the right half away: the left half must stay at rest (no bond left to pull it,
    // and the opening faces lose contact at once).
    let n = world.particles().len();
    for k in 0..n {
        if world.particles().pos()[k].x > x0 {
            world.set_velocity(k, DVec2::new(1.0, 0.0)).unwrap();
        }
    }
    let mut stepper = Stepper::new();
    stepper.run(&mut world, 200).unwrap();
    let p = world.particles();
    for k in 0..n {
        if p.pos()[k].x < x0 {
            assert_eq!(p.vel()[k], DVec2::ZERO, "particle {k} of the left half moved");
        }
    }
    assert_eq!(world.intact_bonds(), world.bonds().len(), "no bond broke");
}

#[test]
fn a_degenerate_or_non_finite_cut_is_refused() {
    let mut world = common::lattice_world(4, 4, S, 1, WorldConfig::default());
    world.install_bonds();
    let p = DVec2::new(S, S);
    assert!(matches!(world.cut_bonds(p, p), Err(CoreError::InvalidParameter { field: "cut length", .. })));
    assert!(matches!(
        world.cut_bonds(DVec2::new(f64::NAN, 0.0), p),
        Err(CoreError::InvalidParameter { field: "cut.a.x", .. })
    ));
    assert!(matches!(
        world.cut_bonds(p, DVec2::new(0.0, f64::INFINITY)),
        Err(CoreError::InvalidParameter { field: "cut.b.y", .. })
    ));
}
