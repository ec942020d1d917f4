//! Reads the failure mode of committed records both ways: today's macrocrack rule (as
//! recorded) and the band reading (`docs/modes.md`), one JSON line per record.
//!
//! `cargo run --release -p dem-study --example read_bands -- studies/results/<folder>/<id>.json ...`

use dem_study::strength_run::StrengthRun;

fn main() -> std::process::ExitCode {
    let mut status = std::process::ExitCode::SUCCESS;
    for path in std::env::args().skip(1) {
        let reading = dem_study::records::read_record::<StrengthRun>(std::path::Path::new(&path))
            .ok_or_else(|| format!("{path}: not a readable record"))
            .and_then(|r| r.run.band_reading().map(|b| (r.run, b)));
        match reading {
            Ok((run, bands)) => {
                let old = run.failure.as_ref().map(|f| f.mode.letter()).unwrap_or("?");
                let line = serde_json::json!({"record": path, "rule": old, "bands": bands});
                println!("{line}");
            }
            Err(e) => {
                eprintln!("{e}");
                status = std::process::ExitCode::FAILURE;
            }
        }
    }
    status
}
