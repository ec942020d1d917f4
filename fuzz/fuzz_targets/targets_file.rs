//! Fuzzes the calibration-targets loader (`dem_study::calibration::TargetsFile::parse`):
//! any text is refused with a message that names the file, or accepted with its start
//! material, free variables and targets checked; an accepted file's start material is valid.
#![no_main]

use dem_study::calibration::TargetsFile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = dem_study::project_root().join("studies/targets/fuzz-input.json");
    match TargetsFile::parse(text, &path) {
        Ok(f) => {
            let (start, genesis) = f.start_material().expect("checked at load");
            assert!(start.validate().is_ok() && genesis.validate().is_ok());
        }
        Err(e) => assert!(e.to_string().contains("fuzz-input.json"), "the error names the file: {e}"),
    }
});
