//! Carving pores into a synthetic bonded specimen: a dense triangular lattice of equal disks.

use dem_core::{Material, Stepper, World, WorldConfig};
use dem_defects::{
    carve, carve_mask, place, BoundaryPolicy, Ellipse, OverlapPolicy, Placement, PoreSpec, Rect,
};
use glam::DVec2;
use std::f64::consts::PI;

const R: f64 = 5e-6;
const S: f64 = 1e-5; // lattice spacing = one diameter: neighbours touch
const COLS: usize = 60;
const ROWS: usize = 52;

/// A bonded triangular lattice (`COLS x ROWS` disks, ~3000) with its neighbour pairs built,
/// and the specimen rectangle (one lattice cell per disk).
fn lattice() -> (World, Rect) {
    let mut world = World::new(Material::table2(), WorldConfig::default()).unwrap();
    let dy = S * 3f64.sqrt() / 2.0;
    for j in 0..ROWS {
        let shift = if j % 2 == 1 { 0.5 * S } else { 0.0 };
        for i in 0..COLS {
            world.add_particle(DVec2::new(R + shift + i as f64 * S, R + j as f64 * dy), R).unwrap();
        }
    }
    assert!(world.install_bonds() > 2 * COLS * ROWS);
    // One step at rest builds the neighbour-pair list so that pairs are carved too.
    Stepper::new().run(&mut world, 1).unwrap();
    assert!(!world.pairs().is_empty());
    let rect = Rect::from_size(COLS as f64 * S, ROWS as f64 * dy).unwrap();
    (world, rect)
}

/// Solid fraction of a dense triangular packing of touching disks, `pi / (2 sqrt 3)`.
fn solid_fraction() -> f64 {
    PI / (2.0 * 3f64.sqrt())
}

#[test]
fn carving_removes_the_pores_and_everything_attached() {
    let (mut world, rect) = lattice();
    let n0 = world.particles().len();
    assert_eq!(n0, COLS * ROWS);
    let spec = PoreSpec::new(5, 0.5, 4e-5).unwrap();
    let inner = Rect::try_new(rect.min + DVec2::splat(2.0 * S), rect.max - DVec2::splat(2.0 * S)).unwrap();
    let placement = Placement::new(inner)
        .with_overlap(OverlapPolicy::Reject { min_gap: 2.0 * S })
        .with_boundary(BoundaryPolicy::FullyInside);
    let pores = place(&spec, &placement, 2024).unwrap();

    // Bonds that should survive: both ends outside every pore.
    let mask = carve_mask(&world, &pores);
    let surviving_bonds = world.bonds().iter().filter(|b| !mask[b.i as usize] && !mask[b.j as usize]).count();
    let kept_positions: Vec<DVec2> =
        world.particles().pos().iter().zip(&mask).filter(|(_, &m)| !m).map(|(p, _)| *p).collect();

    let report = carve(&mut world, &pores, rect.area()).unwrap();
    let n1 = world.particles().len();

    // Counts.
    assert_eq!(report.pore_count, 5);
    assert_eq!(report.removed_particles, mask.iter().filter(|&&m| m).count());
    assert_eq!(n1, n0 - report.removed_particles);
    assert_eq!(report.remaining_particles, n1);
    assert_eq!(world.bonds().len(), surviving_bonds);
    assert!(report.removed_bonds > 0);

    // Survivors keep their order and positions.
    assert_eq!(world.particles().pos(), &kept_positions[..]);

    // No bond or pair references a removed particle, and none a missing index.
    for b in world.bonds() {
        assert!((b.i as usize) < n1 && (b.j as usize) < n1 && b.i < b.j);
    }
    for p in world.pairs() {
        assert!((p.i() as usize) < n1 && (p.j() as usize) < n1);
    }
    // No particle centre remains inside any pore.
    for &x in world.particles().pos() {
        assert!(pores.iter().all(|e| !e.contains(x)), "particle at {x} left inside a pore");
    }

    // Nominal measures (eqs 9, 13) and union (disjoint pores: exactly the sum).
    let total: f64 = pores.iter().map(Ellipse::area).sum();
    assert!((report.content - total / rect.area()).abs() < 1e-15);
    assert!((report.eccentricity - report.content / 2.0).abs() < 1e-15, "a = 2b gives q = p/2");
    assert!((report.density - 3.5 * report.content).abs() < 1e-15);
    assert_eq!(report.overlapping_pairs, 0);
    assert_eq!(report.pore_union_area, total);

    // Removed solid area vs pore area. Each removed disk stands for one lattice cell of area
    // S^2 sqrt(3)/2, so removed cells ~ pore area and removed solid ~ solid_fraction x pore
    // area. The cells of the removed centres differ from the ellipse only within the cell
    // circumradius S/sqrt(3) of its perimeter: error <= perimeter x 2 S/sqrt(3) (a band about
    // one particle diameter wide), here ~ 45 % of the pore area; the error is much smaller in
    // practice.
    let cell = S * S * 3f64.sqrt() / 2.0;
    let removed_cells = report.removed_particles as f64 * cell;
    let band: f64 = pores.iter().map(|e| e.perimeter() * 2.0 * S / 3f64.sqrt()).sum();
    assert!(
        (removed_cells - total).abs() <= band,
        "removed {removed_cells:e} vs pores {total:e}, band {band:e}"
    );
    let expected_solid = solid_fraction() * total;
    assert!(
        (report.removed_solid_area - expected_solid).abs() <= solid_fraction() * band,
        "solid {:e} vs {:e}",
        report.removed_solid_area,
        expected_solid
    );
    assert!((report.removed_solid_area - report.removed_particles as f64 * PI * R * R).abs() < 1e-20);
    assert!((report.removed_solid_fraction - report.removed_solid_area / rect.area()).abs() < 1e-15);
    // In practice the discretisation error is a few percent (0.1 % for this seed).
    assert!((removed_cells / total - 1.0).abs() < 0.05, "{}", removed_cells / total);

    // The report serialises.
    let _json = format!("{report:?}");
}

#[test]
fn overlapping_pores_report_their_union() {
    let (mut world, rect) = lattice();
    let c = DVec2::new(3e-4, 2.2e-4);
    let pores = [
        Ellipse::new(c, 8e-5, 4e-5, 0.0).unwrap(),
        Ellipse::new(c + DVec2::new(6e-5, 0.0), 8e-5, 4e-5, 1.0).unwrap(),
    ];
    let report = carve(&mut world, &pores, rect.area()).unwrap();
    let total: f64 = pores.iter().map(Ellipse::area).sum();
    assert_eq!(report.overlapping_pairs, 1);
    assert!(report.pore_union_area < total);
    assert!((report.union_content - report.pore_union_area / rect.area()).abs() < 1e-15);
    // Removed cells follow the union, not the sum.
    let cell = S * S * 3f64.sqrt() / 2.0;
    let removed = report.removed_particles as f64 * cell;
    assert!((removed / report.pore_union_area - 1.0).abs() < 0.1, "{}", removed / report.pore_union_area);
    assert!((removed / total - 1.0).abs() > (removed / report.pore_union_area - 1.0).abs());
}

#[test]
fn carving_nothing_changes_nothing_and_bad_area_is_an_error() {
    let (mut world, rect) = lattice();
    let before = world.clone();
    let report = carve(&mut world, &[], rect.area()).unwrap();
    assert_eq!((report.removed_particles, report.removed_bonds, report.pore_count), (0, 0, 0));
    assert_eq!(report.content, 0.0);
    assert_eq!(world.particles().pos(), before.particles().pos());
    assert_eq!(world.bonds(), before.bonds());
    for a in [0.0, -1.0, f64::NAN] {
        assert!(carve(&mut world, &[], a).is_err());
    }
}
