//! Draws unlabelled crack maps of committed strength records for a blind reading of the
//! failure mode: every record of the given seeds, shuffled by a fixed seed, one PNG per map
//! (`<out>/map-01.png`, ...), with no setting, seed or mode on it; the key (which map is
//! which record) goes to `<out>/key.json`, to be opened only after the readers have written
//! their labels down (`docs/modes.md`, "The blind check").
//!
//! `cargo run --release -p dem-study --example blind_maps -- <records folder> <first seed>
//! <last seed> <out dir> [shuffle seed]`

use dem_plot::gallery::{Gallery, MapPanel};
use dem_study::strength_run::StrengthRun;
use std::path::{Path, PathBuf};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: blind_maps <records folder> <first seed> <last seed> <out dir> [shuffle seed]";
    let [folder, first, last, out, rest @ ..] = args.as_slice() else { return Err(usage.into()) };
    let parse = |s: &str| s.parse::<u64>().map_err(|_| format!("{s:?} is not a whole number; {usage}"));
    let (first, last) = (parse(first)?, parse(last)?);
    let shuffle_seed = rest.first().map(|s| parse(s)).transpose()?.unwrap_or(2026);
    let mut records: Vec<(PathBuf, StrengthRun)> = Vec::new();
    for entry in std::fs::read_dir(folder).map_err(|e| format!("{folder}: {e}"))? {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        if let Some(r) = dem_study::records::read_record::<StrengthRun>(&path) {
            if (first..=last).contains(&r.run.key.seed) {
                records.push((path, r.run));
            }
        }
    }
    records.sort_by(|a, b| a.0.cmp(&b.0));
    // A Fisher-Yates shuffle driven by a 64-bit LCG (Knuth's MMIX constants): reproducible
    // from the shuffle seed alone.
    let mut state = shuffle_seed;
    for i in (1..records.len()).rev() {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        records.swap(i, ((state >> 33) % (i as u64 + 1)) as usize);
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{out}: {e}"))?;
    let mut key = serde_json::Map::new();
    for (k, (path, run)) in records.iter().enumerate() {
        let cracks =
            run.kept_microcracks().ok_or_else(|| format!("{}: keeps no crack list", path.display()))?;
        let name = format!("map-{:02}", k + 1);
        let gallery = Gallery {
            title: name.clone(),
            rows: vec![String::new()],
            columns: vec![String::new()],
            panels: vec![Some(MapPanel {
                specimen: run.specimen,
                pores: &run.pores,
                cracks,
                label: None,
                bands: None,
            })],
            panel_width: 320,
            footer: "tensile cracks red, shear blue; pores outlined".into(),
        };
        dem_plot::plot::write_render(&gallery, &Path::new(out).join(&name))?;
        key.insert(
            name,
            serde_json::json!({"record": path.file_name().and_then(|n| n.to_str()), "run": run.key.label()}),
        );
    }
    let text = serde_json::to_string_pretty(&key).map_err(|e| e.to_string())?;
    std::fs::write(Path::new(out).join("key.json"), text).map_err(|e| e.to_string())?;
    eprintln!("{} maps in {out}; the key is {out}/key.json", records.len());
    Ok(())
}
