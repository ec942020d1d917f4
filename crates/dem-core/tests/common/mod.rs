//! Shared fixtures of the dem-core integration tests and benches: small bonded specimens on
//! a jittered triangular lattice (a simple geometric packing, not a physical genesis).
#![allow(dead_code)]

use dem_core::{DVec2, Material, World, WorldConfig};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A bonded block of `nx * ny` disks on a triangular lattice of spacing `s`, radii uniform
/// in `[0.95, 1.0] s / 2`, centres jittered by up to `0.01 s`. Bonds join every lattice
/// neighbour (the material's bond gap is set to `0.15 s`).
#[allow(clippy::too_many_arguments)]
pub fn lattice_world(nx: usize, ny: usize, s: f64, seed: u64, config: WorldConfig) -> World {
    lattice_world_with(nx, ny, s, (0.95, 1.0), 0.01, seed, config)
}

/// As [`lattice_world`] with radii uniform in `rfrac.0..rfrac.1` times `s / 2` and jitter up
/// to `jitter * s` per coordinate.
pub fn lattice_world_with(
    nx: usize,
    ny: usize,
    s: f64,
    rfrac: (f64, f64),
    jitter: f64,
    seed: u64,
    config: WorldConfig,
) -> World {
    let mut m = Material::table2();
    m.bond_gap = 0.15 * s;
    let mut world = World::new(m, config).unwrap();
    let mut rng = Pcg64::seed_from_u64(seed);
    let h = s * 3f64.sqrt() / 2.0;
    for row in 0..ny {
        for col in 0..nx {
            let x = col as f64 * s + if row % 2 == 1 { 0.5 * s } else { 0.0 };
            let y = row as f64 * h;
            let jitter =
                DVec2::new(rng.random_range(-jitter..=jitter), rng.random_range(-jitter..=jitter)) * s;
            let r = 0.5 * s * rng.random_range(rfrac.0..=rfrac.1);
            world.add_particle(DVec2::new(x, y) + jitter, r).unwrap();
        }
    }
    world.install_bonds();
    world
}

/// Gives every particle a random velocity of magnitude up to `vmax` (m/s).
pub fn shake(world: &mut World, vmax: f64, seed: u64) {
    let mut rng = Pcg64::seed_from_u64(seed);
    for k in 0..world.particles().len() {
        let v = DVec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * vmax;
        world.set_velocity(k, v).unwrap();
    }
}
