//! Fuzzes the assembly reader `Assembly::from_text` (what `Assembly::load` calls on a file's
//! text): sealed or plain JSON, then the world's consistency check. An accepted assembly
//! must save and reload.
#![no_main]

use dem_pack::Assembly;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(asm) = Assembly::from_text(text, Path::new("fuzz.assembly")) else { return };
    let _ = asm.world.energies();
    let json = serde_json::to_string(&asm).expect("an accepted assembly serialises");
    Assembly::from_text(&json, Path::new("fuzz.assembly")).expect("an accepted assembly reloads");
});
