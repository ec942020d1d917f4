//! Engine benchmarks, each printing JSON lines.
//!
//! - `cargo xtask bench step`: throughput on a bonded, randomly packed specimen of N disks at
//!   Table 2 radii (packed by dem-pack with a shortened genesis: the bench measures stepping,
//!   not packing quality), printed as one JSON line. `--save-world F` writes that specimen,
//!   `--world F` steps a saved one instead of packing (to time two builds on one specimen).
//! - `cargo xtask bench scaling`: throughput and peak memory against N on a bonded hexagonal
//!   lattice (packing a million disks with dem-pack would take far longer than stepping them).
//!   Each size runs in a fresh child process (`bench scaling-child`), so that its peak resident
//!   set size (`VmHWM` of `/proc/self/status`) belongs to that size alone. After the timed
//!   steps the child forces one neighbour-list rebuild, so the peak includes one.
//! - `cargo xtask bench ucs`: one timed UCS run to 80 % post-peak ([`crate::bench_ucs`]).

use crate::CmdResult;
use clap::{Args, Subcommand};
use dem_core::{Stepper, World};
use dem_pack::{GenesisControl, PackSpec};
use std::time::Instant;

/// Benchmarks.
#[derive(Subcommand, Debug)]
pub enum Bench {
    /// Stepping throughput (particle-steps per second).
    Step(StepArgs),
    /// One UCS test to 80 % post-peak, timed (default: the paper's resolution).
    Ucs(crate::bench_ucs::UcsBenchArgs),
    /// Throughput and peak RSS against the number of disks (bonded lattice, one child
    /// process per size).
    Scaling(ScalingArgs),
    /// One size of `bench scaling`, measured in this process (run by `bench scaling`).
    #[command(hide = true)]
    ScalingChild(ChildArgs),
}

/// Arguments of `cargo xtask bench scaling`.
#[derive(Args, Debug)]
pub struct ScalingArgs {
    /// Target numbers of disks (each rounded to a square lattice `side x side`).
    #[arg(long, value_delimiter = ',', default_value = "10000,30000,100000,300000,1000000")]
    sizes: Vec<usize>,
    /// Steps to time per size; default: about 3e8 particle-steps per size, 20 to 1000 steps.
    #[arg(long)]
    steps: Option<u64>,
    /// Rayon threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Writes a figure (`<STEM>.svg`, `<STEM>.png`) of ns per particle-step and RSS per
    /// particle against N.
    #[arg(long)]
    plot: Option<std::path::PathBuf>,
}

/// Arguments of the hidden `bench scaling-child`.
#[derive(Args, Debug)]
pub struct ChildArgs {
    /// Lattice side (the specimen has side^2 disks).
    #[arg(long)]
    side: usize,
    /// Steps to time.
    #[arg(long)]
    steps: u64,
    /// Rayon threads.
    #[arg(long)]
    threads: usize,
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
    /// Steps this saved world (a `World::save` file, e.g. written by `--save-world`) instead
    /// of packing one; `--particles` and `--seed` are then ignored. Two builds timed on the
    /// same file step the same specimen, even when one of them changes the physics.
    #[arg(long)]
    world: Option<std::path::PathBuf>,
    /// Writes the specimen to this file before the timed steps.
    #[arg(long)]
    save_world: Option<std::path::PathBuf>,
}

/// Runs a benchmark.
pub fn run(which: Bench) -> CmdResult {
    match which {
        Bench::Step(a) => step(a),
        Bench::Ucs(a) => crate::bench_ucs::ucs(a),
        Bench::Scaling(a) => scaling(a),
        Bench::ScalingChild(a) => scaling_child(a),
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
    // A loaded world has no packing time (`pack_seconds` is null).
    let (mut world, pack_seconds) = match &a.world {
        Some(path) => (World::load(path).map_err(|e| format!("--world {}: {e}", path.display()))?, None),
        None => {
            let t_pack = Instant::now();
            let asm = pool.install(|| dem_pack::pack(&spec)).map_err(|e| e.to_string())?;
            (asm.world, Some(t_pack.elapsed().as_secs_f64()))
        }
    };
    if let Some(path) = &a.save_world {
        world.save(path).map_err(|e| format!("--save-world {}: {e}", path.display()))?;
    }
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

/// The bonded lattice of the scaling benchmark: `side x side` disks of
/// [`dem_core::bonded_lattice`] (Table 2 material, every neighbour bonded), set in motion with
/// random velocities up to 0.1 m/s, as the criterion benchmark and the throughput example do.
fn lattice_specimen(side: usize) -> Result<dem_core::World, String> {
    let spec = dem_core::LatticeSpec { nx: side, ny: side, ..dem_core::LatticeSpec::default() };
    let mut world =
        dem_core::bonded_lattice(&spec, dem_core::WorldConfig::default()).map_err(|e| e.to_string())?;
    dem_core::shake(&mut world, 0.1, 2).map_err(|e| e.to_string())?;
    Ok(world)
}

/// A field of `/proc/self/status` in bytes (Linux; `None` elsewhere).
fn proc_status_bytes(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line[field.len()..].trim().trim_end_matches("kB").trim().parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak RSS (`VmHWM`) to the current RSS (Linux: `5` to `/proc/self/clear_refs`).
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn scaling_child(a: ChildArgs) -> CmdResult {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build().map_err(|e| e.to_string())?;
    let t_build = Instant::now();
    let mut world = lattice_specimen(a.side)?;
    let build_seconds = t_build.elapsed().as_secs_f64();
    let peak_build = proc_status_bytes("VmHWM:");
    let reset = reset_peak_rss();
    let mut stepper = Stepper::new();
    let result: Result<(f64, dem_core::StageTimes, dem_core::StageTimes), String> = pool.install(|| {
        // The first step builds the neighbour list and the stepper's buffers (not timed).
        stepper.step(&mut world).map_err(|e| e.to_string())?;
        let before = stepper.stage_times();
        let t = Instant::now();
        stepper.run(&mut world, a.steps).map_err(|e| e.to_string())?;
        let elapsed = t.elapsed().as_secs_f64();
        let timed = stepper.stage_times();
        // One more step with a forced neighbour-list rebuild (untimed): long runs rebuild
        // every few hundred steps, so the peak RSS must include one.
        world.set_config(*world.config()).map_err(|e| e.to_string())?;
        stepper.step(&mut world).map_err(|e| e.to_string())?;
        Ok((elapsed, before, timed))
    });
    let (seconds, before, st) = result?;
    let peak_stepping = if reset { proc_status_bytes("VmHWM:") } else { None };
    let peak = match (peak_build, peak_stepping) {
        (Some(b), Some(s)) => Some(b.max(s)),
        (b, None) => b,
        (None, s) => s,
    };
    let n = world.particles().len();
    let per = |now: std::time::Duration, then: std::time::Duration| {
        (now - then).as_secs_f64() * 1e9 / (n as f64 * a.steps as f64)
    };
    let line = serde_json::json!({
        "bench": "scaling",
        "specimen": "hex lattice",
        "particles": n,
        "bonds": world.intact_bonds(),
        "pairs": world.pairs().len(),
        "steps": a.steps,
        "threads": a.threads,
        "seconds": seconds,
        "build_seconds": build_seconds,
        "particle_steps_per_s": n as f64 * a.steps as f64 / seconds,
        "ns_per_particle_step": seconds * 1e9 / (n as f64 * a.steps as f64),
        "stage_ns_per_particle_step": {
            "rebuild": per(st.rebuild, before.rebuild),
            "interactions": per(st.interactions, before.interactions),
            "gather": per(st.gather, before.gather),
            "walls": per(st.walls, before.walls),
            "integrate": per(st.integrate, before.integrate),
        },
        "peak_rss_bytes": peak,
        "rss_bytes_per_particle": peak.map(|b| b as f64 / n as f64),
        "peak_rss_build_bytes": peak_build,
        "peak_rss_stepping_bytes": peak_stepping,
    });
    println!("{line}");
    Ok(())
}

fn scaling(a: ScalingArgs) -> CmdResult {
    if a.sizes.is_empty() || a.sizes.iter().any(|&n| n < 100) || a.threads == 0 || a.steps == Some(0) {
        return Err(format!(
            "--sizes must list numbers >= 100 (got {:?}), --threads >= 1 (got {}), --steps >= 1",
            a.sizes, a.threads
        ));
    }
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut rows: Vec<serde_json::Value> = Vec::new();
    for &target in &a.sizes {
        let side = ((target as f64).sqrt().round() as usize).max(10);
        let n = side * side;
        let steps = a.steps.unwrap_or_else(|| (3e8 / n as f64).round().clamp(20.0, 1000.0) as u64);
        let out = std::process::Command::new(&exe)
            .args(["bench", "scaling-child", "--side", &side.to_string()])
            .args(["--steps", &steps.to_string(), "--threads", &a.threads.to_string()])
            .stderr(std::process::Stdio::inherit())
            .output()
            .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
        if !out.status.success() {
            return Err(format!("size {n}: child failed with {}", out.status));
        }
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text.lines().last().ok_or(format!("size {n}: child printed nothing"))?;
        let row: serde_json::Value = serde_json::from_str(line).map_err(|e| format!("size {n}: {e}"))?;
        println!("{row}");
        rows.push(row);
    }
    let num = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or(f64::NAN);
    let largest = rows.last().expect("at least one size");
    let summary = serde_json::json!({
        "bench": "scaling_summary",
        "threads": a.threads,
        "sizes": rows.iter().map(|r| r["particles"].clone()).collect::<Vec<_>>(),
        "particle_steps_per_s": rows.iter().map(|r| r["particle_steps_per_s"].clone()).collect::<Vec<_>>(),
        "rss_bytes_per_particle": rows.iter().map(|r| r["rss_bytes_per_particle"].clone()).collect::<Vec<_>>(),
        "largest_particles": largest["particles"],
        "largest_rss_bytes_per_particle": largest["rss_bytes_per_particle"],
        "slowest_over_fastest": rows.iter().map(|r| num(r, "ns_per_particle_step")).fold(0.0, f64::max)
            / rows.iter().map(|r| num(r, "ns_per_particle_step")).fold(f64::INFINITY, f64::min),
    });
    println!("{summary}");
    if let Some(stem) = a.plot {
        plot_scaling(&rows, &stem)?;
    }
    Ok(())
}

/// Figure of ns per particle-step and RSS per particle (/10) against log10 N.
fn plot_scaling(rows: &[serde_json::Value], stem: &std::path::Path) -> CmdResult {
    use dem_plot::plot::{Figure, Kind, Series};
    let pts = |key: &str, scale: f64| -> Vec<(f64, f64, f64)> {
        rows.iter()
            .filter_map(|r| Some(((r["particles"].as_f64()?).log10(), r[key].as_f64()? * scale, 0.0)))
            .collect()
    };
    let time = pts("ns_per_particle_step", 1.0);
    let rss = pts("rss_bytes_per_particle", 0.1);
    let ymax = time.iter().chain(&rss).map(|p| p.1).fold(0.0, f64::max) * 1.15;
    let xs: Vec<f64> = time.iter().map(|p| p.0).collect();
    let (x0, x1) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max));
    let series = |label: &str, points: Vec<(f64, f64, f64)>, colour| {
        vec![
            Series { label: label.into(), points: points.clone(), kind: Kind::Points, colour },
            Series { label: String::new(), points, kind: Kind::Line, colour },
        ]
    };
    let mut all = series("wall time per particle-step (ns)", time, 0);
    all.extend(series("peak RSS per particle (10 B)", rss, 1));
    let fig = Figure {
        title: "Stepping cost against specimen size (bonded lattice)".into(),
        x_label: "log10 N (disks)".into(),
        y_label: "ns per particle-step; peak RSS per particle / 10 B".into(),
        x_range: (x0 - 0.2, x1 + 0.2),
        y_range: (0.0, ymax.max(1.0)),
        series: all,
    };
    let files = dem_plot::plot::write(&fig, stem)?;
    for f in files {
        eprintln!("wrote {}", f.display());
    }
    Ok(())
}
