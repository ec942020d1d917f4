//! `cargo xtask bench ucs`: one UCS test to 80 % post-peak on a freshly packed 2 x 4 mm
//! specimen (Table 2 material, default UCS settings with the recommended adaptive loading),
//! timed, as one JSON line. Progress goes to stderr.

use crate::lab::{print_ucs_sample, throttle};
use crate::CmdResult;
use clap::Args;
use dem_pack::PackSpec;
use dem_study::{SpecimenMaterial, SpecimenRecipe};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::ucs::{run_ucs_with_progress, UcsConfig};
use std::time::Instant;

/// Arguments of `cargo xtask bench ucs`.
#[derive(Args, Debug)]
pub struct UcsBenchArgs {
    /// Coarsening F: radii times F (1 = paper, larger is coarser; old name --resolution).
    #[arg(long = "coarsening", alias = "resolution", default_value_t = 1.0)]
    resolution: f64,
    /// Seed of the specimen.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Rayon threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Platen speed (m/s, each platen); default: the UCS default.
    #[arg(long)]
    speed: Option<f64>,
    /// Speed multiplier until the first bond break (1 = constant speed); default: that of
    /// `AdaptiveLoading::RECOMMENDED`.
    #[arg(long)]
    elastic_factor: Option<f64>,
    /// Fraction of the initial bonds that may break at the elastic speed before the
    /// slowdown starts (default 0: at the first break).
    #[arg(long)]
    damage_allowance: Option<f64>,
}

/// Packs, runs and reports.
pub fn ucs(a: UcsBenchArgs) -> CmdResult {
    let mut cfg = UcsConfig {
        adaptive: AdaptiveLoading::RECOMMENDED.with_elastic_factor(a.elastic_factor),
        ..UcsConfig::default()
    };
    if let Some(v) = a.speed {
        cfg.platen_speed = v;
    }
    if let Some(d) = a.damage_allowance {
        cfg.adaptive.damage_allowance = d;
    }
    cfg.validate().map_err(|e| e.to_string())?;
    let spec = PackSpec { resolution: a.resolution, seed: a.seed, ..PackSpec::default() };
    spec.validate().map_err(|e| e.to_string())?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        if t == 0 {
            return Err("--threads must be >= 1 (got 0)".into());
        }
        pool = pool.num_threads(t);
    }
    let pool = pool.build().map_err(|e| e.to_string())?;
    let threads = pool.current_num_threads();
    pool.install(|| {
        eprintln!("packing the 2 x 4 mm specimen at resolution {} ...", a.resolution);
        let t_pack = Instant::now();
        let (specimen, _) =
            SpecimenRecipe::intact(SpecimenMaterial::table2(), spec).pack().map_err(|e| e.to_string())?;
        let pack_seconds = t_pack.elapsed().as_secs_f64();
        eprintln!("  {} disks in {pack_seconds:.1} s; loading ...", specimen.report.particles);
        let mut due = throttle();
        let (r, _) = run_ucs_with_progress(&specimen, &cfg, |s| {
            if due() {
                print_ucs_sample(s);
            }
        })
        .map_err(|e| e.to_string())?;
        let p = r.properties;
        let line = serde_json::json!({
            "bench": "ucs",
            "resolution": a.resolution,
            "seed": a.seed,
            "threads": threads,
            "particles": r.particles,
            "steps": r.steps,
            "seconds": r.seconds,
            "particle_steps_per_s": r.particles as f64 * r.steps as f64 / r.seconds,
            "pack_seconds": pack_seconds,
            "platen_speed_m_s": cfg.platen_speed,
            "elastic_factor": cfg.adaptive.elastic_factor,
            "damage_allowance": cfg.adaptive.damage_allowance,
            "stop": format!("{:?}", r.stop),
            "UCS_MPa": p.peak_stress / 1e6,
            "E_GPa": p.youngs_modulus.map(|e| e / 1e9),
            "nu": p.poisson_ratio,
            "sigma_ci_MPa": p.crack_initiation_stress.map(|s| s / 1e6),
            "cracks": r.cracks.len(),
        });
        println!("{line}");
        Ok(())
    })
}
