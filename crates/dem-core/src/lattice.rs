//! A bonded block of disks on a jittered triangular lattice: the specimen of the engine's
//! benchmark, examples and tests. It is a geometric packing, not a physical genesis; the
//! specimens of a material come from dem-pack.

use crate::error::{CoreError, Result};
use crate::params::Material;
use crate::world::{World, WorldConfig};
use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The lattice of [`bonded_lattice`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeSpec {
    /// Disks per row, `>= 1`.
    pub nx: usize,
    /// Rows, `>= 1`.
    pub ny: usize,
    /// Distance between lattice sites (m), `> 0`.
    pub spacing: f64,
    /// Radii are drawn uniformly in `radius_fraction.0 ..= radius_fraction.1` times
    /// `spacing / 2`, with `0 < .0 <= .1 <= 1`.
    pub radius_fraction: (f64, f64),
    /// Each centre is moved by up to `jitter * spacing` per coordinate, `0 <= jitter < 0.25`.
    pub jitter: f64,
    /// Seed of the radii and the jitter.
    pub seed: u64,
}

impl Default for LatticeSpec {
    /// 10 x 10 disks at Table 2's mean diameter scale (11.25 um), radii 0.95-1.0 of half the
    /// spacing, jitter 0.01, seed 1.
    fn default() -> LatticeSpec {
        LatticeSpec { nx: 10, ny: 10, spacing: 11.25e-6, radius_fraction: (0.95, 1.0), jitter: 0.01, seed: 1 }
    }
}

impl LatticeSpec {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: f64, allowed| Err(CoreError::InvalidParameter { field, value, allowed });
        if self.nx == 0 {
            return bad("lattice.nx", 0.0, ">= 1");
        }
        if self.ny == 0 {
            return bad("lattice.ny", 0.0, ">= 1");
        }
        if !(self.spacing.is_finite() && self.spacing > 0.0) {
            return bad("lattice.spacing", self.spacing, "finite and > 0 m");
        }
        let (lo, hi) = self.radius_fraction;
        if !(lo > 0.0 && lo <= 1.0) {
            return bad("lattice.radius_fraction.0", lo, "in (0, 1]");
        }
        if !(hi >= lo && hi <= 1.0) {
            return bad("lattice.radius_fraction.1", hi, "in [radius_fraction.0, 1]");
        }
        if !(0.0..0.25).contains(&self.jitter) {
            return bad("lattice.jitter", self.jitter, "in [0, 0.25)");
        }
        Ok(())
    }
}

/// A block of `nx * ny` disks on a triangular lattice (odd rows shifted by half a spacing),
/// Table 2 material with a bond gap of `0.15 spacing`, every lattice neighbour bonded (about
/// three bonds per disk), at rest. The same spec and seed give the same world.
///
/// ```
/// use dem_core::{bonded_lattice, LatticeSpec, Stepper, WorldConfig};
///
/// let mut world = bonded_lattice(&LatticeSpec { nx: 20, ny: 5, ..LatticeSpec::default() }, WorldConfig::default())?;
/// assert_eq!(world.particles().len(), 100);
/// assert!(world.bonds().len() > 250);
/// Stepper::new().run(&mut world, 10)?;
/// # Ok::<(), dem_core::CoreError>(())
/// ```
pub fn bonded_lattice(spec: &LatticeSpec, config: WorldConfig) -> Result<World> {
    spec.validate()?;
    let s = spec.spacing;
    let mut material = Material::table2();
    material.bond_gap = 0.15 * s;
    let mut world = World::new(material, config)?;
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    let (jitter, (lo, hi)) = (spec.jitter, spec.radius_fraction);
    let h = s * 3f64.sqrt() / 2.0;
    for row in 0..spec.ny {
        for col in 0..spec.nx {
            let x = col as f64 * s + if row % 2 == 1 { 0.5 * s } else { 0.0 };
            let y = row as f64 * h;
            let shift =
                DVec2::new(rng.random_range(-jitter..=jitter), rng.random_range(-jitter..=jitter)) * s;
            let r = 0.5 * s * rng.random_range(lo..=hi);
            world.add_particle(DVec2::new(x, y) + shift, r)?;
        }
    }
    world.install_bonds();
    Ok(world)
}

/// Gives every particle a random velocity, each component uniform in `[-vmax, vmax)` (m/s),
/// drawn with `seed`: a lattice set in motion for benchmarks and tests.
pub fn shake(world: &mut World, vmax: f64, seed: u64) -> Result<()> {
    if !(vmax.is_finite() && vmax >= 0.0) {
        return Err(CoreError::InvalidParameter {
            field: "vmax",
            value: vmax,
            allowed: "finite and >= 0 m/s",
        });
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    for k in 0..world.particles().len() {
        let v = DVec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * vmax;
        world.set_velocity(k, v)?;
    }
    Ok(())
}
