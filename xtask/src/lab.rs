//! `cargo xtask lab <ucs|3pb|senb>`: one virtual test on a freshly packed (or loaded)
//! specimen, with progress on stderr, optional VTK snapshots and checkpoints (`--resume`
//! continues a killed run); writes `<out>/result.json` (and, for UCS, the failure mode with a
//! crack map and rose diagram) and prints a one-line JSON summary.

use crate::CmdResult;
use clap::{Args, ValueEnum};
use dem_core::vtk::Encoding;
use dem_study::lab::{prepare, session, LabMeta, LabSettings, Test};
use dem_study::lab_plus::PlusTest;
use dem_study::run_file::write_text;
use dem_study::specimen_material::SpecimenMaterial;
use dem_study::test_kind::TestKind;
use dem_tests::bending::{BendConfig, BendRun, NotchShape};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::session::SessionOptions;
use dem_tests::ucs::{UcsConfig, UcsRun};
use dem_tests::Tick;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The test on the command line (dem-study stays free of clap).
#[derive(Debug, Clone, Copy, PartialEq, ValueEnum)]
pub enum TestArg {
    /// Uniaxial compression of the 2 x 4 mm specimen.
    Ucs,
    /// Three-point bending of the 3.6 x 0.75 mm beam, span 3 mm.
    #[value(name = "3pb")]
    ThreePoint,
    /// Single-edge-notched beam, notch 0.375 mm.
    Senb,
    /// The UCS specimen's elastic response by a static solve (no time stepping): one JSON
    /// line with E and nu (contacts following the load) and the initial-tangent values.
    Elastic,
    /// Confined compression of the UCS specimen, sides held at `--confinement` by servo walls.
    Biaxial,
    /// Diametral compression of a `--diameter` disk: sigma_t = 2 P / (pi D t).
    Brazilian,
    /// Direct tension of the UCS specimen between clamped end layers.
    Tension,
}

impl From<TestArg> for Test {
    fn from(a: TestArg) -> Test {
        match a {
            TestArg::Ucs | TestArg::Elastic | TestArg::Biaxial | TestArg::Brazilian | TestArg::Tension => {
                Test::Ucs
            }
            TestArg::ThreePoint => Test::ThreePoint,
            TestArg::Senb => Test::Senb,
        }
    }
}

/// The SENB notch shape on the command line (dem-tests stays free of clap).
#[derive(Debug, Clone, Copy, PartialEq, ValueEnum)]
pub enum NotchShapeArg {
    /// Particles deleted in a slot `--notch-width` wide.
    Slot,
    /// Bonds cut along the mid-span line: a sharp pre-crack.
    Crack,
}

impl From<NotchShapeArg> for NotchShape {
    fn from(a: NotchShapeArg) -> NotchShape {
        match a {
            NotchShapeArg::Slot => NotchShape::Slot,
            NotchShapeArg::Crack => NotchShape::Crack,
        }
    }
}

/// Arguments of `cargo xtask lab`.
#[derive(Args, Debug)]
pub struct LabArgs {
    /// The test.
    test: TestArg,
    /// `table2` (the paper's micro-parameters), the name of a set in `studies/materials/`
    /// (`calibrated`, `calibrated-f2`, `calibrated-f4`, `calibrated-shear`: packed with its
    /// genesis material) or a JSON file holding a `Material` or a material set (the
    /// `set.json` of `cargo xtask calibrate`).
    #[arg(long, default_value = "table2")]
    material: String,
    /// Coarsening F: radii times F (1 = paper, larger is coarser; old name --resolution).
    #[arg(long = "coarsening", alias = "resolution", default_value_t = 1.0)]
    resolution: f64,
    /// Seed of the specimen (and of the pores).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Specimen width (m); default: the test's (2 mm UCS, 3.6 mm beams).
    #[arg(long)]
    width: Option<f64>,
    /// Specimen height (m); default: the test's (4 mm UCS, 0.75 mm beams).
    #[arg(long)]
    height: Option<f64>,
    /// Load this assembly file (`cargo xtask pack --out`) instead of packing a specimen.
    #[arg(long)]
    specimen: Option<PathBuf>,
    /// Pores `N,AR,B_M`: count, aspect ratio b/a, semi-minor axis in metres (UCS only).
    #[arg(long)]
    pores: Option<String>,
    /// Platen (UCS, each) or pin (bending) speed (m/s); default: the test's default.
    #[arg(long)]
    speed: Option<f64>,
    /// Speed multiplier until the first bond break (1 = constant speed); default: the
    /// validated `AdaptiveLoading::RECOMMENDED` (UCS: 8; with `--pores`
    /// `RECOMMENDED_POROUS`: 4) and `RECOMMENDED_BENDING` (3PB, SENB: 16, with a rewind),
    /// see docs/validation.md.
    #[arg(long)]
    elastic_factor: Option<f64>,
    /// UCS only: fraction of the initial bonds that may break at the elastic speed before
    /// the slowdown starts (default 0: slow down at the first break; an experiment, see
    /// docs/validation.md).
    #[arg(long)]
    damage_allowance: Option<f64>,
    /// Friction coefficient of the UCS platens (default 0: frictionless, the paper does not
    /// say; 0.7 is the ball-ball friction of Table 2).
    #[arg(long)]
    platen_friction: Option<f64>,
    /// Notch width of the SENB test (m); default two mean particle diameters (the paper does
    /// not give it).
    #[arg(long)]
    notch_width: Option<f64>,
    /// Shape of the SENB notch: `slot` (particles deleted, the default) or `crack` (bonds cut
    /// along the mid-span line: a sharp pre-crack of zero width).
    #[arg(long, value_enum)]
    notch_shape: Option<NotchShapeArg>,
    /// Support span of the bending tests (m); default 3 mm.
    #[arg(long)]
    span: Option<f64>,
    /// `elastic` only: axial strain of the last load step.
    #[arg(long, default_value_t = 1e-3)]
    strain: f64,
    /// `elastic` only: load steps up to `--strain` (E and nu are fitted over those at or
    /// above `--window-from`).
    #[arg(long, default_value_t = 4)]
    load_steps: usize,
    /// `elastic` only: axial strain of the first load step (default: even steps from zero);
    /// the others run evenly from it to `--strain`.
    #[arg(long)]
    first_strain: Option<f64>,
    /// `elastic` only: lower end of the fit window (axial strain from the initial gap).
    #[arg(long, default_value_t = 0.0)]
    window_from: f64,
    /// `ucs` only: after the dynamic run, solve the same specimen statically over the
    /// dynamic fit's strain window (`dem_static`) and print both, with their differences.
    #[arg(long)]
    static_check: bool,
    /// `biaxial`: confining stress sigma_3 (Pa, e.g. 50e6). `brazilian`: disk diameter (m,
    /// default 2e-3), cut from a square specimen as wide.
    #[arg(long)]
    confinement: Option<f64>,
    #[arg(long)]
    diameter: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "results/lab")]
    out: PathBuf,
    /// Write a VTK snapshot every K steps (and at step 0) to `<out>/vtk/series.pvd`; also
    /// writes the event snapshots.
    #[arg(long, default_value_t = 0)]
    vtk_every: u64,
    /// Write VTK snapshots at the peak, at the post-peak drop and at the end
    /// (`<out>/vtk/events.pvd`).
    #[arg(long)]
    vtk_events: bool,
    /// Write VTK arrays as ASCII text instead of base64 binary.
    #[arg(long)]
    vtk_ascii: bool,
    /// UCS: also write `<out>/crackgrowth.gif`, the crack map growing beside the stress-strain
    /// and crack-count curves, one frame per curve sample from the first cracks on.
    #[arg(long)]
    animate: bool,
    /// Checkpoint the whole run every K steps to `<out>/checkpoint.ckpt` (atomic).
    #[arg(long, default_value_t = 0)]
    checkpoint_every: u64,
    /// Continue from `<out>/checkpoint.ckpt` (a fresh run if there is none).
    #[arg(long)]
    resume: bool,
}

/// One progress line of a UCS run on stderr.
pub(crate) fn print_ucs_sample(s: &dem_tests::ucs::UcsSample) {
    eprintln!(
        "  step {:>8}  strain {:.5}  stress {:>8.1} MPa  cracks {}",
        s.step,
        s.axial_strain,
        s.axial_stress / 1e6,
        s.cracks()
    );
}

/// A progress printer's clock: true at most once every 2 s.
pub(crate) fn throttle() -> impl FnMut() -> bool {
    let mut last = Instant::now();
    move || {
        if last.elapsed().as_secs_f64() > 2.0 {
            last = Instant::now();
            true
        } else {
            false
        }
    }
}

/// Runs the command.
pub fn run(a: LabArgs) -> CmdResult {
    let test: Test = a.test.into();
    if a.test != TestArg::Elastic
        && (a.strain != 1e-3 || a.load_steps != 4 || a.first_strain.is_some() || a.window_from != 0.0)
    {
        return Err(
            "--strain, --load-steps, --first-strain and --window-from apply to `lab elastic` only".into()
        );
    }
    if a.static_check && a.test != TestArg::Ucs {
        return Err("--static-check applies to `lab ucs` only".into());
    }
    let out = if a.out.is_absolute() { a.out.clone() } else { crate::project_root().join(&a.out) };
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    for (name, v) in [
        ("--speed", a.speed),
        ("--width", a.width),
        ("--height", a.height),
        ("--span", a.span),
        ("--notch-width", a.notch_width),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be finite and > 0, got {v}"));
            }
        }
    }
    if let Some(mu) = a.platen_friction {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(format!("--platen-friction must be finite and >= 0, got {mu}"));
        }
        if test != Test::Ucs {
            return Err("--platen-friction applies to the UCS test only".into());
        }
    }
    if a.damage_allowance.is_some() && test != Test::Ucs {
        return Err("--damage-allowance applies to the UCS test only".into());
    }
    if a.notch_width.is_some() && test != Test::Senb {
        return Err("--notch-width applies to the SENB test only".into());
    }
    // The default shape is stored as absent, so `--notch-shape slot` and no flag are the same run.
    let notch_shape = a.notch_shape.map(NotchShape::from).filter(|s| *s != NotchShape::Slot);
    if notch_shape.is_some() && test != Test::Senb {
        return Err("--notch-shape applies to the SENB test only".into());
    }
    if notch_shape == Some(NotchShape::Crack) && a.notch_width.is_some() {
        return Err("--notch-width does not apply to --notch-shape crack (a crack has no width)".into());
    }
    let SpecimenMaterial { material, genesis } = SpecimenMaterial::named(&a.material)?;
    let settings = LabSettings {
        test,
        material,
        genesis,
        resolution: a.resolution,
        seed: a.seed,
        size: (a.width, a.height),
        specimen: a.specimen.clone(),
        pores: a.pores.clone(),
        speed: a.speed,
        elastic_factor: a.elastic_factor,
        damage_allowance: a.damage_allowance,
        platen_friction: a.platen_friction,
        notch_width: a.notch_width,
        notch_shape,
        bending_revision: (test != Test::Ucs).then_some(dem_tests::bending::SETUP_REVISION),
        ucs_revision: (test == Test::Ucs).then_some(dem_tests::ucs::SETUP_REVISION),
        span: a.span,
    };
    if (a.confinement.is_some() && a.test != TestArg::Biaxial)
        || (a.diameter.is_some() && a.test != TestArg::Brazilian)
    {
        return Err("--confinement applies to `lab biaxial` only, --diameter to `lab brazilian` only".into());
    }
    let plus = match a.test {
        TestArg::Biaxial => Some(PlusTest::Biaxial {
            confinement: a.confinement.ok_or("`lab biaxial` needs --confinement SIGMA3 (Pa, >= 0)")?,
        }),
        TestArg::Brazilian => Some(PlusTest::Brazilian { diameter: a.diameter.unwrap_or(2e-3) }),
        TestArg::Tension => Some(PlusTest::Tension),
        _ => None,
    };
    if let Some(test) = plus {
        let o = dem_study::lab_plus::run(test, &settings, &out, &crate::terminal::Terminal::handle())?;
        let doc = serde_json::json!({ "summary": o.summary, "result": o.result });
        write_text(&out.join("result.json"), &serde_json::to_string(&doc).map_err(|e| e.to_string())?)?;
        println!("{}", o.summary);
        return Ok(());
    }
    if a.test == TestArg::Elastic {
        let config = dem_tests::elastic::StaticUcsConfig {
            strain: a.strain,
            load_steps: a.load_steps,
            first_strain: a.first_strain,
            window: (a.window_from, 1.0),
            platen_friction: a.platen_friction.unwrap_or(0.0),
            contacts: dem_static::ContactMode::ActiveSet,
        };
        return run_elastic(&settings, &config);
    }
    let opts = SessionOptions {
        dir: out.clone(),
        vtk_every: a.vtk_every,
        vtk_events: a.vtk_events || a.vtk_every > 0,
        encoding: if a.vtk_ascii { Encoding::Ascii } else { Encoding::Base64 },
        checkpoint_every: a.checkpoint_every,
    };
    let test_name = TestKind::from(test).name();
    let (summary, full, meta, seconds) = match test {
        Test::Ucs => {
            let s = session(a.resume, &opts, &settings, &crate::terminal::Terminal::handle(), || {
                let (specimen, meta) = prepare(&settings, &crate::terminal::Terminal::handle())?;
                let schedule = AdaptiveLoading::recommended_ucs(a.pores.is_some());
                let mut cfg = UcsConfig {
                    adaptive: schedule.with_elastic_factor(a.elastic_factor),
                    ..UcsConfig::default()
                };
                if let Some(d) = a.damage_allowance {
                    cfg.adaptive.damage_allowance = d;
                }
                if let Some(v) = a.speed {
                    cfg.platen_speed = v;
                }
                if let Some(mu) = a.platen_friction {
                    cfg.platen_friction = mu;
                }
                Ok((UcsRun::new(&specimen, &cfg).map_err(|e| e.to_string())?, meta))
            })?;
            let mut due = throttle();
            let (run, meta, seconds) = s
                .run_to_end(&opts, |run: &UcsRun, tick: &Tick| {
                    if tick.sampled && due() {
                        print_ucs_sample(run.samples.last().expect("sampled"));
                    }
                })
                .map_err(|e| e.to_string())?;
            let (r, _) = run.finish(seconds);
            let p = r.properties;
            let title = format!("UCS, resolution {}, seed {}", settings.resolution, settings.seed);
            let failure = dem_study::lab::failure_pictures(
                &r.cracks,
                &meta,
                &title,
                &out,
                &crate::terminal::Terminal::handle(),
            );
            if a.animate {
                crack_growth(&r, &meta, &out)?;
            }
            let beside = match a.static_check {
                true => Some(
                    dem_study::lab::static_beside(&settings, &r, &crate::terminal::Terminal::handle())
                        .map_err(|e| format!("--static-check: {e}"))?,
                ),
                false => None,
            };
            let first_break_step = r.cracks.first().map(|c| c.step);
            let summary = serde_json::json!({
                "test": test_name, "particles": r.particles, "steps": r.steps, "seconds": r.seconds,
                "stop": format!("{:?}", r.stop),
                "E_GPa": p.youngs_modulus.map(|e| e / 1e9), "E_gauge_GPa": p.youngs_modulus_gauge.map(|e| e / 1e9),
                "nu": p.poisson_ratio, "UCS_MPa": p.peak_stress / 1e6, "strain_at_peak": p.strain_at_peak,
                "sigma_ci_MPa": p.crack_initiation_stress.map(|s| s / 1e6),
                "first_break_MPa": p.first_break_stress.map(|s| s / 1e6),
                "cracks": r.cracks.len(),
                "mode": failure.map(|(m, _)| m.label()),
                "axial_fraction": failure.and_then(|(_, f)| f),
                "first_break_step": first_break_step,
                "steps_before_first_break": first_break_step.map(|k| k as f64 / r.steps.max(1) as f64),
                "static": beside,
            });
            (summary, serde_json::to_value(&r).map_err(|e| e.to_string())?, meta, seconds)
        }
        Test::ThreePoint | Test::Senb => {
            let s = session(a.resume, &opts, &settings, &crate::terminal::Terminal::handle(), || {
                let (specimen, meta) = prepare(&settings, &crate::terminal::Terminal::handle())?;
                let mut cfg =
                    if matches!(test, Test::Senb) { BendConfig::senb() } else { BendConfig::default() };
                cfg.adaptive = AdaptiveLoading::RECOMMENDED_BENDING.with_elastic_factor(a.elastic_factor);
                if let Some(v) = a.speed {
                    cfg.pin_speed = v;
                }
                if let Some(v) = a.span {
                    cfg.span = v;
                }
                if let Some(v) = a.notch_width {
                    cfg.notch_width = v;
                }
                if let Some(shape) = settings.notch_shape {
                    cfg.notch_shape = shape;
                }
                eprintln!("  bending at {} m/s ...", cfg.pin_speed);
                Ok((BendRun::new(&specimen, &cfg).map_err(|e| e.to_string())?, meta))
            })?;
            let mut due = throttle();
            let (run, meta, seconds) = s
                .run_to_end(&opts, |run: &BendRun, tick: &Tick| {
                    if tick.sampled && due() {
                        let s = run.samples.last().expect("sampled");
                        eprintln!(
                            "  step {:>8}  deflection {:.3e} m  load {:>8.1} N/m  cracks {}",
                            s.step,
                            s.deflection,
                            s.load,
                            s.cracks.0 + s.cracks.1
                        );
                    }
                })
                .map_err(|e| e.to_string())?;
            let r = run.finish(seconds);
            let summary = serde_json::json!({
                "test": test_name, "particles": r.particles, "steps": r.steps, "seconds": r.seconds,
                "post_peak_stop": r.post_peak_stop,
                "peak_load_N_per_m": r.peak_load, "bending_MPa": r.bending_strength / 1e6,
                "KIC_MPa_sqrt_m": r.fracture_toughness.map(|k| k / 1e6),
                "cracks": r.cracks.len(),
            });
            let mut summary = summary;
            if let Some((depth, width, removed)) = r.notch {
                // The notch as cut, so that two SENB summaries say which notch each had.
                let notch = serde_json::json!({
                    "notch_shape": r.config.notch_shape, "notch_depth_mm": depth * 1e3,
                    "notch_width_mm": width * 1e3, "notch_particles_removed": removed,
                    "notch_bonds_cut": r.notch_bonds_cut,
                });
                if let (Some(s), Some(n)) = (summary.as_object_mut(), notch.as_object()) {
                    s.extend(n.clone());
                }
            }
            (summary, serde_json::to_value(&r).map_err(|e| e.to_string())?, meta, seconds)
        }
    };
    let doc = serde_json::json!({
        "summary": summary, "genesis": meta.genesis, "pores": meta.pores, "result": full,
        "total_seconds": meta.prepare_seconds + seconds,
    });
    let path = out.join("result.json");
    write_text(&path, &serde_json::to_string(&doc).map_err(|e| e.to_string())?)?;
    remove_checkpoint(&opts.checkpoint_path())?;
    eprintln!("wrote {}", path.display());
    if opts.vtk_events {
        eprintln!("wrote VTK snapshots to {}", opts.vtk_dir().display());
    }
    println!("{summary}");
    Ok(())
}

/// Writes `<out>/crackgrowth.gif` of a finished compression test.
fn crack_growth(r: &dem_tests::ucs::UcsResult, meta: &LabMeta, out: &Path) -> CmdResult {
    let region = meta.region.ok_or("--animate: the checkpoint holds no specimen geometry")?;
    let s = &meta.settings;
    let title = format!(
        "UCS, resolution {}, seed {}: {:.0} MPa",
        s.resolution,
        s.seed,
        r.properties.peak_stress / 1e6
    );
    let path = out.join("crackgrowth.gif");
    dem_study::growth::animate_ucs(r, region, &meta.pore_ellipses, title, &path)?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// Removes the checkpoint of a finished run (its result is written).
fn remove_checkpoint(path: &Path) -> CmdResult {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Width of a specimen's particles' extent times the thickness (m^2 per m of height).
fn specimen_width(a: &dem_pack::Assembly) -> f64 {
    let (lo, hi) = dem_tests::specimen::extent(&a.world);
    (hi.x - lo.x) * a.world.config().thickness
}

/// `cargo xtask lab elastic`: the specimen of `settings`, solved statically twice (contacts
/// following the load, and the initial tangent), one JSON line on stdout.
fn run_elastic(settings: &LabSettings, config: &dem_tests::elastic::StaticUcsConfig) -> CmdResult {
    use dem_static::ContactMode;
    use dem_tests::elastic::{run_static_ucs, StaticUcsConfig};
    let (specimen, meta) = prepare(settings, &crate::terminal::Terminal::handle())?;
    let config = *config;
    let active = run_static_ucs(&specimen, &config).map_err(|e| e.to_string())?;
    let tangent =
        run_static_ucs(&specimen, &StaticUcsConfig { contacts: ContactMode::InitialTangent, ..config })
            .map_err(|e| e.to_string())?;
    let line = serde_json::json!({
        "particles": active.particles,
        "bonds": active.bonds,
        "dofs": active.dofs,
        "floating_held": active.floating_held,
        "pinned_bodies": active.pinned_bodies,
        "cycling_contacts": active.cycling_contacts,
        "hold_force_N": [active.hold_force.0, active.hold_force.1],
        "platen_force_N": active.curve.last().map(|p| p.axial_stress * specimen_width(&specimen)),
        "E_GPa": active.youngs_modulus * 1e-9,
        "E_gauge_GPa": active.youngs_modulus_gauge * 1e-9,
        "nu": active.poisson_ratio,
        "E_tangent_GPa": tangent.youngs_modulus * 1e-9,
        "nu_tangent": tangent.poisson_ratio,
        "load_steps": config.load_steps,
        "strain": config.strain,
        "first_strain": config.first_strain,
        "window_from": config.window.0,
        "seated_strain": active.seated_strain,
        "active_set_iterations": active.active_set_iterations,
        "factorisations": active.curve.iter().map(|p| p.factorisations).sum::<usize>(),
        "solve_seconds": active.solve_seconds,
        "tangent_solve_seconds": tangent.solve_seconds,
        "prepare_seconds": meta.prepare_seconds,
        "pores": meta.pores.as_ref().map(|p| serde_json::json!({"p": p.content, "q": p.eccentricity})),
        "seed": settings.seed,
        "resolution": settings.resolution,
    });
    println!("{line}");
    Ok(())
}
