//! End-to-end: pack a coarse specimen, carve random pores, run an elastic UCS; the whole
//! pipeline is bit-identical at 1 and 2 threads, and pores lower the modulus in the order
//! the homogenisation schemes bound it.

use dem_defects::{carve, place, OverlapPolicy, Placement, PoreSpec, Rect};
use dem_pack::{pack, PackSpec};
use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig, UcsResult};

fn elastic() -> UcsConfig {
    UcsConfig {
        platen_speed: 0.2,
        ramp_steps: 500,
        sample_every: 20,
        stop: StopRule::Strain(3e-4),
        modulus_window: ModulusWindow::Strain(1.5e-4, 3e-4),
        ..UcsConfig::default()
    }
}

/// 1 x 2 mm at resolution 4 with `n` circular pores of radius 60 um (several particles).
fn pipeline(n: usize) -> (UcsResult, f64, f64) {
    let mut a =
        pack(&PackSpec { width: 1e-3, height: 2e-3, resolution: 4.0, seed: 21, ..Default::default() })
            .unwrap();
    let region = Rect::try_new(a.specimen.min, a.specimen.max).unwrap();
    let pores = if n == 0 {
        Vec::new()
    } else {
        let spec = PoreSpec::new(n, 1.0, 60e-6).unwrap();
        place(&spec, &Placement::new(region).with_overlap(OverlapPolicy::Reject { min_gap: 40e-6 }), 9)
            .unwrap()
    };
    let area = a.specimen.area();
    let report = carve(&mut a.world, &pores, area).unwrap();
    (run_ucs(&a, &elastic()).unwrap(), report.content, report.eccentricity)
}

#[test]
fn pack_carve_and_test_are_bit_identical_at_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let (r, _, _) = pool.install(|| pipeline(6));
        let mut r = r;
        r.seconds = 0.0; // wall-clock time is the one thing allowed to differ
        serde_json::to_string(&r).unwrap()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn pores_soften_the_specimen_within_physical_bounds() {
    let (intact, _, _) = pipeline(0);
    let (porous, p, q) = pipeline(10);
    let e0 = intact.properties.youngs_modulus.unwrap();
    let e = porous.properties.youngs_modulus.unwrap();
    let ratio = e / e0;
    assert!(p > 0.05 && q == 0.0, "p = {p}, q = {q}");
    // Circular holes at p ~ 0.07: the DEM ratio must fall below 1 and stay above the
    // self-consistent lower estimate minus a margin for the coarse, single-seed specimen.
    let scs = homog::self_consistent(p, q).unwrap();
    let nia = homog::non_interaction(p, q).unwrap();
    assert!(ratio < 1.0 - 0.5 * (1.0 - nia), "E/E0 = {ratio:.3} hardly softened (NIA {nia:.3})");
    assert!(ratio > scs - 0.1, "E/E0 = {ratio:.3} far below self-consistent {scs:.3}");
}

#[test]
fn carving_a_packed_specimen_removes_the_pore_area_times_the_solid_fraction() {
    let mut a =
        pack(&PackSpec { width: 1e-3, height: 2e-3, resolution: 4.0, seed: 22, ..Default::default() })
            .unwrap();
    let solid_fraction = 1.0 - a.report.porosity;
    let region = Rect::try_new(a.specimen.min, a.specimen.max).unwrap();
    let spec = PoreSpec::new(8, 0.5, 50e-6).unwrap();
    let placement = Placement::new(region)
        .with_overlap(OverlapPolicy::Reject { min_gap: 60e-6 })
        .with_boundary(dem_defects::BoundaryPolicy::FullyInside);
    let pores = place(&spec, &placement, 5).unwrap();
    let area = a.specimen.area();
    let n0 = a.world.particles().len();
    let report = carve(&mut a.world, &pores, area).unwrap();
    let pore_area: f64 = pores.iter().map(|e| e.area()).sum();
    // Deleting the disks whose centres fall in a pore removes, on average, the solid fraction
    // of the pore area; the error is set by the disks cut by each perimeter: a band of about
    // one mean radius on either side, whose disks count fully or not at all.
    let expected = solid_fraction * pore_area;
    let r_mean = 0.5 * (a.report.radius_range.0 + a.report.radius_range.1);
    let band: f64 = pores.iter().map(|e| e.perimeter() * r_mean).sum::<f64>() * solid_fraction;
    let err = (report.removed_solid_area - expected).abs();
    assert!(
        err < 0.5 * band,
        "removed {:e} m^2, expected {expected:e} +- {:e}",
        report.removed_solid_area,
        0.5 * band
    );
    assert_eq!(report.remaining_particles + report.removed_particles, n0);
    // Nothing refers to a deleted particle and no centre is left inside a pore.
    let n = a.world.particles().len();
    assert!(a.world.bonds().iter().all(|b| (b.j as usize) < n));
    assert!(a.world.pairs().iter().all(|c| (c.j() as usize) < n));
    for x in a.world.particles().pos() {
        assert!(pores.iter().all(|e| !e.contains(*x)));
    }
    // The carved specimen still runs.
    let r = run_ucs(&a, &elastic()).unwrap();
    assert!(r.properties.youngs_modulus.unwrap() > 0.0);
}

#[test]
fn the_model_is_exactly_self_similar_under_a_power_of_two_rescaling() {
    // Doubling every length (specimen, radii, bond gap) keeps stiffness per thickness
    // (kn = 2 t min(R) E* / (R1 + R2)), scales masses by 4 and the time step by 2, so the
    // same platen speed reaches the same strain in the same number of steps. With a factor
    // of two every floating-point operation scales exactly, so the two runs agree bit for
    // bit once lengths are divided by 2: a check of the dimensional consistency of genesis,
    // contact, bond, integration and measurement together.
    let small =
        pack(&PackSpec { width: 0.5e-3, height: 1e-3, resolution: 4.0, seed: 4, ..Default::default() })
            .unwrap();
    let large = pack(&PackSpec { width: 1e-3, height: 2e-3, resolution: 8.0, seed: 4, ..Default::default() })
        .unwrap();
    assert_eq!(small.world.particles().len(), large.world.particles().len());
    for (a, b) in small.world.particles().pos().iter().zip(large.world.particles().pos()) {
        assert_eq!(2.0 * *a, *b);
    }
    assert_eq!(small.report.porosity, large.report.porosity);
    let (rs, rl) = (run_ucs(&small, &elastic()).unwrap(), run_ucs(&large, &elastic()).unwrap());
    assert_eq!(rs.steps, rl.steps);
    assert_eq!(rs.properties.youngs_modulus, rl.properties.youngs_modulus);
    assert_eq!(rs.properties.poisson_ratio, rl.properties.poisson_ratio);
}
