//! The springs of a world at its current geometry: every intact parallel bond and every
//! ball-ball and ball-wall contact candidate, with the kinematic rows that map the
//! displacements and rotations of its two bodies to the pair's normal, shear and bending
//! deformation (the incremental laws of eqs 4-7 linearised with the frame held fixed).

use dem_core::bond::BondSection;
use dem_core::contact::{ball_ball_stiffness, ball_wall_stiffness};
use dem_core::grid::neighbour_pairs;
use dem_core::kinematics::PairFrame;
use dem_core::{DVec2, World};

/// The first body of a link: a particle or a wall (the second is always a particle).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// Particle index.
    Particle(usize),
    /// Wall index.
    Wall(usize),
}

/// The three deformations of a link, `e = B u`: normal opening `e_n = (u_j - u_i) . n`,
/// shear `e_s = (u_j - u_i) . t - a_i th_i - a_j th_j` and relative rotation
/// `e_r = th_j - th_i`, each as coefficients of the bodies' degrees of freedom
/// `[u_i.x, u_i.y, th_i, u_j.x, u_j.y, th_j]` (a wall has no rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rows {
    /// Coefficients of `e_n`.
    pub normal: [f64; 6],
    /// Coefficients of `e_s`.
    pub shear: [f64; 6],
    /// Coefficients of `e_r`.
    pub rotation: [f64; 6],
}

impl Rows {
    /// The rows of a pair frame (`arm_i = 0` for a wall).
    pub fn of(frame: &PairFrame) -> Rows {
        let (n, t) = (frame.normal, frame.tangent);
        Rows {
            normal: [-n.x, -n.y, 0.0, n.x, n.y, 0.0],
            shear: [-t.x, -t.y, -frame.arm_i, t.x, t.y, -frame.arm_j],
            rotation: [0.0, 0.0, -1.0, 0.0, 0.0, 1.0],
        }
    }
}

/// A parallel bond's springs (eqs 5-7): `kn_bar A`, `ks_bar A`, `kn_bar I`, and its forces
/// in the world as generalized stresses `(Fn, -Fs, -Mb)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondSpring {
    /// Index in the world's bond list.
    pub index: usize,
    /// Normal stiffness `kn_bar A` (N/m).
    pub normal: f64,
    /// Shear stiffness `ks_bar A` (N/m).
    pub shear: f64,
    /// Bending stiffness `kn_bar I` (N m/rad).
    pub bending: f64,
    /// Generalized stresses of the world's bond state: `[Fn, -Fs, -Mb]`.
    pub initial: [f64; 3],
}

/// A linear contact's springs (eq 4) and its state in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSpring {
    /// Normal stiffness `kn` (N/m).
    pub normal: f64,
    /// Shear stiffness `ks` (N/m).
    pub shear: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Overlap at the reference geometry (m): positive in contact, negative for a gap.
    pub overlap: f64,
    /// Contact shear force on `j` along the tangent in the world (N).
    pub initial_shear: f64,
}

/// One pair of bodies that interact: a bond, a contact candidate, or both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The first body.
    pub i: Body,
    /// The second body (a particle).
    pub j: usize,
    /// Kinematic rows at the reference geometry.
    pub rows: Rows,
    /// Contact point at the reference geometry (m).
    pub point: DVec2,
    /// The intact bond, if any.
    pub bond: Option<BondSpring>,
    /// The contact candidate, if any.
    pub contact: Option<ContactSpring>,
}

/// Collects the links of `world`: intact bonds, ball-ball pairs whose surface gap is below
/// `range`, and particles within `range` of a wall's surface. Contact shear forces are
/// taken from the world's interaction lists where they are present.
pub fn links(world: &World, range: f64) -> Vec<Link> {
    let p = world.particles();
    let (pos, radius) = (p.pos(), p.radius());
    let t = world.config().thickness;
    let material = world.material();
    let cp = &material.contact;
    // Ball-ball pairs: candidates by gap, plus every intact bond (a bond may span a larger gap).
    let mut keys: Vec<(u32, u32)> = neighbour_pairs(pos, radius, range);
    keys.extend(world.bonds().iter().filter(|b| !b.broken).map(|b| (b.i, b.j)));
    keys.sort_unstable();
    keys.dedup();
    let pair_of = |i: u32, j: u32| {
        world.pairs().binary_search_by(|q| (q.i(), q.j()).cmp(&(i, j))).ok().map(|k| world.pairs()[k])
    };
    let mut bond_index = std::collections::HashMap::new();
    for (k, b) in world.bonds().iter().enumerate() {
        if !b.broken {
            bond_index.insert((b.i, b.j), k);
        }
    }
    let mut out = Vec::with_capacity(keys.len());
    for (i, j) in keys {
        let (iu, ju) = (i as usize, j as usize);
        let frame = PairFrame::ball_ball(pos[iu], pos[ju], radius[iu], radius[ju]);
        let bond = bond_index.get(&(i, j)).map(|&k| {
            let b = world.bonds()[k];
            let s = BondSection::new(&material.bond, radius[iu], radius[ju], t);
            BondSpring {
                index: k,
                normal: s.kn * s.area,
                shear: s.ks * s.area,
                bending: s.kn * s.inertia,
                initial: [b.normal, -b.shear, -b.moment],
            }
        });
        let contact = (frame.overlap > -range).then(|| {
            let k = ball_ball_stiffness(cp, radius[iu], radius[ju], t);
            let shear = if frame.overlap > 0.0 { pair_of(i, j).map_or(0.0, |q| q.shear()) } else { 0.0 };
            ContactSpring {
                normal: k.kn,
                shear: k.ks,
                friction: cp.friction,
                overlap: frame.overlap,
                initial_shear: shear,
            }
        });
        out.push(Link {
            i: Body::Particle(iu),
            j: ju,
            rows: Rows::of(&frame),
            point: pos[iu] + frame.arm_i * frame.normal,
            bond,
            contact,
        });
    }
    let kw = ball_wall_stiffness(cp, t);
    for (w, wall) in world.walls().iter().enumerate() {
        let friction = wall.friction.unwrap_or(cp.friction);
        let history = world.wall_contacts(w);
        let fallback = wall.unit_normal();
        for q in 0..p.len() {
            let closest = wall.closest_point(pos[q]);
            let frame = PairFrame::ball_wall(closest, pos[q], radius[q], fallback);
            if frame.overlap <= -range {
                continue;
            }
            let shear = match history.binary_search_by(|c| (c.particle as usize).cmp(&q)) {
                Ok(k) if frame.overlap > 0.0 => history[k].shear,
                _ => 0.0,
            };
            out.push(Link {
                i: Body::Wall(w),
                j: q,
                rows: Rows::of(&frame),
                point: closest,
                bond: None,
                contact: Some(ContactSpring {
                    normal: kw.kn,
                    shear: kw.ks,
                    friction,
                    overlap: frame.overlap,
                    initial_shear: shear,
                }),
            });
        }
    }
    out
}
