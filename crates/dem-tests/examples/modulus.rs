//! Elastic modulus of a freshly packed specimen: `cargo run --release -p dem-tests --example
//! modulus -- [resolution] [width_m] [height_m] [seed] [platen_speed] [window_lo] [window_hi]
//! [ramp_steps]`; compresses at constant platen speed (m/s each), after a linear ramp-up over
//! `ramp_steps` (default 1500), to the strain `window_hi` and fits E over the axial strains
//! `window_lo..window_hi` (default 1.5e-4..3e-4); prints E (platen and gauge strain), nu and
//! the genesis figures, to study resolution, size and loading-rate effects.

use dem_pack::{pack, PackSpec};
use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let spec = PackSpec {
        resolution: a.first().copied().unwrap_or(4.0),
        width: a.get(1).copied().unwrap_or(2e-3),
        height: a.get(2).copied().unwrap_or(4e-3),
        seed: a.get(3).copied().unwrap_or(1.0) as u64,
        ..PackSpec::default()
    };
    let s = pack(&spec)?;
    let (lo, hi) = (a.get(5).copied().unwrap_or(1.5e-4), a.get(6).copied().unwrap_or(3e-4));
    let cfg = UcsConfig {
        platen_speed: a.get(4).copied().unwrap_or(0.15),
        ramp_steps: a.get(7).copied().unwrap_or(1500.0) as u64,
        sample_every: 50,
        stop: StopRule::Strain(hi),
        modulus_window: ModulusWindow::Strain(lo, hi),
        ..UcsConfig::default()
    };
    let r = run_ucs(&s, &cfg)?;
    let g = &s.report;
    println!(
        "F {} {}x{} mm: n {} porosity {:.4} contacts/p {:.2} bonds/p {:.2} | E {:.1} GPa E_gauge {:.1} GPa nu {:.3} ({} steps, {:.1} s)",
        spec.resolution,
        spec.width * 1e3,
        spec.height * 1e3,
        g.particles,
        g.porosity,
        g.coordination_contacts,
        g.bonds_per_particle,
        r.properties.youngs_modulus.unwrap_or(f64::NAN) / 1e9,
        r.properties.youngs_modulus_gauge.unwrap_or(f64::NAN) / 1e9,
        r.properties.poisson_ratio.unwrap_or(f64::NAN),
        r.steps,
        r.seconds
    );
    Ok(())
}
