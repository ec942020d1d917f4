//! One 3PB or SENB run on a freshly packed beam: `cargo run --release -p dem-tests --example
//! bend -- [resolution] [pin_speed_m_s] [notch_depth_m] [seed] [deflection_cap]`.

use dem_pack::{pack, PackSpec};
use dem_tests::bending::{run_bend, BendConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let spec = PackSpec {
        resolution: a.first().copied().unwrap_or(4.0),
        seed: a.get(3).copied().unwrap_or(1.0) as u64,
        ..PackSpec::beam()
    };
    let beam = pack(&spec)?;
    eprintln!("packed {} particles in {:.1} s", beam.report.particles, beam.report.seconds);
    let cfg = BendConfig {
        pin_speed: a.get(1).copied().unwrap_or(0.05),
        notch_depth: a.get(2).copied().unwrap_or(0.0),
        deflection_cap: a.get(4).copied().unwrap_or(0.05),
        ..BendConfig::default()
    };
    let r = run_bend(&beam, &cfg)?;
    for s in r.samples.iter().step_by((r.samples.len() / 20).max(1)) {
        eprintln!(
            "defl {:.3e} load {:>8.1} reaction {:>8.1} cracks {:?}",
            s.deflection, s.load, s.reaction, s.cracks
        );
    }
    println!(
        "peak {:.1} N/m  sigma_f {:.1} MPa  K_IC {:?} MPa m^0.5  steps {} {:.1} s post-peak {}",
        r.peak_load,
        r.bending_strength / 1e6,
        r.fracture_toughness.map(|k| k / 1e6),
        r.steps,
        r.seconds,
        r.post_peak_stop
    );
    Ok(())
}
