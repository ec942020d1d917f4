//! The reference of the Python suite's bit-for-bit check: the same UCS run as
//! `ceramdem.pack(...)`, `place_pores(..., b2=...)`, `Specimen.carve` and `ceramdem.ucs(...)`
//! with their defaults, through the Rust crates only. Prints the `UcsResult` as JSON.
//!
//! `cargo run --release -p dem-py --example ucs_reference -- WIDTH HEIGHT RESOLUTION SEED
//! PORES ASPECT_RATIO B2 PORE_SEED` (lengths in m; `PORES = 0` for an intact specimen).

use dem_defects::{carve, equal_content_semi_minor, place, Placement, PoreSpec};
use dem_pack::{pack, PackSpec};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::ucs::{run_ucs, UcsConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 8 {
        return Err(
            "usage: ucs_reference WIDTH HEIGHT RESOLUTION SEED PORES ASPECT_RATIO B2 PORE_SEED".into()
        );
    }
    let f = |k: usize| args[k].parse::<f64>();
    let u = |k: usize| args[k].parse::<u64>();
    let spec =
        PackSpec { width: f(0)?, height: f(1)?, resolution: f(2)?, seed: u(3)?, ..PackSpec::default() };
    let mut specimen = pack(&spec)?;
    let count = u(4)? as usize;
    if count > 0 {
        let ar = f(5)?;
        let pores = PoreSpec::new(count, ar, equal_content_semi_minor(f(6)?, 0.5, ar)?)?;
        let placed = place(&pores, &Placement::new(specimen.specimen), u(7)?)?;
        carve(&mut specimen.world, &placed, specimen.specimen.area())?;
    }
    let adaptive = AdaptiveLoading::recommended_ucs(count > 0);
    let result = run_ucs(&specimen, &UcsConfig { adaptive, ..UcsConfig::default() })?;
    println!("{}", serde_json::to_string(&result)?);
    Ok(())
}
