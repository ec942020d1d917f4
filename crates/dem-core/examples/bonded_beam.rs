//! A bonded beam in bending: a block of bonded disks held at both ends of its bottom row and
//! pushed down at mid-span at a constant speed; prints the load against the deflection until
//! the first bond breaks. `cargo run --release -p dem-core --example bonded_beam`

use dem_core::{bonded_lattice, DVec2, Fixity, LatticeSpec, Stepper, WorldConfig};

fn main() -> Result<(), dem_core::CoreError> {
    // Equal disks on an exact lattice: no initial overlaps, so the beam starts unstressed.
    let spec =
        LatticeSpec { nx: 60, ny: 6, radius_fraction: (0.95, 0.95), jitter: 0.0, ..LatticeSpec::default() };
    let mut world = bonded_lattice(&spec, WorldConfig::default())?;
    let pos = world.particles().pos().to_vec();
    let span = spec.nx as f64 * spec.spacing;
    let top = pos.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    // Supports: the two outermost disks of the bottom row at each end, held in place.
    let supports: Vec<usize> = (0..pos.len())
        .filter(|&k| {
            pos[k].y < 0.5 * spec.spacing
                && (pos[k].x < 1.5 * spec.spacing || pos[k].x > span - 2.5 * spec.spacing)
        })
        .collect();
    // Loading: the top-row disks within one spacing of mid-span move down at 0.5 m/s.
    let loaded: Vec<usize> = (0..pos.len())
        .filter(|&k| pos[k].y > top - 0.5 * spec.spacing && (pos[k].x - 0.5 * span).abs() < spec.spacing)
        .collect();
    for &k in &supports {
        world.set_fixity(k, Fixity::ALL)?;
    }
    let speed = 0.5;
    for &k in &loaded {
        world.set_fixity(k, Fixity::ALL)?;
        world.set_velocity(k, DVec2::new(0.0, -speed))?;
    }
    println!("{} disks, {} bonds, span {:.3} mm", world.particles().len(), world.bonds().len(), span * 1e3);
    println!("deflection (um)   load (N/m)");
    let mut stepper = Stepper::new();
    for block in 1..=400 {
        stepper.run(&mut world, 100)?;
        let deflection = speed * world.clock().time;
        // The load the pushed disks carry: the beam's resistance, summed over them.
        let load: f64 = loaded.iter().map(|&k| world.particles().force()[k].y).sum();
        if block % 20 == 0 {
            println!("{:>16.4} {:>12.2}", deflection * 1e6, load);
        }
        if !world.cracks().is_empty() {
            let c = &world.cracks()[0];
            println!(
                "first bond break at step {} (deflection {:.4} um, load {:.2} N/m), at x = {:.1} um, y = {:.1} um",
                c.step,
                deflection * 1e6,
                load,
                c.midpoint.x * 1e6,
                c.midpoint.y * 1e6
            );
            return Ok(());
        }
    }
    println!("no bond broke within {} steps", world.clock().step);
    Ok(())
}
