//! `cargo xtask bench step` (`bench ucs` is in [`crate::bench_ucs`]): engine throughput on a bonded, randomly packed specimen of N
//! disks at Table 2 radii (packed by dem-pack with a shortened genesis: the bench measures
//! stepping, not packing quality), printed as one JSON line.

use crate::CmdResult;
use clap::{Args, Subcommand};
use dem_core::Stepper;
use dem_pack::{GenesisControl, PackSpec};
use std::time::Instant;

/// Benchmarks.
#[derive(Subcommand, Debug)]
pub enum Bench {
    /// Stepping throughput (particle-steps per second).
    Step(StepArgs),
    /// One UCS test to 80 % post-peak, timed (default: the paper's resolution).
    Ucs(crate::bench_ucs::UcsBenchArgs),
}

/// Arguments of `cargo xtask bench step`.
#[derive(Args, Debug)]
pub struct StepArgs {
    /// Number of disks (approximate: the specimen area is sized for it).
    #[arg(long, default_value_t = 67_000)]
    particles: usize,
    /// Steps to time.
    #[arg(long, default_value_t = 1000)]
    steps: u64,
    /// Rayon threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Seed of the packing.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Runs a benchmark.
pub fn run(which: Bench) -> CmdResult {
    match which {
        Bench::Step(a) => step(a),
        Bench::Ucs(a) => crate::bench_ucs::ucs(a),
    }
}

fn step(a: StepArgs) -> CmdResult {
    if a.particles < 100 || a.threads == 0 || a.steps == 0 {
        return Err(format!(
            "--particles must be >= 100 (got {}), --threads >= 1 (got {}), --steps >= 1 (got {})",
            a.particles, a.threads, a.steps
        ));
    }
    // A 1:2 rectangle holding `particles` disks at porosity 0.16.
    let base = PackSpec::default();
    let mean_area = base.distribution.mean_area(base.r_min, base.r_min * base.radius_ratio);
    let area = a.particles as f64 * mean_area / (1.0 - base.porosity);
    let width = (area / 2.0).sqrt();
    let spec = PackSpec {
        width,
        height: 2.0 * width,
        seed: a.seed,
        control: GenesisControl {
            growth_steps: 500,
            hold_steps: 200,
            max_servo_steps: 500,
            max_floater_rounds: 4,
            max_relax_steps: 500,
            ..GenesisControl::default()
        },
        ..base
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build().map_err(|e| e.to_string())?;
    let t_pack = Instant::now();
    let asm = pool.install(|| dem_pack::pack(&spec)).map_err(|e| e.to_string())?;
    let pack_seconds = t_pack.elapsed().as_secs_f64();
    let mut world = asm.world;
    let mut stepper = Stepper::new();
    let result: Result<f64, String> = pool.install(|| {
        stepper.step(&mut world).map_err(|e| e.to_string())?;
        let t = Instant::now();
        stepper.run(&mut world, a.steps).map_err(|e| e.to_string())?;
        Ok(t.elapsed().as_secs_f64())
    });
    let seconds = result?;
    let n = world.particles().len();
    let st = stepper.stage_times();
    let line = serde_json::json!({
        "bench": "step",
        "particles": n,
        "bonds": world.intact_bonds(),
        "contacts": world.contact_count(),
        "pairs": world.pairs().len(),
        "steps": a.steps,
        "threads": a.threads,
        "seconds": seconds,
        "particle_steps_per_s": n as f64 * a.steps as f64 / seconds,
        "pack_seconds": pack_seconds,
        "stage_seconds": {
            "rebuild": st.rebuild.as_secs_f64(),
            "interactions": st.interactions.as_secs_f64(),
            "gather": st.gather.as_secs_f64(),
            "walls": st.walls.as_secs_f64(),
            "integrate": st.integrate.as_secs_f64(),
        },
    });
    println!("{line}");
    Ok(())
}
