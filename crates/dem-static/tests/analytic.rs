//! The static solve against closed-form results: the elastic constants of a hexagonal
//! lattice of equal disks, and the tip deflection and rotation of a clamped bonded chain.

use dem_core::bond::BondSection;
use dem_core::contact::ball_ball_stiffness;
use dem_core::{DVec2, DampingParams, Fixity, Material, World, WorldConfig};
use dem_static::{
    solve_ramped, ContactMode, Load, ParticleDisplacement, PointLoad, StaticOptions, StaticRun,
};

fn world_with(material: Material) -> World {
    World::new(material, WorldConfig { damping: DampingParams::NONE, ..WorldConfig::default() }).unwrap()
}

/// Stress (tension positive) at particle `c` from the forces of its links, over the area
/// `area` it stands for: `sigma = -(1 / 2A) sum f_on_k (x) (x_k - x_c)` over the links of `c`
/// with their other particle `k` (each link is shared by two particles, hence the 1/2).
fn particle_stress(run: &StaticRun, world: &World, c: usize, area: f64) -> [[f64; 2]; 2] {
    let pos = world.particles().pos();
    let mut s = [[0.0; 2]; 2];
    let mut add = |i: usize, j: usize, force_on_j: DVec2| {
        // Force on the other particle k and the branch vector from c to k.
        let (k, f) = if i == c {
            (j, force_on_j)
        } else if j == c {
            (i, -force_on_j)
        } else {
            return;
        };
        let d = pos[k] - pos[c];
        let (f, d) = ([f.x, f.y], [d.x, d.y]);
        for a in 0..2 {
            for b in 0..2 {
                s[a][b] -= f[a] * d[b] / (2.0 * area);
            }
        }
    };
    for b in run.bond_forces() {
        let bond = world.bonds()[b.bond];
        let (i, j) = (bond.i as usize, bond.j as usize);
        let n = (pos[j] - pos[i]).normalize();
        let t = DVec2::new(-n.y, n.x);
        add(i, j, -b.normal * n + b.shear * t);
    }
    for f in run.contact_forces() {
        let Some(i) = f.i else { continue };
        let n = (pos[f.j] - pos[i]).normalize();
        let t = DVec2::new(-n.y, n.x);
        add(i, f.j, f.normal * n + f.shear * t);
    }
    s
}

/// A hexagonal lattice of equal touching disks with every neighbour bonded, its outer two
/// rings held at an affine displacement `u = eps x`. The interior then deforms affinely
/// with no rotation (the lattice is centrosymmetric and the six shear moments cancel), and
/// the stress of a central particle gives `C11` and `C12`. For springs `kn`, `ks` per pair
/// (bond plus contact, per unit thickness) and spacing `d`, the strain energy per particle
/// area `A = sqrt(3)/2 d^2` of its three pairs at 0, 60 and 120 degrees,
/// `W = (d^2 / 2A) sum [kn (n.eps.n)^2 + ks (t.eps.n)^2]`, gives
/// `C11 = sqrt(3) (3 kn + ks) / 4` and `C12 = sqrt(3) (kn - ks) / 4`, hence
/// `E = (C11^2 - C12^2) / C11 = 2 sqrt(3) kn (kn + ks) / (3 kn + ks)` and
/// `nu = C12 / C11 = (kn - ks) / (3 kn + ks)`.
#[test]
fn hexagonal_lattice_moduli_match_the_closed_form() {
    let mut material = Material::table2();
    let r = 5e-6;
    let d = 2.0 * r;
    material.bond_gap = 0.01 * d;
    let mut world = world_with(material);
    let (nx, ny) = (21usize, 21usize);
    let h = d * 3f64.sqrt() / 2.0;
    for row in 0..ny {
        for col in 0..nx {
            let x = col as f64 * d + if row % 2 == 1 { 0.5 * d } else { 0.0 };
            world.add_particle(DVec2::new(x, row as f64 * h), r).unwrap();
        }
    }
    let bonds = world.install_bonds();
    assert!(bonds > 3 * (nx - 2) * (ny - 2), "every neighbour bonded: {bonds}");
    let t = world.config().thickness;
    let section = BondSection::new(&material.bond, r, r, t);
    let contact = ball_ball_stiffness(&material.contact, r, r, t);
    let kn = (section.kn * section.area + contact.kn) / t;
    let ks = (section.ks * section.area + contact.ks) / t;
    let e_exact = 2.0 * 3f64.sqrt() * kn * (kn + ks) / (3.0 * kn + ks);
    let nu_exact = (kn - ks) / (3.0 * kn + ks);

    let pos = world.particles().pos().to_vec();
    let (xmax, ymax) = ((nx - 1) as f64 * d + 0.5 * d, (ny - 1) as f64 * h);
    let ring = |x: DVec2| x.x < 1.6 * d || x.x > xmax - 1.6 * d || x.y < 1.6 * h || x.y > ymax - 1.6 * h;
    let held: Vec<(usize, Fixity)> =
        (0..pos.len()).filter(|&k| ring(pos[k])).map(|k| (k, Fixity::ALL)).collect();
    let centre = (0..pos.len())
        .min_by(|&a, &b| {
            let c = DVec2::new(0.5 * xmax, 0.5 * ymax);
            pos[a].distance(c).total_cmp(&pos[b].distance(c))
        })
        .unwrap();
    let options = StaticOptions { contacts: ContactMode::InitialTangent, ..StaticOptions::default() };
    let eps = 1e-4;
    // Uniaxial strain along x: sigma_xx = C11 eps, sigma_yy = C12 eps.
    let load = Load {
        particle_displacement: held
            .iter()
            .map(|&(k, _)| ParticleDisplacement {
                particle: k,
                displacement: DVec2::new(eps * pos[k].x, 0.0),
                rotation: 0.0,
            })
            .collect(),
        ..Load::default()
    };
    let run = solve_ramped(&world, &load, 1, options, &held).unwrap();
    for k in 0..pos.len() {
        let expected = DVec2::new(eps * pos[k].x, 0.0);
        let err = (run.displacement(k) - expected).length();
        assert!(err < 1e-9 * eps * d, "affine at {k}: off by {err:e} m of {:e}", expected.length());
        assert!(run.rotation(k).abs() < 1e-9 * eps, "no rotation at {k}: {}", run.rotation(k));
    }
    let area = 3f64.sqrt() / 2.0 * d * d * t;
    let s = particle_stress(&run, &world, centre, area);
    let (c11, c12) = (s[0][0] / eps, s[1][1] / eps);
    assert!(s[0][1].abs() < 1e-9 * s[0][0].abs(), "no shear stress: {s:?}");
    let e = (c11 * c11 - c12 * c12) / c11;
    let nu = c12 / c11;
    assert!((e / e_exact - 1.0).abs() < 1e-6, "E {e:e} against {e_exact:e} Pa");
    assert!((nu - nu_exact).abs() < 1e-6 * nu_exact.abs().max(1e-3), "nu {nu} against {nu_exact}");

    // Pure shear eps_xy: sigma_xy = C66 * 2 eps_xy with C66 = (C11 - C12) / 2 (isotropy).
    let load = Load {
        particle_displacement: held
            .iter()
            .map(|&(k, _)| ParticleDisplacement {
                particle: k,
                displacement: DVec2::new(eps * pos[k].y, eps * pos[k].x),
                rotation: 0.0,
            })
            .collect(),
        ..Load::default()
    };
    let run = solve_ramped(&world, &load, 1, options, &held).unwrap();
    let s = particle_stress(&run, &world, centre, area);
    let c66 = s[0][1] / (2.0 * eps);
    assert!((c66 / (0.5 * (c11 - c12)) - 1.0).abs() < 1e-6, "C66 {c66:e} against (C11 - C12)/2");
}

/// A straight chain of `n` bonded disks (radius `R`, a small gap so that no contact acts),
/// clamped at disk 0, with a transverse tip force `P` on the last disk. Statically
/// determinate: bond `k` (contact point `x_k + d/2`) carries the shear force `P` and the
/// moment `P L_k` with `L_k = x_tip - x_ck`. Castigliano on the complementary energy
/// `U = sum_k P^2 / (2 ks A) + (P L_k + Q)^2 / (2 kn I)` gives the tip deflection
/// `sum_k P / (ks A) + P L_k^2 / (kn I)` and the tip rotation `sum_k P L_k / (kn I)` (Q = 0).
#[test]
fn clamped_chain_tip_deflection_and_rotation_are_exact() {
    let mut material = Material::table2();
    let r = 5e-6;
    let gap = 1e-3 * r;
    material.bond_gap = 0.01 * r;
    let mut world = world_with(material);
    let n = 12;
    let d = 2.0 * r + gap;
    for k in 0..n {
        world.add_particle(DVec2::new(k as f64 * d, 0.0), r).unwrap();
    }
    assert_eq!(world.install_bonds(), n - 1);
    let t = world.config().thickness;
    let s = BondSection::new(&material.bond, r, r, t);
    let p = 1e-3; // N
    let tip = (n - 1) as f64 * d;
    let (mut deflection, mut rotation) = (0.0, 0.0);
    for k in 0..n - 1 {
        let lever = tip - (k as f64 * d + 0.5 * d);
        deflection += p / (s.ks * s.area) + p * lever * lever / (s.kn * s.inertia);
        rotation += p * lever / (s.kn * s.inertia);
    }
    let load = Load {
        point_loads: vec![PointLoad { particle: n - 1, force: DVec2::new(0.0, p), moment: 0.0 }],
        ..Load::default()
    };
    for mode in [ContactMode::InitialTangent, ContactMode::ActiveSet] {
        let options = StaticOptions { contacts: mode, ..StaticOptions::default() };
        let run = solve_ramped(&world, &load, 1, options, &[(0, Fixity::ALL)]).unwrap();
        let (v, th) = (run.displacement(n - 1).y, run.rotation(n - 1));
        assert!((v / deflection - 1.0).abs() < 1e-9, "{mode:?}: deflection {v:e} against {deflection:e} m");
        assert!((th / rotation - 1.0).abs() < 1e-9, "{mode:?}: rotation {th:e} against {rotation:e} rad");
        // The chain passes the load to the clamp: force P and moment P x_tip on disk 0.
        let (f, m) = run.internal_force(0);
        assert!(
            (f.y - p).abs() < 1e-9 * p && (m - p * tip).abs() < 1e-9 * p * tip,
            "on the clamp {f:?}, {m:e}"
        );
    }
}

/// A load step whose matrix equals the previous step's (a bonded chain has no contacts to
/// change) reuses that factorisation, and its solution is bit-identical to a fresh solve.
#[test]
fn an_unchanged_matrix_reuses_its_factorisation_bit_for_bit() {
    let material = Material::table2();
    let r = 5e-6;
    let mut world = world_with(material);
    for k in 0..8 {
        world.add_particle(DVec2::new(k as f64 * (2.0 * r + 1e-3 * r), 0.0), r).unwrap();
    }
    world.install_bonds();
    let load = |p: f64| Load {
        point_loads: vec![PointLoad { particle: 7, force: DVec2::new(0.3 * p, p), moment: 0.0 }],
        ..Load::default()
    };
    let clamp = [(0, Fixity::ALL)];
    let mut stepped = StaticRun::new(&world, StaticOptions::default(), &clamp).unwrap();
    let first = stepped.solve(&load(1e-3)).unwrap();
    let second = stepped.solve(&load(2e-3)).unwrap();
    assert_eq!((first.factorisations, second.factorisations), (1, 0));
    let mut fresh = StaticRun::new(&world, StaticOptions::default(), &clamp).unwrap();
    fresh.solve(&load(2e-3)).unwrap();
    for k in 0..8 {
        assert_eq!(stepped.displacement(k), fresh.displacement(k), "particle {k}");
        assert_eq!(stepped.rotation(k).to_bits(), fresh.rotation(k).to_bits(), "particle {k}");
    }
}
