//! `cargo xtask pack`: packs one specimen (defaults: the 2 x 4 mm UCS specimen at Table 2
//! resolution), optionally writes it (and a LAMMPS data file), and prints the genesis report
//! as one JSON line.

use crate::CmdResult;
use clap::Args;
use dem_pack::{pack_with_progress, PackSpec};
use std::path::PathBuf;

/// Arguments of `cargo xtask pack` (SI units).
#[derive(Args, Debug)]
pub struct PackArgs {
    /// Specimen width (m).
    #[arg(long, default_value_t = 2e-3)]
    width: f64,
    /// Specimen height (m).
    #[arg(long, default_value_t = 4e-3)]
    height: f64,
    /// Coarsening F: radii times F (1 = paper, larger is coarser; old name --resolution).
    #[arg(long = "coarsening", alias = "resolution", default_value_t = 1.0)]
    resolution: f64,
    /// Seed of the radius draw and placement.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Write the assembly (sealed JSON: a checksummed header line, then the JSON) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write a LAMMPS data file (`atom_style bpm/sphere`, SI units, 2D; see docs/io.md).
    #[arg(long)]
    lammps: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: PackArgs) -> CmdResult {
    let spec = PackSpec {
        width: args.width,
        height: args.height,
        resolution: args.resolution,
        seed: args.seed,
        ..PackSpec::default()
    };
    let asm = pack_with_progress(&spec, |s| {
        eprintln!("  {:<17} {:>6} steps {:>7.2} s  {}", s.name, s.steps, s.seconds, s.stop);
    })
    .map_err(|e| e.to_string())?;
    if let Some(path) = &args.out {
        asm.save(path).map_err(|e| e.to_string())?;
        eprintln!("  wrote {}", path.display());
    }
    if let Some(path) = &args.lammps {
        dem_pack::write_lammps_data(&asm, path).map_err(|e| e.to_string())?;
        eprintln!("  wrote {}", path.display());
    }
    let r = &asm.report;
    let line = serde_json::json!({
        "particles": r.particles,
        "bonds": r.bonds,
        "porosity": r.porosity,
        "coordination_contacts": r.coordination_contacts,
        "bonds_per_particle": r.bonds_per_particle,
        "floater_fraction": r.floater_fraction,
        "fabric_anisotropy": r.fabric_anisotropy,
        "installed_stress_pa": r.installed_stress_pa,
        "residual_mean_stress_pa": r.residual_mean_stress_pa,
        "seconds": r.seconds,
        "seed": r.seed,
        "resolution": r.resolution,
    });
    println!("{line}");
    Ok(())
}
