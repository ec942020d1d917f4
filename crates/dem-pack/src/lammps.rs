//! Export of an [`Assembly`] as a LAMMPS data file (`atom_style bpm/sphere`, `units si`,
//! 2D) with its intact bonds, so that a specimen can be cross-checked in another DEM code.
//! Column meanings, the mass convention and the differences are in `docs/io.md`.

use crate::assembly::Assembly;
use crate::error::{PackError, Result};
use std::fmt::Write;
use std::path::Path;

/// The data file text. Atoms are `id molecule type diameter density x y z` (bpm/sphere
/// order), one molecule and one atom type; `density` is chosen per atom so that LAMMPS's
/// sphere mass `density 4/3 pi R^3` equals the disk mass `rho pi R^2 t`. Positions are in
/// the plane `z = 0`; the box spans the specimen rectangle (grown to hold every disk) in x
/// and y and `[-t/2, t/2]` in z. Velocities are `id vx vy vz wx wy wz`. Bonds are
/// `id type atom1 atom2` for every intact bond, one bond type.
pub fn lammps_data(assembly: &Assembly) -> String {
    let w = &assembly.world;
    let p = w.particles();
    let t = w.config().thickness;
    let rho = w.material().density;
    let (mut lo, mut hi) = (assembly.specimen.min, assembly.specimen.max);
    for (x, r) in p.pos().iter().zip(p.radius()) {
        lo = lo.min(*x - dem_core::DVec2::splat(*r));
        hi = hi.max(*x + dem_core::DVec2::splat(*r));
    }
    let bonds: Vec<_> = w.bonds().iter().filter(|b| !b.broken).collect();
    let mut s = String::with_capacity(96 * (p.len() + bonds.len()) + 1024);
    let _ = writeln!(
        s,
        "ceramdem assembly: {} disks, {} bonds, 2D, SI units, thickness t = {t:?} m, solid density {rho:?} kg/m^3, \
         bond radius multiplier {:?}, bond gap {:?} m",
        p.len(),
        bonds.len(),
        w.material().bond.radius_multiplier,
        w.material().bond_gap
    );
    s.push('\n');
    let _ = writeln!(s, "{} atoms", p.len());
    let _ = writeln!(s, "{} bonds", bonds.len());
    s.push_str("1 atom types\n1 bond types\n\n");
    let _ = writeln!(s, "{:?} {:?} xlo xhi", lo.x, hi.x);
    let _ = writeln!(s, "{:?} {:?} ylo yhi", lo.y, hi.y);
    let _ = writeln!(s, "{:?} {:?} zlo zhi", -0.5 * t, 0.5 * t);
    s.push_str("\nAtoms # bpm/sphere\n\n");
    for k in 0..p.len() {
        let r = p.radius()[k];
        let density = 3.0 * rho * t / (4.0 * r);
        let x = p.pos()[k];
        let _ = writeln!(s, "{} 1 1 {:?} {density:?} {:?} {:?} 0", k + 1, 2.0 * r, x.x, x.y);
    }
    s.push_str("\nVelocities\n\n");
    for k in 0..p.len() {
        let (v, om) = (p.vel()[k], p.omega()[k]);
        let _ = writeln!(s, "{} {:?} {:?} 0 0 0 {om:?}", k + 1, v.x, v.y);
    }
    if !bonds.is_empty() {
        s.push_str("\nBonds\n\n");
        for (k, b) in bonds.iter().enumerate() {
            let _ = writeln!(s, "{} 1 {} {}", k + 1, b.i + 1, b.j + 1);
        }
    }
    s
}

/// Writes [`lammps_data`] to `path` atomically; the error names the file.
pub fn write_lammps_data(assembly: &Assembly, path: &Path) -> Result<()> {
    dem_core::files::write_atomic(path, lammps_data(assembly).as_bytes()).map_err(|e| PackError::File {
        path: path.display().to_string(),
        reason: match e {
            dem_core::CoreError::File { reason, .. } => reason,
            other => other.to_string(),
        },
    })
}
