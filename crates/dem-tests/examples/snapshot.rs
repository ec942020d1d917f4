//! Cost of the outputs on a packed specimen: `cargo run --release -p dem-tests --example
//! snapshot -- [resolution] [dir]`. Packs the 2 x 4 mm UCS specimen, sets up the test, and
//! times one VTK snapshot in each encoding, one checkpoint and one LAMMPS export; prints a
//! JSON line with file sizes (bytes) and seconds.

use dem_core::vtk::{write_snapshot, Encoding};
use dem_pack::{pack, PackSpec};
use dem_tests::session::{Session, SessionOptions};
use dem_tests::ucs::{UcsConfig, UcsRun};
use std::time::Instant;

fn size(files: &[std::path::PathBuf]) -> u64 {
    files.iter().map(|f| std::fs::metadata(f).map(|m| m.len()).unwrap_or(0)).sum()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let resolution: f64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let dir = std::path::PathBuf::from(args.get(1).cloned().unwrap_or_else(|| "results/snapshot".into()));
    std::fs::create_dir_all(&dir)?;
    let a = pack(&PackSpec { resolution, ..PackSpec::default() })?;
    let run = UcsRun::new(&a, &UcsConfig::default())?;
    let mut out = serde_json::json!({
        "particles": run.world.particles().len(), "bonds": run.world.intact_bonds(),
        "pack_seconds": a.report.seconds,
    });
    for (name, enc) in [("ascii", Encoding::Ascii), ("base64", Encoding::Base64)] {
        let t = Instant::now();
        let files = write_snapshot(&run.world, Some(&run.reference), &dir, name, enc)?;
        out[format!("vtk_{name}_seconds")] = t.elapsed().as_secs_f64().into();
        out[format!("vtk_{name}_bytes")] = size(&files).into();
    }
    let opts = SessionOptions::none(&dir);
    let mut s = Session::new(run, (), &opts);
    let t = Instant::now();
    s.save_checkpoint(&opts, 0.0)?;
    out["checkpoint_seconds"] = t.elapsed().as_secs_f64().into();
    out["checkpoint_bytes"] = std::fs::metadata(opts.checkpoint_path())?.len().into();
    let t = Instant::now();
    let _: Session<UcsRun, ()> = Session::resume(&opts)?;
    out["resume_seconds"] = t.elapsed().as_secs_f64().into();
    let t = Instant::now();
    let lammps = dir.join("specimen.data");
    dem_pack::write_lammps_data(&a, &lammps)?;
    out["lammps_seconds"] = t.elapsed().as_secs_f64().into();
    out["lammps_bytes"] = std::fs::metadata(&lammps)?.len().into();
    println!("{out}");
    Ok(())
}
