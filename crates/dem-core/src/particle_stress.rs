//! Love-Weber stress of each particle, `sigma_p = (1 / V_p) sym(sum_c (x_c - x_p) (x) f_c)`
//! over its ball-ball contacts, intact bonds and wall contacts, with `V_p = pi R^2 t` the
//! disk volume (tension positive, Pa). Summed with the weights `V_p` it equals
//! [`average_stress`](crate::measure::average_stress) times the region volume.

use crate::contact::{ball_ball_stiffness, ball_wall_stiffness};
use crate::kinematics::PairFrame;
use crate::measure::Tensor2;
use crate::world::World;
use glam::DVec2;

fn add(t: &mut Tensor2, arm: DVec2, f: DVec2) {
    t.xx += arm.x * f.x;
    t.yy += arm.y * f.y;
    t.xy += 0.5 * (arm.x * f.y + arm.y * f.x);
}

/// The stress of every particle (Pa, tension positive) from the spring forces of the current
/// state: contact normal force `kn overlap` and stored shear force, bond normal and shear
/// forces, wall contacts. Couples (bond moments) do not enter the symmetric stress.
pub fn particle_stresses(world: &World) -> Vec<Tensor2> {
    let p = world.particles();
    let (pos, rad) = (p.pos(), p.radius());
    let t = world.config().thickness;
    let m = world.material();
    let mut s = vec![Tensor2::default(); p.len()];
    // Force on j at the contact point c; i feels -f at the same point.
    let mut pair = |i: usize, j: usize, frame: &PairFrame, f: DVec2| {
        let c = pos[i] + frame.arm_i * frame.normal;
        add(&mut s[i], c - pos[i], -f);
        add(&mut s[j], c - pos[j], f);
    };
    for c in world.pairs() {
        let (i, j) = (c.i as usize, c.j as usize);
        let f = PairFrame::ball_ball(pos[i], pos[j], rad[i], rad[j]);
        if f.overlap <= 0.0 {
            continue;
        }
        let k = ball_ball_stiffness(&m.contact, rad[i], rad[j], t);
        pair(i, j, &f, k.kn * f.overlap * f.normal + c.shear * f.tangent);
    }
    for b in world.bonds().iter().filter(|b| !b.broken) {
        let (i, j) = (b.i as usize, b.j as usize);
        let f = PairFrame::ball_ball(pos[i], pos[j], rad[i], rad[j]);
        pair(i, j, &f, -b.normal * f.normal + b.shear * f.tangent);
    }
    let kw = ball_wall_stiffness(&m.contact, t);
    for (w, wall) in world.walls().iter().enumerate() {
        for c in world.wall_contacts(w) {
            let q = c.particle as usize;
            let closest = wall.closest_point(pos[q]);
            let f = PairFrame::ball_wall(closest, pos[q], rad[q], wall.unit_normal());
            if f.overlap <= 0.0 {
                continue;
            }
            add(&mut s[q], closest - pos[q], kw.kn * f.overlap * f.normal + c.shear * f.tangent);
        }
    }
    for (k, st) in s.iter_mut().enumerate() {
        let v = std::f64::consts::PI * rad[k] * rad[k] * t;
        *st = Tensor2 { xx: st.xx / v, yy: st.yy / v, xy: st.xy / v };
    }
    s
}
