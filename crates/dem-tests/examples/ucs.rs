//! One UCS run on a freshly packed specimen: `cargo run --release -p dem-tests --example ucs
//! -- [resolution] [platen_speed_m_s] [seed]`. Prints samples and the derived properties.

use dem_pack::{pack, PackSpec};
use dem_tests::ucs::{run_ucs_with_progress, UcsConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let spec = PackSpec {
        resolution: a.first().copied().unwrap_or(4.0),
        seed: a.get(2).copied().unwrap_or(1.0) as u64,
        ..PackSpec::default()
    };
    let specimen = pack(&spec)?;
    eprintln!("packed {} particles in {:.1} s", specimen.report.particles, specimen.report.seconds);
    let cfg = UcsConfig { platen_speed: a.get(1).copied().unwrap_or(0.5), ..UcsConfig::default() };
    let (r, _) = run_ucs_with_progress(&specimen, &cfg, |s| {
        if s.step % 2000 == 0 {
            eprintln!(
                "step {:>7} strain {:.5} stress {:>8.1} MPa lat {:.6} cracks {}/{} ke {:.2e}",
                s.step,
                s.axial_strain,
                s.axial_stress / 1e6,
                s.lateral_strain,
                s.cracks_tensile,
                s.cracks_shear,
                s.kinetic_energy
            );
        }
    })?;
    eprintln!("{:?} after {} steps, {:.1} s", r.stop, r.steps, r.seconds);
    println!("{:?}", r.properties);
    Ok(())
}
