//! Measures of a specimen that every lab test needs when it sets up: the bounding box of the
//! disks and the mean density over that box, from which the tests size their speed ramps.

use dem_core::{DVec2, World};

/// Bounding box `(lo, hi)` of the disks, their surfaces included (m).
pub fn extent(world: &World) -> (DVec2, DVec2) {
    let p = world.particles();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for (x, r) in p.pos().iter().zip(p.radius()) {
        lo = lo.min(*x - DVec2::splat(*r));
        hi = hi.max(*x + DVec2::splat(*r));
    }
    (lo, hi)
}

/// Mean density of the specimen (kg/m^3): the disks' total mass over `width x height` times
/// the world's out-of-plane thickness, pores and voids between the disks included.
pub fn mean_density(world: &World, width: f64, height: f64) -> f64 {
    let mass: f64 = world.particles().mass().iter().sum();
    mass / (width * height * world.config().thickness)
}

/// A copy of `world` ready for a lab test: not empty (else an error naming `what`, e.g. "the
/// specimen"), the test's damping set, no walls, and the contact history and clock reset.
pub fn test_world(world: &World, damping: dem_core::DampingParams, what: &str) -> crate::Result<World> {
    let mut world = world.clone();
    if world.particles().is_empty() {
        return Err(crate::LabError::Specimen(format!("{what} has no particles")));
    }
    let mut cfg = *world.config();
    cfg.damping = damping;
    world.set_config(cfg)?;
    world.clear_walls();
    world.reset_history();
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::{Material, WorldConfig};

    #[test]
    fn box_and_density_of_two_disks_by_hand() {
        let material = Material::table2();
        let mut world = World::new(material, WorldConfig::default()).unwrap();
        world.add_particle(DVec2::new(0.0, 0.0), 1e-5).unwrap();
        world.add_particle(DVec2::new(3e-5, 1e-5), 2e-5).unwrap();
        let (lo, hi) = extent(&world);
        for (got, want) in [(lo, DVec2::new(-1e-5, -1e-5)), (hi, DVec2::new(5e-5, 3e-5))] {
            assert!((got - want).abs().max_element() < 1e-15, "{got} against {want}");
        }
        let t = world.config().thickness;
        // Disk masses rho pi r^2 t.
        let mass = material.density * std::f64::consts::PI * (1e-10 + 4e-10) * t;
        let rho = mean_density(&world, 6e-5, 4e-5);
        assert!((rho - mass / (6e-5 * 4e-5 * t)).abs() < 1e-9 * rho, "{rho}");
    }
}
