//! Reads the failure mode of committed records both ways: the macrocrack rule (as recorded)
//! and the band reading (`docs/modes.md`), one JSON line per record; with `--confusion`,
//! only the table of the two readings' letters over the records that keep their cracks
//! (rows the macrocrack rule, columns the band reading), and how many keep none.
//!
//! `cargo run --release -p dem-study --example read_bands -- [--confusion] <record.json> ...`

use dem_study::strength_run::StrengthRun;
use std::collections::BTreeMap;

fn main() -> std::process::ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let confusion = args.first().is_some_and(|a| a == "--confusion");
    if confusion {
        args.remove(0);
    }
    let mut table: BTreeMap<&str, BTreeMap<&str, usize>> = BTreeMap::new();
    let mut without_cracks = 0;
    let mut status = std::process::ExitCode::SUCCESS;
    for path in &args {
        let Some(record) = dem_study::records::read_record::<StrengthRun>(std::path::Path::new(path)) else {
            eprintln!("{path}: not a readable record");
            status = std::process::ExitCode::FAILURE;
            continue;
        };
        let run = record.run;
        let old = run.failure.as_ref().map_or("?", |f| f.mode.letter());
        if run.kept_microcracks().is_none() {
            without_cracks += 1;
            continue;
        }
        match run.band_reading() {
            Ok(bands) if confusion => {
                *table.entry(old).or_default().entry(bands.mode.letter()).or_default() += 1
            }
            Ok(bands) => println!("{}", serde_json::json!({"record": path, "rule": old, "bands": bands})),
            Err(e) => {
                eprintln!("{path}: {e}");
                status = std::process::ExitCode::FAILURE;
            }
        }
    }
    if confusion {
        let total: usize = table.values().flat_map(|r| r.values()).sum();
        println!(
            "{}",
            serde_json::json!({"rows": "macrocrack rule", "columns": "band reading",
            "counts": table, "records": total, "without_cracks": without_cracks})
        );
    }
    status
}
