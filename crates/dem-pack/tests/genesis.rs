//! Genesis acceptance figures on a coarse specimen (the 2 x 4 mm specimen at resolution 4,
//! ~4,200 disks, a few seconds): porosity, floaters, fabric, residual stress; and on a smaller
//! one (1 x 2 mm, ~1,000 disks): determinism across thread counts, seeds, bad requests and
//! file round trips.

use dem_pack::{pack, Assembly, PackError, PackSpec};
use std::sync::OnceLock;

fn coarse(seed: u64) -> PackSpec {
    PackSpec { width: 1e-3, height: 2e-3, resolution: 4.0, seed, ..PackSpec::default() }
}

fn packed() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| pack(&coarse(7)).expect("coarse specimen packs"))
}

/// The UCS specimen at resolution 4. (The wall layer of a rigid vessel is looser than the
/// bulk, so a narrow specimen has a higher porosity: 1 x 2 mm at resolution 4 gives ~0.169.)
fn ucs_coarse() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| pack(&PackSpec { resolution: 4.0, seed: 7, ..PackSpec::default() }).unwrap())
}

#[test]
fn coarse_specimen_meets_the_genesis_figures() {
    let r = &ucs_coarse().report;
    assert!(r.particles > 4000 && r.particles < 4400, "{} particles", r.particles);
    // Paper-scale target 0.16 +- 0.002; at 4,200 disks seeds scatter by ~0.001 and the
    // looser wall layer weighs four times more than at paper resolution, so allow 0.005.
    assert!((r.porosity - 0.16).abs() < 0.005, "porosity {}", r.porosity);
    assert!(r.floater_fraction < 0.01, "floaters {}", r.floater_fraction);
    assert!(r.fabric_anisotropy < 0.05, "fabric anisotropy {}", r.fabric_anisotropy);
    // |residual mean stress| < 1 % of the 2 GPa compressive strength.
    assert!(r.residual_mean_stress_pa.abs() < 20e6, "residual {} Pa", r.residual_mean_stress_pa);
    assert!(r.bonds_per_particle > 3.0, "bonds per particle {}", r.bonds_per_particle);
    assert_eq!(ucs_coarse().world.walls().len(), 0, "released from the vessel");
    for s in &r.stages {
        assert!(!s.stop.is_empty(), "stage {} must say why it stopped", s.name);
    }
}

#[test]
fn same_seed_is_bit_identical_at_one_and_two_threads() {
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| pack(&coarse(3)).unwrap().world.to_json().unwrap())
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn different_seeds_give_different_specimens() {
    let a = pack(&coarse(3)).unwrap();
    assert_ne!(a.world.particles().pos(), packed().world.particles().pos());
}

#[test]
fn unachievable_requests_are_refused_with_the_field_named() {
    let field = |spec: PackSpec| match pack(&spec) {
        Err(PackError::InvalidParameter { field, .. }) => field,
        other => panic!("expected InvalidParameter, got {:?}", other.map(|a| a.report.particles)),
    };
    assert_eq!(field(PackSpec { porosity: 0.05, ..coarse(1) }), "porosity");
    assert_eq!(field(PackSpec { radius_ratio: 0.9, ..coarse(1) }), "radius_ratio");
    assert_eq!(field(PackSpec { width: 2e-5, ..coarse(1) }), "width/height");
    assert_eq!(field(PackSpec { resolution: f64::NAN, ..coarse(1) }), "resolution");
    assert_eq!(field(PackSpec { isotropic_stress: -1.0, ..coarse(1) }), "isotropic_stress");
}

#[test]
fn assembly_round_trips_and_bad_files_are_named() {
    let dir = std::env::temp_dir().join(format!("dem-pack-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a.json");
    packed().save(&path).unwrap();
    let back = Assembly::load(&path).unwrap();
    assert!(back == *packed());
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 3]).unwrap();
    let e = Assembly::load(&path).unwrap_err().to_string();
    assert!(e.contains("a.json"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
