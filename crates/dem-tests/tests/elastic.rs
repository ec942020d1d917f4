//! The static UCS solve against the dynamic UCS test on the same specimen: Young's modulus
//! over the same strain window, from two independent computations (a sparse linear solve
//! and explicit time stepping).

use dem_pack::{pack, PackSpec};
use dem_static::ContactMode;
use dem_tests::elastic::{run_static_ucs, static_check, static_config_over_dynamic_window, StaticUcsConfig};
use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig};

#[test]
fn static_and_dynamic_moduli_agree_on_a_small_specimen() {
    let asm = pack(&PackSpec { resolution: 6.0, seed: 2, width: 1e-3, height: 2e-3, ..PackSpec::default() })
        .unwrap();
    let window = (1.5e-4, 3e-4);
    let dynamic = run_ucs(
        &asm,
        &UcsConfig {
            platen_speed: 0.15,
            ramp_steps: 1500,
            sample_every: 50,
            stop: StopRule::Strain(window.1),
            modulus_window: ModulusWindow::Strain(window.0, window.1),
            ..UcsConfig::default()
        },
    )
    .unwrap();
    let e_dynamic = dynamic.properties.youngs_modulus.unwrap();
    let stat = run_static_ucs(
        &asm,
        &StaticUcsConfig { strain: window.1, load_steps: 6, window, ..StaticUcsConfig::default() },
    )
    .unwrap();
    let rel = stat.youngs_modulus / e_dynamic - 1.0;
    println!(
        "E static {:.1} GPa, dynamic {:.1} GPa ({:+.2} %), {} particles",
        stat.youngs_modulus * 1e-9,
        e_dynamic * 1e-9,
        100.0 * rel,
        stat.particles
    );
    assert!(rel.abs() < 0.01, "static {:e} against dynamic {e_dynamic:e} Pa", stat.youngs_modulus);
    // The same comparison set up from the dynamic result: its samples' strain range, steps
    // evenly over it.
    let (config, (lo, hi)) = static_config_over_dynamic_window(&dynamic, ContactMode::ActiveSet).unwrap();
    assert!(lo >= window.0 && hi <= window.1 && hi - lo > 0.5 * (window.1 - window.0), "[{lo:e}, {hi:e}]");
    assert_eq!((config.strain, config.first_strain), (hi, Some(lo)));
    let matched = run_static_ucs(&asm, &config).unwrap();
    let rel = matched.youngs_modulus / e_dynamic - 1.0;
    println!("over the dynamic samples' range: {:+.2} %", 100.0 * rel);
    assert!(rel.abs() < 0.01, "static {:e} against dynamic {e_dynamic:e} Pa", matched.youngs_modulus);
    // The packaged check (what `lab ucs --static-check` and the studies keep) is that solve.
    let c = static_check(&asm, &dynamic).unwrap();
    assert_eq!(
        (c.youngs_modulus, c.poisson_ratio, c.window_strain),
        (matched.youngs_modulus, matched.poisson_ratio, (lo, hi))
    );
    assert_eq!(
        (c.dynamic_youngs_modulus, c.dynamic_poisson_ratio.to_bits()),
        (e_dynamic, dynamic.properties.poisson_ratio.unwrap().to_bits())
    );
    assert!((c.youngs_modulus_difference_percent() - 100.0 * rel).abs() < 1e-9);
    // The initial tangent sticks every contact in compression: stiffer than none sliding is
    // not guaranteed, but it is a different solve.
    assert_ne!(c.tangent_youngs_modulus, c.youngs_modulus);
}
