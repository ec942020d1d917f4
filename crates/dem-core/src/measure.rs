//! Specimen measures computed from a world's current state: Love-Weber average stress of a
//! region, contact-normal fabric and its anisotropy, coordination number, floaters, and the
//! unbalanced-force ratio. Tension is positive; a stress is a slab force divided by the area
//! it acts on, `length * t` (Pa).

use crate::contact::ball_wall_stiffness;
use crate::kinematics::PairFrame;
use crate::rect::Rect;
use crate::world::World;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A symmetric 2x2 tensor `[[xx, xy], [xy, yy]]`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Tensor2 {
    /// xx component.
    pub xx: f64,
    /// yy component.
    pub yy: f64,
    /// Symmetric part of the xy component.
    pub xy: f64,
}

impl Tensor2 {
    /// Mean of the diagonal, `trace / 2`.
    pub fn mean(&self) -> f64 {
        0.5 * (self.xx + self.yy)
    }
    /// Eigenvalues, largest first.
    pub fn eigenvalues(&self) -> (f64, f64) {
        let m = self.mean();
        let r = (0.25 * (self.xx - self.yy).powi(2) + self.xy * self.xy).sqrt();
        (m + r, m - r)
    }
}

/// Love-Weber average stress (Pa) over the interactions whose contact point lies in
/// `region`, divided by the region's area and the thickness:
/// `sigma_ij = -(1 / (A t)) sum_c f_i l_j` with `f` the force on `j` and `l = x_j - x_i`
/// (so compression is negative). Counts ball-ball contacts, intact bonds and ball-wall
/// contacts (branch vector from the contact point to the particle centre).
pub fn average_stress(world: &World, region: &Rect) -> Tensor2 {
    let p = world.particles();
    let t = world.config().thickness;
    let m = world.material();
    let mut acc = Tensor2::default();
    let mut add = |f: DVec2, l: DVec2| {
        acc.xx -= f.x * l.x;
        acc.yy -= f.y * l.y;
        acc.xy -= 0.5 * (f.x * l.y + f.y * l.x);
    };
    for c in world.pairs() {
        let (i, j) = (c.i as usize, c.j as usize);
        let f = PairFrame::ball_ball(p.pos()[i], p.pos()[j], p.radius()[i], p.radius()[j]);
        if f.overlap <= 0.0 || !region.contains(p.pos()[i] + f.arm_i * f.normal) {
            continue;
        }
        let k = crate::contact::ball_ball_stiffness(&m.contact, p.radius()[i], p.radius()[j], t);
        let force = k.kn * f.overlap * f.normal + c.shear * f.tangent;
        add(force, p.pos()[j] - p.pos()[i]);
    }
    for b in world.bonds().iter().filter(|b| !b.broken) {
        let (i, j) = (b.i as usize, b.j as usize);
        let f = PairFrame::ball_ball(p.pos()[i], p.pos()[j], p.radius()[i], p.radius()[j]);
        if !region.contains(p.pos()[i] + f.arm_i * f.normal) {
            continue;
        }
        let force = -b.normal * f.normal + b.shear * f.tangent;
        add(force, p.pos()[j] - p.pos()[i]);
    }
    let kw = ball_wall_stiffness(&m.contact, t);
    for (w, wall) in world.walls().iter().enumerate() {
        for c in world.wall_contacts(w) {
            let q = c.particle as usize;
            let closest = wall.closest_point(p.pos()[q]);
            let f = PairFrame::ball_wall(closest, p.pos()[q], p.radius()[q], wall.unit_normal());
            if f.overlap <= 0.0 || !region.contains(closest) {
                continue;
            }
            let force = kw.kn * f.overlap * f.normal + c.shear * f.tangent;
            add(force, p.pos()[q] - closest);
        }
    }
    let scale = 1.0 / (region.area() * t);
    Tensor2 { xx: acc.xx * scale, yy: acc.yy * scale, xy: acc.xy * scale }
}

/// Fabric of the ball-ball contact network and intact bonds: `Phi = <n (x) n>`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Fabric {
    /// The fabric tensor (trace 1 when not empty).
    pub tensor: Tensor2,
    /// Anisotropy `lambda_max - lambda_min` (0 for isotropic).
    pub anisotropy: f64,
    /// Number of normals averaged.
    pub count: usize,
}

/// Contact-normal fabric of the overlapping ball-ball contacts (with `include_bonds`, the
/// intact bonds' normals count too, once per bonded pair).
pub fn fabric(world: &World, include_bonds: bool) -> Fabric {
    let p = world.particles();
    let mut t = Tensor2::default();
    let mut count = 0usize;
    for c in world.pairs() {
        let (i, j) = (c.i as usize, c.j as usize);
        let f = PairFrame::ball_ball(p.pos()[i], p.pos()[j], p.radius()[i], p.radius()[j]);
        let bonded = include_bonds && c.bond != crate::pairs::NO_BOND;
        if f.overlap > 0.0 || bonded {
            t.xx += f.normal.x * f.normal.x;
            t.yy += f.normal.y * f.normal.y;
            t.xy += f.normal.x * f.normal.y;
            count += 1;
        }
    }
    if count > 0 {
        let s = 1.0 / count as f64;
        t = Tensor2 { xx: t.xx * s, yy: t.yy * s, xy: t.xy * s };
    }
    let (a, b) = t.eigenvalues();
    Fabric { tensor: t, anisotropy: if count > 0 { a - b } else { 0.0 }, count }
}

/// Number of overlapping ball-ball contacts of each particle (walls not counted).
pub fn contacts_per_particle(world: &World) -> Vec<u32> {
    let p = world.particles();
    let mut n = vec![0u32; p.len()];
    for c in world.pairs() {
        let (i, j) = (c.i as usize, c.j as usize);
        if p.pos()[i].distance(p.pos()[j]) < p.radius()[i] + p.radius()[j] {
            n[i] += 1;
            n[j] += 1;
        }
    }
    n
}

/// Number of intact bonds of each particle.
pub fn bonds_per_particle(world: &World) -> Vec<u32> {
    let mut n = vec![0u32; world.particles().len()];
    for b in world.bonds().iter().filter(|b| !b.broken) {
        n[b.i as usize] += 1;
        n[b.j as usize] += 1;
    }
    n
}

/// Unbalanced-force ratio: mean particle resultant force over mean ball-ball contact force
/// (normal spring force), from the last step's forces. 0 if there are no contacts.
pub fn unbalanced_force_ratio(world: &World) -> f64 {
    let p = world.particles();
    if p.is_empty() {
        return 0.0;
    }
    let mean_resultant = p.force().iter().map(|f| f.length()).sum::<f64>() / p.len() as f64;
    let t = world.config().thickness;
    let (mut sum, mut n) = (0.0, 0usize);
    for c in world.pairs() {
        let (i, j) = (c.i as usize, c.j as usize);
        let overlap = p.radius()[i] + p.radius()[j] - p.pos()[i].distance(p.pos()[j]);
        if overlap > 0.0 {
            let k = crate::contact::ball_ball_stiffness(
                &world.material().contact,
                p.radius()[i],
                p.radius()[j],
                t,
            );
            sum += k.kn * overlap;
            n += 1;
        }
    }
    for b in world.bonds().iter().filter(|b| !b.broken) {
        sum += b.normal.abs();
        n += 1;
    }
    if n == 0 || sum == 0.0 {
        0.0
    } else {
        mean_resultant / (sum / n as f64)
    }
}
