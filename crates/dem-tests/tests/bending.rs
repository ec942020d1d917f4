//! Bending acceptance on a coarse beam (3.6 x 0.75 mm at resolution 4, ~1,400 disks): the
//! notch exists with the requested depth, a fast 3PB run reaches its post-peak stop with the
//! pin load balanced by the support reactions, and bad settings are refused.

use dem_pack::{pack, Assembly, PackSpec};
use dem_tests::bending::{run_bend, BendConfig, BendRun, NotchShape};
use dem_tests::LabError;
use std::sync::OnceLock;

fn beam() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| pack(&PackSpec { resolution: 4.0, seed: 3, ..PackSpec::beam() }).unwrap())
}

/// Lower face `y0` and mid-span `xc` of the unnotched test beam, from its disks' extent
/// (computed here, independently of the bending module).
fn lower_face_and_mid_span() -> (f64, f64) {
    let p = beam().world.particles();
    let y0 = p.pos().iter().zip(p.radius()).map(|(x, r)| x.y - r).fold(f64::INFINITY, f64::min);
    let (a, b) = p
        .pos()
        .iter()
        .zip(p.radius())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (x, r)| (a.min(x.x - r), b.max(x.x + r)));
    (y0, 0.5 * (a + b))
}

#[test]
fn the_notch_is_cut_to_the_requested_depth_at_mid_span() {
    let cfg = BendConfig { max_steps: 1, ..BendConfig::senb() };
    let r = run_bend(beam(), &cfg).unwrap();
    let (depth, width, removed) = r.notch.unwrap();
    assert_eq!(depth, 0.375e-3);
    assert!(removed > 0 && r.particles + removed == beam().world.particles().len());
    // Independent check on the original beam: every particle whose centre is inside the notch
    // rectangle is gone, and the count matches.
    let p = beam().world.particles();
    let (y0, xc) = lower_face_and_mid_span();
    let inside = p.pos().iter().filter(|x| (x.x - xc).abs() < 0.5 * width && x.y < y0 + depth).count();
    assert_eq!(inside, removed);
    // A crack-like notch: ~2 particle diameters wide, half the depth of the beam.
    assert!(width > 3.0 * p.min_radius() && width < 6.0 * p.max_radius());
    assert!((depth / r.size.1 - 0.5).abs() < 0.02, "a/W = {}", depth / r.size.1);
}

#[test]
fn a_crack_notch_cuts_the_bonds_across_mid_span_up_to_its_depth_and_no_more() {
    let cfg = BendConfig { notch_shape: NotchShape::Crack, ..BendConfig::senb() };
    let run = BendRun::new(beam(), &cfg).unwrap();
    let original = &beam().world;
    assert_eq!(run.world.particles().len(), original.particles().len(), "no particle removed");
    assert_eq!(run.notch, Some((0.375e-3, 0.0, 0)));
    // Independent count on the original beam: bonds whose centre line meets x = xc below the
    // notch tip (by interpolation along the bond).
    let (lo_y, xc) = lower_face_and_mid_span();
    let crossing_below = |world: &dem_core::World, tip: f64| {
        let pos = world.particles().pos();
        world
            .bonds()
            .iter()
            .filter(|bd| {
                let (u, v) = (pos[bd.i as usize], pos[bd.j as usize]);
                (u.x - xc) * (v.x - xc) < 0.0 && u.y + (v.y - u.y) * (xc - u.x) / (v.x - u.x) <= tip
            })
            .count()
    };
    let tip = lo_y + 0.375e-3;
    let expected = crossing_below(original, tip);
    assert!(expected > 10, "the notch line meets {expected} bonds");
    assert_eq!(run.notch_bonds_cut, expected);
    assert_eq!(crossing_below(&run.world, tip), 0);
    // The ligament above the tip is intact.
    assert_eq!(crossing_below(&run.world, f64::INFINITY), crossing_below(original, f64::INFINITY) - expected);
    assert_eq!(run.world.bonds().len(), original.bonds().len() - expected);
}

/// A pin driven so fast that it reaches the deflection cap before the supports feel it has
/// no sample in equilibrium: that is an error naming the cause, not a strength of 0.
#[test]
fn a_run_without_a_sample_in_equilibrium_is_an_error() {
    use dem_tests::loading::AdaptiveLoading;
    let cfg = BendConfig {
        pin_speed: 20.0,
        ramp_steps: 1,
        adaptive: AdaptiveLoading::OFF,
        sample_every: 5,
        deflection_cap: 2e-4,
        ..BendConfig::default()
    };
    let mut run = BendRun::new(beam(), &cfg).unwrap();
    run.flexural_period = 0.0; // the one-step ramp
    let mut stepper = dem_core::Stepper::new();
    let err = loop {
        match run.step(&mut stepper) {
            Ok(_) => assert!(!run.is_done() && run.steps < 10_000, "stopped without an error"),
            Err(e) => break e,
        }
    };
    assert!(matches!(err, LabError::NotQuasiStatic(_)), "{err}");
    assert!(err.to_string().contains("deflection cap") && err.to_string().contains("20 m/s"), "{err}");
}

#[test]
fn supports_and_pin_start_on_the_beam_surface_without_overlap() {
    // Each support and the pin must touch the disk nearest to it (gap 0 to rounding) and
    // overlap none: a gap lets the pin throw the free beam onto the supports under the fast
    // elastic phase. Checked against the segments' distances to every disk.
    for cfg in [BendConfig::default(), BendConfig::senb()] {
        let run = BendRun::new(beam(), &cfg).unwrap();
        let p = run.world.particles();
        let (l, r, pin) = run.walls;
        for k in [l, r, pin] {
            let wall = &run.world.walls()[k];
            let gap = p
                .pos()
                .iter()
                .zip(p.radius())
                .map(|(x, rad)| (*x - wall.closest_point(*x)).length() - rad)
                .fold(f64::INFINITY, f64::min);
            assert!(gap.abs() < 1e-9 * p.min_radius(), "wall {k}: gap {gap:e} m");
        }
    }
}

#[test]
fn three_point_bending_reaches_its_post_peak_stop_in_equilibrium() {
    // A pin at 0.1 m/s (2x the default, within 1.5 % of its strength) keeps the test short.
    let cfg = BendConfig { pin_speed: 0.1, ramp_steps: 500, sample_every: 50, ..BendConfig::default() };
    let r = run_bend(beam(), &cfg).unwrap();
    assert!(r.post_peak_stop, "stopped without passing the peak");
    let last = r.samples.last().unwrap();
    assert!(last.load < 0.8 * r.peak_load);
    // On the elastic branch (30-80 % of the peak, before cracking makes the beam ring) the
    // supports carry the pin load: within 5 %.
    let ipeak = r.samples.iter().position(|s| s.load == r.peak_load).unwrap();
    let branch =
        r.samples[..ipeak].iter().filter(|s| s.load > 0.3 * r.peak_load && s.load < 0.8 * r.peak_load);
    assert!(branch.clone().count() >= 5);
    for s in branch {
        assert!((s.reaction / s.load - 1.0).abs() < 0.05, "load {} reaction {}", s.load, s.reaction);
    }
    let expected = 3.0 * r.peak_load * 3e-3 / (2.0 * 1.0 * r.size.1 * r.size.1);
    assert!((r.bending_strength / expected - 1.0).abs() < 1e-12);
    assert!(r.fracture_toughness.is_none());
}

#[test]
fn bad_bending_settings_are_refused() {
    let field = |cfg: BendConfig| match run_bend(beam(), &cfg) {
        Err(LabError::InvalidParameter { field, .. }) => field,
        other => panic!("expected InvalidParameter, got {:?}", other.map(|r| r.steps)),
    };
    assert_eq!(field(BendConfig { pin_speed: 0.0, ..Default::default() }), "pin_speed");
    assert_eq!(field(BendConfig { span: 4e-3, ..Default::default() }), "span");
    assert_eq!(field(BendConfig { notch_depth: 0.8e-3, ..Default::default() }), "notch_depth");
    assert_eq!(field(BendConfig { post_peak_fraction: 1.0, ..Default::default() }), "post_peak_fraction");
    // A crack notch needs a depth and has no width.
    let crack = BendConfig { notch_shape: NotchShape::Crack, ..BendConfig::senb() };
    assert_eq!(field(BendConfig { notch_depth: 0.0, ..crack }), "notch_depth");
    assert_eq!(field(BendConfig { notch_width: 20e-6, ..crack }), "notch_width");
}

/// Adaptive loading with a rewind: fast until the first break, back to a saved state at
/// most 80 % of that load, then the nominal speed. Against a constant-speed run on the same
/// beam: the same strength within 2 % (seed-to-seed chaos of single beams is of this order,
/// the validation runs agree to 0.6 %), fewer steps, and no crack in the history before the
/// state the run returned to.
#[test]
fn a_rewinding_adaptive_run_gives_the_constant_speed_strength_in_fewer_steps() {
    use dem_tests::loading::AdaptiveLoading;
    let constant = BendConfig { pin_speed: 0.1, ramp_steps: 500, sample_every: 50, ..BendConfig::default() };
    let adaptive = BendConfig {
        adaptive: AdaptiveLoading { elastic_factor: 8.0, ..AdaptiveLoading::RECOMMENDED_BENDING },
        ..constant
    };
    let slow = run_bend(beam(), &constant).unwrap();
    let mut run = BendRun::new(beam(), &adaptive).unwrap();
    let mut stepper = dem_core::Stepper::new();
    while !run.is_done() {
        run.step(&mut stepper).unwrap();
    }
    let back_to = run.phase.first_break_step.expect("a break happened");
    // A run serialised with saved states (a checkpoint) continues to the same end.
    let mut copy = BendRun::new(beam(), &adaptive).unwrap();
    let mut stepper = dem_core::Stepper::new();
    while copy.phase.snapshots.len() < 2 {
        copy.step(&mut stepper).unwrap();
    }
    let mut copy: BendRun = serde_json::from_str(&serde_json::to_string(&copy).unwrap()).unwrap();
    let mut stepper = dem_core::Stepper::new();
    while !copy.is_done() {
        copy.step(&mut stepper).unwrap();
    }
    assert!(copy == run, "the resumed run differs");
    let fast = run.finish(0.0);
    assert!(fast.post_peak_stop);
    assert!(fast.discarded_steps > 0, "no rewind happened");
    assert!(
        fast.steps + fast.discarded_steps < slow.steps,
        "{} + {} vs {}",
        fast.steps,
        fast.discarded_steps,
        slow.steps
    );
    let ratio = fast.bending_strength / slow.bending_strength;
    assert!((ratio - 1.0).abs() < 0.02, "{:e} vs {:e} Pa", fast.bending_strength, slow.bending_strength);
    // The history restarts from the saved state: consecutive samples, and every crack of the
    // final history formed after the state the run returned to.
    assert!(fast.samples.windows(2).all(|w| w[1].step == w[0].step + 50));
    assert!(fast.cracks.iter().all(|c| c.step > back_to), "a crack from the discarded branch");
    assert!(fast.samples.iter().filter(|s| s.step <= back_to).all(|s| s.cracks == (0, 0)));
}

/// The pin strikes the beam if its speed ramps up much faster than the beam's first flexural
/// period: the pin load then rises with no support reaction (the beam's inertia), which broke
/// bonds and ended paper-scale SENB runs early. The ramp now lasts at least that period.
/// With the fast elastic phase (x16) and a one-step ramp: the old set-up strikes (a pin
/// load above half the intact maximum with no reaction), the new one stays balanced.
#[test]
fn a_fast_pin_does_not_strike_the_beam() {
    use dem_tests::bending::EQUILIBRIUM_TOLERANCE;
    use dem_tests::loading::AdaptiveLoading;
    let cfg =
        BendConfig { ramp_steps: 1, adaptive: AdaptiveLoading::RECOMMENDED_BENDING, ..BendConfig::senb() };
    // Largest relative imbalance (load - reaction) / load among the samples before the first
    // break that carry more than half the largest load of that stretch.
    let imbalance = |run: &BendRun| {
        let intact: Vec<_> = run.samples.iter().take_while(|s| s.cracks == (0, 0)).collect();
        let top = intact.iter().map(|s| s.load).fold(0.0, f64::max);
        intact
            .iter()
            .filter(|s| s.load > 0.5 * top)
            .map(|s| (s.load - s.reaction) / s.load)
            .fold(0.0, f64::max)
    };
    let finish = |mut run: BendRun| {
        let mut stepper = dem_core::Stepper::new();
        while !run.is_done() {
            run.step(&mut stepper).unwrap();
        }
        run
    };
    let mut old = BendRun::new(beam(), &cfg).unwrap();
    old.flexural_period = 0.0; // set-up revision 2: the ramp is `ramp_steps` alone
    let old = finish(old);
    let new = finish(BendRun::new(beam(), &cfg).unwrap());
    assert!(imbalance(&old) > 0.9, "the one-step ramp should strike: {}", imbalance(&old));
    assert!(imbalance(&new) < 0.5, "the period ramp struck: {}", imbalance(&new));
    assert!(new.ramp_steps() > 1000, "ramp {} steps", new.ramp_steps());
    // The peak is a sample in equilibrium. (What the strike does to the rest of the old run
    // depends on the last bits of the arithmetic: a rewind to near the start under results
    // revision 4, a stop on a load drop of the ringing beam after 7,400 steps under revision
    // 5. Either is wrong, and neither is asserted here.)
    let at_peak = new.samples.iter().find(|s| s.load == new.peak).unwrap();
    assert!((at_peak.reaction - at_peak.load).abs() <= EQUILIBRIUM_TOLERANCE * at_peak.load);
    // After the rewind the pin held still until the beam was at rest: the deflection did not
    // change, and the samples of the last flexural period of the hold were balanced.
    use dem_tests::bending::{Settling, SETTLE_TOLERANCE};
    let Some(Settling { from, resumed: Some(resumed), .. }) = new.settling else {
        panic!("the fast phase should rewind and hold: {:?}", new.settling)
    };
    let held: Vec<_> = new.samples.iter().filter(|s| s.step > from && s.step <= resumed).collect();
    let window = (new.ramp_steps() / new.config.sample_every) as usize;
    assert!(held.len() >= window, "{} samples held, window {window}", held.len());
    assert!(held.windows(2).all(|w| w[0].deflection == w[1].deflection), "the pin moved during the hold");
    assert!(held[held.len() - window..]
        .iter()
        .all(|s| (s.reaction - s.load).abs() <= SETTLE_TOLERANCE * s.load));
    let after = new.samples.iter().find(|s| s.step > resumed + new.ramp_steps()).unwrap();
    assert!(after.deflection > held[0].deflection, "loading went on after the hold");
}

#[test]
fn a_beam_broken_through_reaches_its_post_peak_stop() {
    // At a 5 % threshold the stop waits until the beam has broken through (peak 80.8 kN/m at
    // 6.5 um; the halves then carry a few hundred N/m). It must fire there, not load on to
    // the deflection cap (37.5 um, about 600,000 steps): `max_steps` ends such a run as a
    // cap. Which of `post_peak_drop`'s two rules fires is the unit tests' business.
    let cfg = BendConfig {
        pin_speed: 0.1,
        ramp_steps: 500,
        sample_every: 50,
        post_peak_fraction: 0.05,
        max_steps: 200_000,
        ..BendConfig::default()
    };
    let r = run_bend(beam(), &cfg).unwrap();
    assert!(r.post_peak_stop, "stopped by a cap after {} steps", r.steps);
    let last = r.samples.last().unwrap();
    let at_peak = r.samples.iter().find(|s| s.load == r.peak_load).unwrap();
    assert!(last.load < 0.05 * r.peak_load);
    assert!(last.deflection < 2.0 * at_peak.deflection, "{} against {}", last.deflection, at_peak.deflection);
}
