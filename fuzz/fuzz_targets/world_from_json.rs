//! Fuzzes the checkpoint reader `World::from_json` on arbitrary text. A world it accepts
//! must be steppable without a panic (errors are fine) and must save and reload; small
//! worlds are stepped a few times so that one execution stays fast.
#![no_main]

use dem_core::{Stepper, World};
use libfuzzer_sys::fuzz_target;

/// Worlds up to this many particles, bonds and pairs are stepped.
const STEP_LIMIT: usize = 64;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut world) = World::from_json(text) else { return };
    let saved = world.to_json().expect("an accepted world serialises");
    World::from_json(&saved).expect("an accepted world reloads from its own JSON");
    let small = world.particles().len() <= STEP_LIMIT
        && world.bonds().len() <= 4 * STEP_LIMIT
        && world.pairs().len() <= 4 * STEP_LIMIT;
    if small {
        let mut stepper = Stepper::new();
        for _ in 0..10 {
            if stepper.step(&mut world).is_err() {
                break;
            }
        }
        let _ = world.energies();
        let _ = world.critical_timestep();
    }
});
