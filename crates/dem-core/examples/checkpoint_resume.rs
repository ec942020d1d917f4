//! Checkpoint and resume: step a bonded block, save the world, load it back and step both
//! copies on; the resumed run is bit-identical to the one that never stopped.
//! `cargo run --release -p dem-core --example checkpoint_resume`

use dem_core::{bonded_lattice, shake, LatticeSpec, Stepper, World, WorldConfig};

fn main() -> Result<(), dem_core::CoreError> {
    let spec = LatticeSpec { nx: 40, ny: 20, ..LatticeSpec::default() };
    let mut world = bonded_lattice(&spec, WorldConfig::default())?;
    shake(&mut world, 0.5, 7)?;
    let mut stepper = Stepper::new();
    stepper.run(&mut world, 200)?;

    let path = std::env::temp_dir().join(format!("ceramdem-example-{}.ckpt", std::process::id()));
    world.save(&path)?;
    let mut resumed = World::load(&path)?;
    std::fs::remove_file(&path).ok();

    // A fresh stepper holds no state the world's future depends on.
    stepper.run(&mut world, 300)?;
    Stepper::new().run(&mut resumed, 300)?;
    let same = world.to_json()? == resumed.to_json()?;
    println!(
        "{} disks, {} bonds, step {}: resumed run bit-identical: {same}",
        world.particles().len(),
        world.intact_bonds(),
        world.clock().step
    );
    assert!(same, "the resumed run differs from the uninterrupted one");
    Ok(())
}
