//! UCS acceptance on coarse specimens: the gauge E against an independent interior
//! measurement, the bedding compliance of the platen E, platen agreement, the post-peak
//! stop rule, and bad settings.

use dem_core::measure::average_stress;
use dem_core::{DVec2, Rect};
use dem_pack::{pack, Assembly, PackSpec};
use dem_tests::ucs::{run_ucs, run_ucs_with_progress, ModulusWindow, StopRule, UcsConfig, UcsStop};
use dem_tests::LabError;
use std::sync::OnceLock;

/// 1 x 2 mm at resolution 4 (~1,000 disks).
fn specimen() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| {
        pack(&PackSpec { width: 1e-3, height: 2e-3, resolution: 4.0, seed: 5, ..Default::default() }).unwrap()
    })
}

/// The 2 x 4 mm specimen at resolution 4 (~4,200 disks): wide enough for the interior
/// region of the modulus check to hold some 1,000 disks (on the 1 x 2 mm specimen the
/// interior stress of single specimens scattered by 2-3 % about the platen stress).
fn full_specimen() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| pack(&PackSpec { resolution: 4.0, seed: 5, ..Default::default() }).unwrap())
}

/// Slow elastic loading: ~40 P-wave transits of the specimen before `strain` is reached;
/// the modulus is fitted between 50 % and 100 % of it (after the start-up transient, in
/// which the two platen stresses still differ by a few per cent).
fn elastic(strain: f64) -> UcsConfig {
    elastic_to(strain, strain)
}

/// The loading of [`elastic`]`(window_top)`, stopped early at `strain`.
fn elastic_to(window_top: f64, strain: f64) -> UcsConfig {
    UcsConfig {
        platen_speed: 0.05,
        stop: StopRule::Strain(strain),
        modulus_window: ModulusWindow::Strain(0.5 * window_top, window_top),
        ramp_steps: 1000,
        sample_every: 20,
        ..UcsConfig::default()
    }
}

/// Least-squares displacement gradient d(u_y)/dy of the particles inside `region`.
fn interior_strain_yy(before: &[DVec2], after: &[DVec2], region: &Rect) -> f64 {
    let pts: Vec<(f64, f64)> = before
        .iter()
        .zip(after)
        .filter(|(b, _)| region.contains(**b))
        .map(|(b, a)| (b.y, a.y - b.y))
        .collect();
    let n = pts.len() as f64;
    let (my, mu) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = pts.iter().map(|p| (p.0 - my) * (p.1 - mu)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - my).powi(2)).sum();
    sxy / sxx
}

#[test]
fn platen_modulus_matches_an_independent_interior_measurement() {
    let a = full_specimen();
    let cfg = elastic(4e-4);
    let (r, world) = run_ucs_with_progress(a, &cfg, |_| {}).unwrap();
    assert_eq!(r.stop, UcsStop::Strain);
    let e_platen = r.properties.youngs_modulus.unwrap();
    let e_gauge = r.properties.youngs_modulus_gauge.unwrap();
    // Independent: the increment of the Love-Weber stress of the contacts and bonds in the
    // middle of the specimen over the strain of a least-squares fit to the particle
    // displacements there, between the two ends of the fit window (no platen contact and no
    // platen position enters).
    let s = a.specimen;
    let mid = Rect::new(
        s.min + DVec2::new(0.2 * s.width(), 0.25 * s.height()),
        s.max - DVec2::new(0.2 * s.width(), 0.25 * s.height()),
    );
    // The same loading stopped at the window's lower strain is a prefix of this run.
    let (_, world1) = run_ucs_with_progress(a, &elastic_to(4e-4, 2e-4), |_| {}).unwrap();
    let eps = -interior_strain_yy(world1.particles().pos(), world.particles().pos(), &mid);
    let sigma1 = -average_stress(&world1, &mid).yy;
    let sigma = -average_stress(&world, &mid).yy;
    let e_interior = (sigma - sigma1) / eps;
    // Platen stress over gauge strain vs interior stress over interior strain: two stress
    // measurements (boundary forces, internal contact forces) that equilibrium ties together.
    let diff = (e_gauge / e_interior - 1.0).abs();
    eprintln!("gauge E {e_gauge:e}, interior E {e_interior:e}, platen E {e_platen:e}");
    assert!(diff < 0.02, "gauge E {e_gauge:e} vs interior {e_interior:e} ({:.2} %)", 100.0 * diff);
    // The platen-gap strain also holds the platen contacts and the looser end layers, so it
    // reads a lower modulus (bedding error, ~7 % at this coarse resolution), never higher.
    assert!(e_platen < e_gauge && e_platen > 0.85 * e_gauge, "platen E {e_platen:e}, gauge E {e_gauge:e}");
    assert!(
        r.properties.platen_mismatch < 0.01,
        "platens differ by {:.2} %",
        100.0 * r.properties.platen_mismatch
    );
    let nu = r.properties.poisson_ratio.unwrap();
    assert!(nu > 0.0 && nu < 0.5, "nu {nu}");
}

/// The coarse specimen with weak bonds (tensile strength and cohesion 100 MPa), so that the
/// whole curve to the post-peak drop takes a few thousand steps.
fn weak_specimen() -> Assembly {
    let mut a = specimen().clone();
    let mut m = *a.world.material();
    m.bond.tensile_strength = 1e8;
    m.bond.cohesion = 1e8;
    a.world.set_material(m).unwrap();
    a
}

#[test]
fn post_peak_stop_rule_fires_below_eighty_percent() {
    // Weak bonds fail early, so the whole curve takes a few thousand steps.
    let a = weak_specimen();
    let cfg = UcsConfig { platen_speed: 1.0, ramp_steps: 200, sample_every: 20, ..UcsConfig::default() };
    let r = run_ucs(&a, &cfg).unwrap();
    assert_eq!(r.stop, UcsStop::PostPeak);
    let last = r.samples.last().unwrap();
    assert!(last.axial_stress < 0.8 * r.properties.peak_stress);
    assert!(last.cracks() > 0);
    let ci = r.properties.crack_initiation_stress.unwrap();
    assert!(ci > 0.0 && ci <= r.properties.peak_stress);
    assert!(r.properties.first_break_stress.unwrap() <= ci);
    // Every crack of the log is counted in the curve.
    assert_eq!(r.cracks.len() as u64, last.cracks());
}

#[test]
fn bad_settings_are_refused_naming_the_field() {
    let field = |cfg: UcsConfig| match run_ucs(specimen(), &cfg) {
        Err(LabError::InvalidParameter { field, .. }) => field,
        other => panic!("expected InvalidParameter, got {:?}", other.map(|r| r.stop)),
    };
    assert_eq!(field(UcsConfig { platen_speed: 0.0, ..Default::default() }), "platen_speed");
    assert_eq!(field(UcsConfig { platen_speed: -1.0, ..Default::default() }), "platen_speed");
    assert_eq!(
        field(UcsConfig {
            stop: StopRule::PostPeak { fraction: 1.2, strain_cap: 0.02 },
            ..Default::default()
        }),
        "stop.fraction"
    );
    assert_eq!(field(UcsConfig { stop: StopRule::Strain(-1e-3), ..Default::default() }), "stop.strain");
    assert_eq!(
        field(UcsConfig { modulus_window: ModulusWindow::PeakFraction(0.5, 0.1), ..Default::default() }),
        "modulus_window.hi"
    );
    assert_eq!(field(UcsConfig { sample_every: 0, ..Default::default() }), "sample_every");
}

/// The adaptive phase: the platens close at `elastic_factor` times the nominal speed until
/// the first bond break, then at the nominal speed; the elastic modulus it measures agrees
/// with a constant-speed run (the response before any break is linear elastic).
#[test]
fn adaptive_loading_is_fast_until_the_first_break_then_nominal() {
    use dem_tests::loading::AdaptiveLoading;
    use dem_tests::ucs::UcsRun;
    let a = weak_specimen();
    // Slow enough for the platen stress to follow the specimen (the P wave crosses the 2 mm
    // in ~370 steps; the ramp spans ~3 crossings).
    let nominal = 0.05;
    let base =
        UcsConfig { platen_speed: nominal, ramp_steps: 1000, sample_every: 20, ..UcsConfig::default() };
    let adaptive = UcsConfig {
        adaptive: AdaptiveLoading { elastic_factor: 2.0, slowdown_steps: 100, ..AdaptiveLoading::OFF },
        ..base
    };
    let mut run = UcsRun::new(&a, &adaptive).unwrap();
    let mut stepper = dem_core::Stepper::new();
    let (bottom, _) = run.platens;
    let mut speeds = Vec::new();
    while !run.is_done() {
        run.step(&mut stepper).unwrap();
        speeds.push((run.steps, run.phase.first_break_step, run.world.walls()[bottom].velocity.y));
    }
    let first = run.phase.first_break_step.expect("weak bonds break");
    let (ramp, slowdown) = (run.ramp_steps(), run.adaptive().slowdown_steps);
    assert!(first > ramp, "the first break came during the ramp (step {first} of {ramp})");
    // The slowdown lasts the configured 100 steps or one axial period, whichever is longer.
    assert_eq!(slowdown, run.period_steps.max(100));
    // Past the ramp and before the first break: 2x; once slowed down: nominal.
    for &(step, fb, v) in &speeds {
        if step > ramp && fb.is_none() {
            assert_eq!(v, 2.0 * nominal, "step {step}");
        }
        if fb.is_some_and(|s0| step > s0 + slowdown + 1) {
            assert_eq!(v, nominal, "step {step}");
        }
    }
    let fast = run.finish(0.0).0;
    let slow = run_ucs(&a, &base).unwrap();
    assert!(fast.steps < slow.steps, "{} vs {} steps", fast.steps, slow.steps);
    let (ef, es) = (fast.properties.youngs_modulus.unwrap(), slow.properties.youngs_modulus.unwrap());
    assert!((ef / es - 1.0).abs() < 0.01, "E {ef:e} (adaptive) vs {es:e} (constant)");
}

/// With a damage allowance the platens keep the elastic speed after the first break, until
/// that fraction of the initial bonds has broken, and only then slow down to the nominal speed.
#[test]
fn damage_allowance_keeps_the_fast_speed_until_that_share_of_bonds_broke() {
    use dem_tests::loading::AdaptiveLoading;
    use dem_tests::ucs::UcsRun;
    let a = weak_specimen();
    let nominal = 0.05;
    let loading = AdaptiveLoading {
        elastic_factor: 2.0,
        slowdown_steps: 100,
        damage_allowance: 0.01,
        ..AdaptiveLoading::OFF
    };
    let config = UcsConfig {
        platen_speed: nominal,
        ramp_steps: 1000,
        sample_every: 20,
        adaptive: loading,
        ..UcsConfig::default()
    };
    let mut run = UcsRun::new(&a, &config).unwrap();
    let threshold = loading.slowdown_threshold(run.initial.1);
    assert!(threshold > 1, "the specimen is too small for the test: threshold {threshold}");
    let mut stepper = dem_core::Stepper::new();
    let (bottom, _) = run.platens;
    let mut history = Vec::new();
    while !run.is_done() {
        run.step(&mut stepper).unwrap();
        let (t, s) = run.world.broken_counts();
        history.push((run.steps, t + s, run.phase.first_break_step, run.world.walls()[bottom].velocity.y));
    }
    let s0 = run.phase.first_break_step.expect("the weak bonds break past the allowance");
    // The slowdown started at the step that reached the threshold, not at the first break.
    let at = history.iter().find(|h| h.0 == s0).unwrap();
    assert!(at.1 >= threshold, "slowed down with {} of {threshold} bonds broken", at.1);
    let before = history.iter().rev().find(|h| h.0 < s0).unwrap();
    assert!(before.1 < threshold, "{} bonds broken the step before", before.1);
    let (ramp, slowdown) = (run.ramp_steps(), run.adaptive().slowdown_steps);
    let fast_cracks = history.iter().filter(|h| h.0 > ramp && h.2.is_none() && h.1 > 0);
    assert!(fast_cracks.clone().count() > 0, "no step at the elastic speed with a broken bond");
    for &(step, _, _, v) in fast_cracks {
        assert_eq!(v, 2.0 * nominal, "step {step}");
    }
    for &(step, _, fb, v) in &history {
        if fb.is_some_and(|s| step > s + slowdown + 1) {
            assert_eq!(v, nominal, "step {step}");
        }
    }
}

/// Root-mean-square deviation of the axial stress from its least-squares line against the
/// axial strain, over the samples with strain in `[lo, hi]` (Pa), and the mean stress there.
fn stress_scatter(r: &dem_tests::ucs::UcsResult, lo: f64, hi: f64) -> (f64, f64) {
    let w: Vec<_> = r.samples.iter().filter(|s| s.axial_strain >= lo && s.axial_strain <= hi).collect();
    let x: Vec<f64> = w.iter().map(|s| s.axial_strain).collect();
    let y: Vec<f64> = w.iter().map(|s| s.axial_stress).collect();
    let k = dem_tests::fit::slope(&x, &y).expect("at least 3 samples with spread in the window");
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let ss = x.iter().zip(&y).map(|(a, b)| (b - my - k * (a - mx)).powi(2)).sum::<f64>();
    ((ss / n).sqrt(), my)
}

/// Set-up revision 2: the speed ramp lasts at least one period of the specimen's first
/// axial mode, `T = 2 h / sqrt(Ebar / rho)` (a linear velocity change over a whole period
/// leaves that mode at rest), whatever `ramp_steps` says. At sixteen times the slow speed
/// of [`elastic`], a 20-step ramp stretched to that period gives the slow run's modulus and
/// a smooth curve: E 0.2 % below the slow run's, the stress within 0.1 % (rms) of its line.
/// Without the stretch (`axial_period = 0`, revision 1) the platens strike the specimen: E
/// came out 1.7 % low and the stress scattered by 1.8 % about its line (checked by hand).
#[test]
fn the_speed_ramp_lasts_one_axial_period_and_leaves_the_curve_smooth() {
    use dem_tests::ucs::{axial_period, UcsRun};
    let a = specimen();
    let strain = 1.2e-3;
    let slow = run_ucs(a, &elastic(strain)).unwrap();
    let fast_config = UcsConfig { platen_speed: 0.8, ramp_steps: 20, sample_every: 5, ..elastic(strain) };
    let mut run = UcsRun::new(a, &fast_config).unwrap();
    // The period by hand: bond modulus and mean density of the specimen.
    let (w0, h0) = run.size;
    let p = run.world.particles();
    let mass: f64 = p.mass().iter().sum();
    let rho = mass / (w0 * h0 * run.world.config().thickness);
    let by_hand = 2.0 * h0 / (run.world.material().bond.emod / rho).sqrt();
    approx::assert_relative_eq!(run.axial_period, by_hand, max_relative = 1e-12);
    approx::assert_relative_eq!(axial_period(h0, run.world.material().bond.emod, rho), by_hand);
    let mut stepper = dem_core::Stepper::new();
    let (bottom, _) = run.platens;
    let mut speeds = Vec::new();
    while !run.is_done() {
        run.step(&mut stepper).unwrap();
        speeds.push(run.world.walls()[bottom].velocity.y);
    }
    let ramp = run.ramp_steps();
    let dt = run.world.clock().dt;
    assert!(ramp > 20 && ramp as f64 >= run.axial_period / dt, "ramp {ramp} steps, dt {dt:e}");
    // Linear ramp to the full speed over `ramp` steps.
    for (k, &v) in speeds.iter().enumerate().take(ramp as usize + 10) {
        let expected = 0.8 * ((k + 1) as f64 / ramp as f64).min(1.0);
        approx::assert_relative_eq!(v, expected, max_relative = 1e-12);
    }
    let fast = run.finish(0.0).0;
    let (ef, es) = (fast.properties.youngs_modulus.unwrap(), slow.properties.youngs_modulus.unwrap());
    assert!((ef / es - 1.0).abs() < 0.01, "E {ef:e} (fast) vs {es:e} (slow)");
    let (rms, mean) = stress_scatter(&fast, 0.5 * strain, strain);
    assert!(rms < 0.005 * mean, "stress scatter {rms:e} Pa about its line, mean {mean:e} Pa");
}
