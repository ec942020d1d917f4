//! Properties of the assembled stiffness on random bonded lattices: symmetric and positive
//! semi-definite, rigid-body motions in its null space, Betti's reciprocity of the solve,
//! and its quadratic form equal to the strain energy dem-core reports after the same small
//! displacement is stepped in.

use dem_core::{bonded_lattice, DVec2, Fixity, LatticeSpec, Stepper, World, WorldConfig};
use dem_static::{
    solve_ramped, ContactMode, FloatingPolicy, Load, ParticleDisplacement, PointLoad, StaticOptions,
    StaticRun,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const TANGENT: StaticOptions = StaticOptions {
    contacts: ContactMode::InitialTangent,
    contact_range: 0.1,
    max_iterations: 60,
    tolerance: 1e-9,
    floating: FloatingPolicy::Error,
};

/// A bonded lattice; with `overlap` its radii grow by 3 % so that neighbours press on each
/// other, without it they are 0.9-0.95 of half the spacing and no two disks touch.
fn lattice(seed: u64, overlap: bool) -> World {
    let spec = if overlap {
        LatticeSpec { nx: 7, ny: 6, jitter: 0.02, seed, ..LatticeSpec::default() }
    } else {
        LatticeSpec {
            nx: 7,
            ny: 6,
            jitter: 0.01,
            radius_fraction: (0.9, 0.95),
            seed,
            ..LatticeSpec::default()
        }
    };
    let mut world = bonded_lattice(&spec, WorldConfig::default()).unwrap();
    if overlap {
        // Radii up by 3 %: neighbours overlap, so contacts carry a normal force from the start.
        world.scale_radii(1.03).unwrap();
    }
    world
}

fn product(k: &[(usize, usize, f64)], x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    for &(a, b, v) in k {
        y[a] += v * x[b];
    }
    y
}

/// The three rigid motions of the whole body about its centroid: x, y translation and a
/// rotation (scaled to a unit displacement at the rms radius).
fn rigid_modes(world: &World) -> [Vec<f64>; 3] {
    let pos = world.particles().pos();
    let c = pos.iter().copied().sum::<DVec2>() / pos.len() as f64;
    let l = (pos.iter().map(|x| (*x - c).length_squared()).sum::<f64>() / pos.len() as f64).sqrt();
    let mut modes = [vec![0.0; 3 * pos.len()], vec![0.0; 3 * pos.len()], vec![0.0; 3 * pos.len()]];
    for (k, x) in pos.iter().enumerate() {
        modes[0][3 * k] = 1.0;
        modes[1][3 * k + 1] = 1.0;
        let d = (*x - c) / l;
        modes[2][3 * k] = -d.y;
        modes[2][3 * k + 1] = d.x;
        modes[2][3 * k + 2] = 1.0 / l;
    }
    modes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn stiffness_is_symmetric_psd_and_annihilates_rigid_motions(seed in 0u64..1000, overlap in any::<bool>()) {
        let world = lattice(seed, overlap);
        let run = StaticRun::new(&world, TANGENT, &[]).unwrap();
        let k = run.tangent_matrix();
        let n = 3 * world.particles().len();
        let largest = k.iter().map(|e| e.2.abs()).fold(0.0, f64::max);
        let mut dense = vec![0.0; n * n];
        for &(a, b, v) in &k {
            dense[a * n + b] = v;
        }
        for a in 0..n {
            for b in 0..a {
                prop_assert!((dense[a * n + b] - dense[b * n + a]).abs() <= 1e-14 * largest, "K[{a}][{b}]");
            }
        }
        for mode in rigid_modes(&world) {
            let y = product(&k, &mode);
            let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
            prop_assert!(norm <= 1e-12 * largest, "|K r| = {norm:e} of |K| {largest:e}");
        }
        let mut rng = Pcg64::seed_from_u64(seed);
        for _ in 0..20 {
            let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let q: f64 = product(&k, &x).iter().zip(&x).map(|(a, b)| a * b).sum();
            prop_assert!(q >= -1e-12 * largest * n as f64, "x^T K x = {q:e}");
        }
    }

    #[test]
    fn the_solve_obeys_bettis_reciprocity(seed in 0u64..1000) {
        let world = lattice(seed, true);
        let p = world.particles();
        let ymin = p.pos().iter().map(|x| x.y).fold(f64::INFINITY, f64::min);
        let clamped: Vec<_> = (0..p.len()).filter(|&k| p.pos()[k].y < ymin + 0.3 * p.radius()[k]).map(|k| (k, Fixity::ALL)).collect();
        let mut rng = Pcg64::seed_from_u64(seed + 7);
        let mut pick = || {
            let k = rng.random_range(0..p.len());
            // Loads of the size of the contact forces (kN per metre of thickness).
            let f = DVec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * 1e4;
            vec![PointLoad { particle: k, force: f, moment: rng.random_range(-1.0..1.0) * 1e4 * p.radius()[k] }]
        };
        let (a, b) = (pick(), pick());
        // Displacements of the loads alone: the pre-stressed state's response is removed.
        let response = |loads: Vec<PointLoad>| {
            let none = solve_ramped(&world, &Load::default(), 1, TANGENT, &clamped).unwrap();
            let run = solve_ramped(&world, &Load { point_loads: loads, ..Load::default() }, 1, TANGENT, &clamped).unwrap();
            move |k: usize| (run.displacement(k) - none.displacement(k), run.rotation(k) - none.rotation(k))
        };
        let (ua, ub) = (response(a.clone()), response(b.clone()));
        let work = |loads: &[PointLoad], u: &dyn Fn(usize) -> (DVec2, f64)| {
            loads.iter().map(|l| { let (d, r) = u(l.particle); l.force.dot(d) + l.moment * r }).sum::<f64>()
        };
        let (wab, wba) = (work(&a, &ub), work(&b, &ua));
        prop_assert!((wab - wba).abs() <= 1e-9 * wab.abs().max(wba.abs()), "{wab:e} against {wba:e}");
    }
}

/// The solver's `1/2 u^T K u` (plus the work of the initial forces, `g0 . u`) against the
/// strain energy of dem-core's stepper when every particle is driven through the same small
/// displacement and rotation at constant velocity. The stepper's frames follow the motion,
/// so the two agree to the relative size of the motion (here 1e-5 of a radius).
#[test]
fn quadratic_form_equals_the_stepped_strain_energy() {
    for overlap in [false, true] {
        let mut world = lattice(3, overlap);
        let n = world.particles().len();
        let r = world.particles().mean_radius();
        let mut rng = Pcg64::seed_from_u64(11);
        let u: Vec<f64> = (0..n)
            .flat_map(|_| {
                [
                    rng.random_range(-1.0..1.0) * 1e-5 * r,
                    rng.random_range(-1.0..1.0) * 1e-5 * r,
                    rng.random_range(-1.0..1.0) * 1e-5,
                ]
            })
            .collect();
        let (k, g0) = {
            let run = StaticRun::new(&world, TANGENT, &[]).unwrap();
            let g0: Vec<f64> = (0..n)
                .flat_map(|q| {
                    let (f, m) = run.internal_force(q);
                    [-f.x, -f.y, -m]
                })
                .collect();
            (run.tangent_matrix(), g0)
        };
        let quadratic: f64 = 0.5 * product(&k, &u).iter().zip(&u).map(|(a, b)| a * b).sum::<f64>();
        let linear: f64 = g0.iter().zip(&u).map(|(a, b)| a * b).sum();
        let steps = 200;
        let mut stepper = Stepper::new();
        // Every particle fixed at rest for one step (which sets the time step), then driven.
        for q in 0..n {
            world.set_fixity(q, Fixity::ALL).unwrap();
        }
        let x0 = world.particles().pos().to_vec();
        stepper.step(&mut world).unwrap();
        assert_eq!(world.particles().pos(), &x0[..], "held at rest");
        let dt = world.clock().dt;
        let duration = steps as f64 * dt;
        for q in 0..n {
            world.set_velocity(q, DVec2::new(u[3 * q], u[3 * q + 1]) / duration).unwrap();
            world.set_omega(q, u[3 * q + 2] / duration).unwrap();
        }
        let start = world.energies();
        stepper.run(&mut world, steps).unwrap();
        let after = world.energies();
        let stepped = after.bond_strain + after.contact_strain - (start.bond_strain + start.contact_strain);
        let predicted = linear + quadratic;
        assert!(
            (stepped - predicted).abs() < 1e-3 * quadratic.abs().max(linear.abs()),
            "overlap {overlap}: stepped {stepped:e} J, predicted {predicted:e} J (linear {linear:e}, quadratic {quadratic:e})"
        );
        if !overlap {
            assert_eq!(linear, 0.0, "no initial force without overlaps");
            assert!(
                (stepped / quadratic - 1.0).abs() < 1e-4,
                "{stepped:e} against 1/2 u^T K u = {quadratic:e} J"
            );
        }
    }
}

/// After an active-set solve, every contact force obeys its state to within the solver's
/// tolerance of the largest contact normal force: open contacts carry nothing, closed ones
/// no more than that in tension, sticking ones at most `mu Fn` (plus that margin) in shear,
/// sliding ones exactly `mu Fn`. The lattice is sheared far enough that contacts slide.
#[test]
fn contact_forces_obey_their_states_after_the_active_set() {
    use dem_static::ContactState;
    for seed in [1, 2, 3] {
        let world = lattice(seed, true);
        let p = world.particles();
        let r = p.mean_radius();
        let (ymin, ymax) =
            p.pos().iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x.y), hi.max(x.y)));
        let bottom: Vec<usize> = (0..p.len()).filter(|&k| p.pos()[k].y < ymin + 0.3 * r).collect();
        let top: Vec<usize> = (0..p.len()).filter(|&k| p.pos()[k].y > ymax - 0.3 * r).collect();
        let held: Vec<_> = bottom.iter().chain(&top).map(|&k| (k, Fixity::ALL)).collect();
        let options = StaticOptions::default();
        let mut run = StaticRun::new(&world, options, &held).unwrap();
        let load = Load {
            particle_displacement: top
                .iter()
                .map(|&k| ParticleDisplacement {
                    particle: k,
                    displacement: DVec2::new(0.2 * r, -0.02 * r),
                    rotation: 0.0,
                })
                .collect(),
            ..Load::default()
        };
        let report = run.solve(&load).unwrap();
        let forces = run.contact_forces();
        let largest = forces.iter().map(|c| c.normal.abs()).fold(0.0, f64::max);
        let margin = options.tolerance * largest * (1.0 + 1e-9);
        let mu = world.material().contact.friction;
        let mut sliding = 0;
        for c in &forces {
            match c.state {
                ContactState::Open => assert_eq!((c.normal, c.shear), (0.0, 0.0), "{c:?}"),
                ContactState::Stick => {
                    assert!(c.normal >= -margin, "{c:?}");
                    assert!(c.shear.abs() <= mu * c.normal + margin, "{c:?}");
                }
                ContactState::Slip => {
                    sliding += 1;
                    assert!(c.normal >= -margin, "{c:?}");
                    assert!((c.shear.abs() - mu * c.normal.abs()).abs() <= 1e-9 * largest, "{c:?}");
                }
            }
        }
        assert!(sliding > 0 && report.contacts.2 == sliding, "seed {seed}: {report:?}");
    }
}
