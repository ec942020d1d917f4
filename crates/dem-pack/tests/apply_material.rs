//! `Assembly::apply_material`: a calibrated material on a specimen packed with another one.
//! A larger bond gap bonds exactly the unbonded pairs within it (checked against a brute-force
//! count over all pairs), without load; a smaller one is refused by name.

use dem_pack::{pack, PackError, PackSpec};

#[test]
fn a_larger_gap_bonds_exactly_the_further_pairs_it_reaches_without_load() {
    let spec = PackSpec { width: 0.6e-3, height: 1.2e-3, resolution: 4.0, seed: 3, ..PackSpec::default() };
    let mut a = pack(&spec).unwrap();
    let before = a.world.bonds().len();
    let mut m = *a.world.material();
    // The genesis gap is at resolution F: back to resolution 1, then 3x.
    m.bond_gap = 3.0 * a.world.material().bond_gap / spec.resolution;
    m.bond.tensile_strength *= 1.1;
    let gap = m.bond_gap * spec.resolution;
    let p = a.world.particles();
    let (x, r) = (p.pos(), p.radius());
    let bonded: std::collections::HashSet<(u32, u32)> = a.world.bonds().iter().map(|b| (b.i, b.j)).collect();
    let mut expected = 0;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let surface_gap = x[i].distance(x[j]) - r[i] - r[j];
            if surface_gap <= gap && !bonded.contains(&(i as u32, j as u32)) {
                expected += 1;
            }
        }
    }
    assert!(expected > 0, "nothing to bond: the test would prove nothing");
    let added = a.apply_material(m).unwrap();
    assert_eq!(added, expected);
    assert_eq!(a.world.bonds().len(), before + added);
    let new: Vec<_> = a.world.bonds().iter().filter(|b| !bonded.contains(&(b.i, b.j))).collect();
    assert!(new.iter().all(|b| b.normal == 0.0 && b.shear == 0.0 && b.moment == 0.0 && !b.broken));
    assert_eq!(a.world.material().bond_gap, gap);
    assert_eq!(a.world.material().bond.tensile_strength, m.bond.tensile_strength);
    // The same gap again adds nothing.
    assert_eq!(a.apply_material(m).unwrap(), 0);
}

#[test]
fn a_smaller_gap_is_refused_naming_the_field() {
    let spec = PackSpec { width: 0.6e-3, height: 1.2e-3, resolution: 4.0, seed: 3, ..PackSpec::default() };
    let mut a = pack(&spec).unwrap();
    let mut m = *a.world.material();
    m.bond_gap = 0.5 * a.world.material().bond_gap / spec.resolution;
    match a.apply_material(m) {
        Err(PackError::InvalidParameter { field, .. }) => assert_eq!(field, "material.bond_gap"),
        other => panic!("expected an InvalidParameter error, got {other:?}"),
    }
}
