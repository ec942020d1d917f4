//! `cargo xtask lab <ucs|3pb|senb>`: one virtual test on a freshly packed specimen, with
//! progress on stderr; writes `<out>/result.json` (the full result) and prints a one-line
//! JSON summary with the properties in the units named by their keys.

use crate::study::runner::write_atomic;
use crate::CmdResult;
use clap::{Args, ValueEnum};
use dem_core::Material;
use dem_defects::{carve, place, Placement, PoreSpec};
use dem_pack::{pack, PackSpec};
use dem_tests::bending::{run_bend, BendConfig};
use dem_tests::ucs::{run_ucs_with_progress, UcsConfig};
use std::path::PathBuf;
use std::time::Instant;

/// Which test.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Test {
    /// Uniaxial compression of the 2 x 4 mm specimen.
    Ucs,
    /// Three-point bending of the 3.6 x 0.75 mm beam, span 3 mm.
    #[value(name = "3pb")]
    ThreePoint,
    /// Single-edge-notched beam, notch 0.375 mm.
    Senb,
}

/// Arguments of `cargo xtask lab`.
#[derive(Args, Debug)]
pub struct LabArgs {
    /// The test.
    test: Test,
    /// `table2` (the paper's micro-parameters) or a JSON file holding a `Material`.
    #[arg(long, default_value = "table2")]
    material: String,
    /// Resolution factor F (1 = paper).
    #[arg(long, default_value_t = 1.0)]
    resolution: f64,
    /// Seed of the specimen (and of the pores).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Pores `N,AR,B_M`: count, aspect ratio b/a, semi-minor axis in metres (UCS only).
    #[arg(long)]
    pores: Option<String>,
    /// Platen (UCS, each) or pin (bending) speed (m/s); default: the test's default.
    #[arg(long)]
    speed: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "results/lab")]
    out: PathBuf,
}

fn material(name: &str) -> Result<Material, String> {
    match name {
        "table2" => Ok(Material::table2()),
        "calibrated" => Err("the calibrated set does not exist yet (see docs/validation.md)".into()),
        path => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
            let m: Material = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
            m.validate().map_err(|e| format!("{path}: {e}"))?;
            Ok(m)
        }
    }
}

fn parse_pores(s: &str) -> Result<(usize, f64, f64), String> {
    let bad = || format!("--pores must be N,AR,B_M (e.g. 30,0.5,30e-6), got '{s}'");
    let v: Vec<&str> = s.split(',').collect();
    if v.len() != 3 {
        return Err(bad());
    }
    Ok((
        v[0].trim().parse().map_err(|_| bad())?,
        v[1].trim().parse().map_err(|_| bad())?,
        v[2].trim().parse().map_err(|_| bad())?,
    ))
}

/// Runs the command.
pub fn run(a: LabArgs) -> CmdResult {
    let out = if a.out.is_absolute() { a.out.clone() } else { crate::project_root().join(&a.out) };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let m = material(&a.material)?;
    if let Some(v) = a.speed {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("--speed must be > 0 m/s, got {v}"));
        }
    }
    let base = match a.test {
        Test::Ucs => PackSpec::default(),
        _ => PackSpec::beam(),
    };
    let spec = PackSpec { resolution: a.resolution, seed: a.seed, material: m, ..base };
    let t0 = Instant::now();
    eprintln!(
        "packing {:.2} x {:.2} mm at resolution {} (seed {}) ...",
        spec.width * 1e3,
        spec.height * 1e3,
        spec.resolution,
        spec.seed
    );
    let mut specimen = pack(&spec).map_err(|e| e.to_string())?;
    eprintln!(
        "  {} particles, {} bonds, porosity {:.4}, {:.1} s",
        specimen.report.particles, specimen.report.bonds, specimen.report.porosity, specimen.report.seconds
    );
    let mut carve_report = None;
    if let Some(p) = &a.pores {
        let (n, ar, b) = parse_pores(p)?;
        let pore_spec = PoreSpec::new(n, ar, b).map_err(|e| e.to_string())?;
        let region = dem_defects::Rect::try_new(specimen.specimen.min, specimen.specimen.max)
            .map_err(|e| e.to_string())?;
        let pores = place(&pore_spec, &Placement::new(region), a.seed).map_err(|e| e.to_string())?;
        let area = specimen.specimen.area();
        let r = carve(&mut specimen.world, &pores, area).map_err(|e| e.to_string())?;
        eprintln!(
            "  carved {} pores: p = {:.4}, q = {:.4}, {} particles removed",
            n, r.content, r.eccentricity, r.removed_particles
        );
        carve_report = Some(r);
    }
    let test_name = match a.test {
        Test::Ucs => "ucs",
        Test::ThreePoint => "3pb",
        Test::Senb => "senb",
    };
    let (summary, full) = match a.test {
        Test::Ucs => {
            let mut cfg = UcsConfig::default();
            if let Some(v) = a.speed {
                cfg.platen_speed = v;
            }
            let mut last = Instant::now();
            let (r, _) = run_ucs_with_progress(&specimen, &cfg, |s| {
                if last.elapsed().as_secs_f64() > 2.0 {
                    last = Instant::now();
                    eprintln!(
                        "  step {:>8}  strain {:.5}  stress {:>8.1} MPa  cracks {}",
                        s.step,
                        s.axial_strain,
                        s.axial_stress / 1e6,
                        s.cracks()
                    );
                }
            })
            .map_err(|e| e.to_string())?;
            let p = r.properties;
            let summary = serde_json::json!({
                "test": test_name, "particles": r.particles, "steps": r.steps, "seconds": r.seconds,
                "stop": format!("{:?}", r.stop),
                "E_GPa": p.youngs_modulus.map(|e| e / 1e9), "E_gauge_GPa": p.youngs_modulus_gauge.map(|e| e / 1e9),
                "nu": p.poisson_ratio, "UCS_MPa": p.peak_stress / 1e6, "strain_at_peak": p.strain_at_peak,
                "sigma_ci_MPa": p.crack_initiation_stress.map(|s| s / 1e6),
                "first_break_MPa": p.first_break_stress.map(|s| s / 1e6),
                "cracks": r.cracks.len(),
            });
            (summary, serde_json::to_value(&r).map_err(|e| e.to_string())?)
        }
        Test::ThreePoint | Test::Senb => {
            let mut cfg =
                if matches!(a.test, Test::Senb) { BendConfig::senb() } else { BendConfig::default() };
            if let Some(v) = a.speed {
                cfg.pin_speed = v;
            }
            eprintln!("  bending at {} m/s ...", cfg.pin_speed);
            let r = run_bend(&specimen, &cfg).map_err(|e| e.to_string())?;
            let summary = serde_json::json!({
                "test": test_name, "particles": r.particles, "steps": r.steps, "seconds": r.seconds,
                "post_peak_stop": r.post_peak_stop,
                "peak_load_N_per_m": r.peak_load, "bending_MPa": r.bending_strength / 1e6,
                "KIC_MPa_sqrt_m": r.fracture_toughness.map(|k| k / 1e6),
                "cracks": r.cracks.len(),
            });
            (summary, serde_json::to_value(&r).map_err(|e| e.to_string())?)
        }
    };
    let doc = serde_json::json!({
        "summary": summary, "genesis": specimen.report, "pores": carve_report, "result": full,
        "total_seconds": t0.elapsed().as_secs_f64(),
    });
    let path = out.join("result.json");
    write_atomic(&path, &serde_json::to_string(&doc).map_err(|e| e.to_string())?)?;
    eprintln!("wrote {}", path.display());
    println!("{summary}");
    Ok(())
}
