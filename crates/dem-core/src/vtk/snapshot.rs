//! One snapshot of a [`World`] as four PolyData parts: particles (points with their state),
//! intact bonds (lines between particle centres), cracks (broken bonds as crack segments) and
//! walls (segments). Array names and units are listed in `docs/io.md`.

use super::polydata::{DataArray, Encoding, PolyData};
use crate::bond_record::BreakMode;
use crate::error::{CoreError, Result};
use crate::measure::bonds_per_particle;
use crate::particle_stress::particle_stresses;
use crate::world::World;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The parts of a snapshot, one `.vtp` file each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Part {
    /// Particles as points (with vertex cells).
    Particles,
    /// Intact bonds as lines between the particle centres.
    Bonds,
    /// Broken bonds as crack segments.
    Cracks,
    /// Walls as segments.
    Walls,
}

impl Part {
    /// Every part, in file and `.pvd` part order.
    pub const ALL: [Part; 4] = [Part::Particles, Part::Bonds, Part::Cracks, Part::Walls];

    /// File-name suffix and block name.
    pub fn name(self) -> &'static str {
        match self {
            Part::Particles => "particles",
            Part::Bonds => "bonds",
            Part::Cracks => "cracks",
            Part::Walls => "walls",
        }
    }
}

/// Particles: points at the centres, one vertex cell each. Point arrays: `id`, `radius` (m),
/// `velocity` (m/s), `displacement` from `reference` (m, zero without one), `rotation` (rad),
/// `angular_velocity` (rad/s), `bond_count`, `fixity` (bit flags), `stress_xx`, `stress_yy`,
/// `stress_xy` (Pa, tension positive, see [`particle_stresses`]).
pub fn particles(world: &World, reference: Option<&[DVec2]>) -> Result<PolyData> {
    let p = world.particles();
    let n = p.len();
    let disp: Vec<DVec2> = match reference {
        Some(r) if r.len() == n => p.pos().iter().zip(r).map(|(x, x0)| *x - *x0).collect(),
        Some(r) => {
            return Err(CoreError::IndexOutOfRange { what: "reference position", index: r.len(), len: n })
        }
        None => vec![DVec2::ZERO; n],
    };
    let stress = particle_stresses(world);
    Ok(PolyData {
        points: p.pos().to_vec(),
        verts: (0..n as u32).collect(),
        lines: Vec::new(),
        point_data: vec![
            DataArray::integers("id", (0..n as i64).collect()),
            DataArray::scalars("radius", p.radius().to_vec()),
            DataArray::vectors("velocity", p.vel().iter().copied()),
            DataArray::vectors("displacement", disp),
            DataArray::scalars("rotation", p.angle().to_vec()),
            DataArray::scalars("angular_velocity", p.omega().to_vec()),
            DataArray::integers("bond_count", bonds_per_particle(world).iter().map(|&c| c as i64).collect()),
            DataArray::integers("fixity", p.fixity().iter().map(|f| f.0 as i64).collect()),
            DataArray::scalars("stress_xx", stress.iter().map(|s| s.xx).collect()),
            DataArray::scalars("stress_yy", stress.iter().map(|s| s.yy).collect()),
            DataArray::scalars("stress_xy", stress.iter().map(|s| s.xy).collect()),
        ],
        cell_data: Vec::new(),
    })
}

/// Intact bonds: the particle centres as points, one line per intact bond. Cell arrays:
/// `bond` (index in the world's bond list), `normal_force` (N, tension
/// positive), `shear_force` (N), `moment` (N m).
pub fn bonds(world: &World) -> PolyData {
    let intact: Vec<(usize, &crate::bond_record::Bond)> =
        world.bonds().iter().enumerate().filter(|(_, b)| !b.broken).collect();
    PolyData {
        points: world.particles().pos().to_vec(),
        verts: Vec::new(),
        lines: intact.iter().map(|(_, b)| [b.i, b.j]).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            DataArray::integers("bond", intact.iter().map(|(k, _)| *k as i64).collect()),
            DataArray::scalars("normal_force", intact.iter().map(|(_, b)| b.normal).collect()),
            DataArray::scalars("shear_force", intact.iter().map(|(_, b)| b.shear).collect()),
            DataArray::scalars("moment", intact.iter().map(|(_, b)| b.moment).collect()),
        ],
    }
}

/// Cracks of the crack log: a segment of the crack's length through its midpoint along its
/// orientation. Cell arrays: `mode` (0 tensile, 1 shear), `step`, `time` (s), `length` (m),
/// `orientation` (rad), `i`, `j` (particle indices when it broke).
pub fn cracks(world: &World) -> PolyData {
    let c = world.cracks();
    let points = c
        .iter()
        .flat_map(|e| {
            let half = 0.5 * e.length * DVec2::new(e.orientation.cos(), e.orientation.sin());
            [e.midpoint - half, e.midpoint + half]
        })
        .collect();
    let mode = |m: BreakMode| match m {
        BreakMode::Tensile => 0,
        BreakMode::Shear => 1,
    };
    PolyData {
        points,
        verts: Vec::new(),
        lines: (0..c.len() as u32).map(|k| [2 * k, 2 * k + 1]).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            DataArray::integers("mode", c.iter().map(|e| mode(e.mode)).collect()),
            DataArray::integers("step", c.iter().map(|e| e.step as i64).collect()),
            DataArray::scalars("time", c.iter().map(|e| e.time).collect()),
            DataArray::scalars("length", c.iter().map(|e| e.length).collect()),
            DataArray::scalars("orientation", c.iter().map(|e| e.orientation).collect()),
            DataArray::integers("i", c.iter().map(|e| e.i as i64).collect()),
            DataArray::integers("j", c.iter().map(|e| e.j as i64).collect()),
        ],
    }
}

/// Walls as segments. Cell arrays: `force` (on the wall, N), `velocity` (m/s),
/// `displacement` (m since creation or the last history reset).
pub fn walls(world: &World) -> PolyData {
    let w = world.walls();
    PolyData {
        points: w.iter().flat_map(|w| [w.p0, w.p1]).collect(),
        verts: Vec::new(),
        lines: (0..w.len() as u32).map(|k| [2 * k, 2 * k + 1]).collect(),
        point_data: Vec::new(),
        cell_data: vec![
            DataArray::vectors("force", w.iter().map(|w| w.force)),
            DataArray::vectors("velocity", w.iter().map(|w| w.velocity)),
            DataArray::vectors("displacement", w.iter().map(|w| w.displacement)),
        ],
    }
}

/// The file of `part` of snapshot `stem` in `dir`: `<dir>/<stem>_<part>.vtp`.
pub fn part_path(dir: &Path, stem: &str, part: Part) -> PathBuf {
    dir.join(format!("{stem}_{}.vtp", part.name()))
}

/// Writes the four parts of a snapshot of `world` to `<dir>/<stem>_<part>.vtp`, each
/// atomically; returns the files in [`Part::ALL`] order. `reference` gives the positions the
/// `displacement` array is measured from (one per particle).
pub fn write_snapshot(
    world: &World,
    reference: Option<&[DVec2]>,
    dir: &Path,
    stem: &str,
    encoding: Encoding,
) -> Result<Vec<PathBuf>> {
    let mut files = Vec::with_capacity(4);
    for part in Part::ALL {
        let data = match part {
            Part::Particles => particles(world, reference)?,
            Part::Bonds => bonds(world),
            Part::Cracks => cracks(world),
            Part::Walls => walls(world),
        };
        let path = part_path(dir, stem, part);
        data.check().map_err(|reason| CoreError::File { path: path.display().to_string(), reason })?;
        crate::files::write_atomic(&path, data.to_xml(encoding).as_bytes())?;
        files.push(path);
    }
    Ok(files)
}
