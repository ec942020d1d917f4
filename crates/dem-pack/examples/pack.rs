//! Packs a specimen and prints its genesis report: `cargo run --release -p dem-pack
//! --example pack -- [resolution] [width_m] [height_m] [seed]`.

fn main() -> Result<(), dem_pack::PackError> {
    let a: Vec<f64> = std::env::args().skip(1).filter_map(|s| s.parse().ok()).collect();
    let spec = dem_pack::PackSpec {
        resolution: a.first().copied().unwrap_or(4.0),
        width: a.get(1).copied().unwrap_or(2e-3),
        height: a.get(2).copied().unwrap_or(4e-3),
        seed: a.get(3).copied().unwrap_or(1.0) as u64,
        ..Default::default()
    };
    let mut spec = spec;
    spec.control.friction = a.get(4).copied().unwrap_or(0.0);
    if let Some(g) = a.get(5) {
        spec.control.growth_steps = *g as u64;
    }
    if let Some(g) = a.get(6) {
        spec.control.overcompression = *g;
    }
    if let Some(g) = a.get(7) {
        spec.control.hold_steps = *g as u64;
    }
    let asm = dem_pack::pack_with_progress(&spec, |s| {
        eprintln!(
            "{:>18}: {:>6} steps {:>7.2} s  ratio {:.2e}  {}",
            s.name, s.steps, s.seconds, s.unbalanced_ratio, s.stop
        )
    })?;
    let mut r = asm.report.clone();
    r.stages.clear();
    println!("{}", serde_json::to_string(&r).unwrap());
    Ok(())
}
