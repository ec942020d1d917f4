//! Shared fixtures of the dem-core integration tests and benches: small bonded specimens on
//! a jittered triangular lattice, made by the public [`dem_core::bonded_lattice`].
#![allow(dead_code)]

use dem_core::{bonded_lattice, LatticeSpec, World, WorldConfig};

/// A bonded block of `nx * ny` disks on a triangular lattice of spacing `s`, radii uniform
/// in `[0.95, 1.0] s / 2`, centres jittered by up to `0.01 s`.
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
    let spec = LatticeSpec { nx, ny, spacing: s, radius_fraction: rfrac, jitter, seed };
    bonded_lattice(&spec, config).unwrap()
}

/// Gives every particle a random velocity of magnitude up to `vmax` (m/s).
pub fn shake(world: &mut World, vmax: f64, seed: u64) {
    dem_core::shake(world, vmax, seed).unwrap();
}
