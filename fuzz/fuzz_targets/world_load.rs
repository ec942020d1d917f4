//! Fuzzes the sealed-file reader `dem_core::files::unseal` (header line with the payload's
//! length and checksum) on arbitrary text, for each sealed format the project reads, then
//! reads an accepted payload as a checkpoint (`World::from_json`, what `World::load` does).
#![no_main]

use dem_core::files::{fnv1a64, is_sealed, unseal};
use dem_core::World;
use dem_pack::assembly::{ASSEMBLY_FORMAT, ASSEMBLY_VERSION};
use dem_tests::session::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

/// The sealed formats and versions of the project's files (the study run files of the
/// xtask binary are `ceramdem-run` version 1).
const FORMATS: [(&str, u32); 3] =
    [(ASSEMBLY_FORMAT, ASSEMBLY_VERSION), (CHECKPOINT_FORMAT, CHECKPOINT_VERSION), ("ceramdem-run", 1)];

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.input");
    let _ = is_sealed(text);
    for (format, version) in FORMATS {
        if let Ok(payload) = unseal(path, text, format, version) {
            // What unseal accepts is the tail of the text after the header line, with the
            // header's checksum.
            assert!(text.ends_with(payload));
            let head = &text[..text.len() - payload.len()];
            assert!(head.ends_with('\n') && head.contains(&format!("{:016x}", fnv1a64(payload.as_bytes()))));
            let _ = World::from_json(payload);
        }
    }
    let _ = World::from_json(text);
});
