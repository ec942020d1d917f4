//! Quick throughput probe on a bonded lattice block: `cargo run --release --example
//! throughput -p dem-core -- [side] [steps]` prints particle-steps per second and stage times.

use dem_core::{bonded_lattice, shake, LatticeSpec, Stepper, WorldConfig};

fn main() -> Result<(), dem_core::CoreError> {
    let mut args = std::env::args().skip(1);
    let side: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(200);
    let steps: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let mut w = bonded_lattice(
        &LatticeSpec { nx: side, ny: side, ..LatticeSpec::default() },
        WorldConfig::default(),
    )?;
    shake(&mut w, 0.1, 2)?;
    let mut st = Stepper::new();
    st.step(&mut w)?;
    let t = std::time::Instant::now();
    st.run(&mut w, steps)?;
    let secs = t.elapsed().as_secs_f64();
    println!(
        "particles {} bonds {} pairs {} steps {steps}: {:.3e} particle-steps/s",
        w.particles().len(),
        w.bonds().len(),
        w.pairs().len(),
        steps as f64 * w.particles().len() as f64 / secs
    );
    println!("{:?}", st.stage_times());
    Ok(())
}
