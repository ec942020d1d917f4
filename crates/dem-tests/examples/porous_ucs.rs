//! A carved pore specimen under compression: pack a 1 x 2 mm specimen, place 10 elliptical
//! pores (Ar = 0.5, b = 40 um) with a gap between them, carve them, and run the UCS test to
//! 80 % post-peak; prints the pore content and the measured properties.
//! `cargo run --release -p dem-tests --example porous_ucs -- [resolution]`

use dem_defects::{carve, place, OverlapPolicy, Placement, PoreSpec, Rect};
use dem_pack::{pack, PackSpec};
use dem_tests::ucs::{run_ucs, UcsConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let resolution = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(4.0);
    let spec = PackSpec { width: 1e-3, height: 2e-3, resolution, seed: 1, ..PackSpec::default() };
    let mut specimen = pack(&spec)?;
    println!("packed {} disks, {} bonds", specimen.report.particles, specimen.report.bonds);

    let pores = PoreSpec::new(10, 0.5, 40e-6)?;
    let region = Rect::try_new(specimen.specimen.min, specimen.specimen.max)?;
    let placement = Placement::new(region).with_overlap(OverlapPolicy::Reject { min_gap: 20e-6 });
    let ellipses = place(&pores, &placement, 3)?;
    let area = specimen.specimen.area();
    let carved = carve(&mut specimen.world, &ellipses, area)?;
    println!(
        "carved {} pores: p = {:.4}, q = {:.4}, {} disks removed",
        ellipses.len(),
        carved.content,
        carved.eccentricity,
        carved.removed_particles
    );

    // Half the default platen speed: the specimen is half the paper's height.
    let cfg = UcsConfig { platen_speed: 0.125, ..UcsConfig::default() };
    let r = run_ucs(&specimen, &cfg)?;
    let p = r.properties;
    println!(
        "E = {:.1} GPa, nu = {:.3}, UCS = {:.0} MPa, crack initiation = {:.0} MPa ({} steps, {:.1} s)",
        p.youngs_modulus.unwrap_or(f64::NAN) / 1e9,
        p.poisson_ratio.unwrap_or(f64::NAN),
        p.peak_stress / 1e6,
        p.crack_initiation_stress.unwrap_or(f64::NAN) / 1e6,
        r.steps,
        r.seconds
    );
    Ok(())
}
