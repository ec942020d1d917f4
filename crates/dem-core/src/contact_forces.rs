//! The force carried by every touching ball-ball contact of the current state (normal
//! `kn overlap` and the stored linear shear force, PFC's linear contact model), for force
//! chains and contact-force statistics. Bond forces are the bonds' own fields.

use crate::contact::ball_ball_stiffness;
use crate::kinematics::{perp, PairFrame};
use crate::world::World;
use glam::DVec2;

/// The force of one touching ball-ball contact (N; force on `j`, `i` feels the opposite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForceSample {
    /// Lower particle index.
    pub i: usize,
    /// Higher particle index.
    pub j: usize,
    /// Contact point (m): on the line of centres, at `i`'s overlap-corrected radius.
    pub point: DVec2,
    /// Unit normal from `i` to `j`.
    pub normal: DVec2,
    /// Normal force (N, compression positive: `kn * overlap`).
    pub normal_force: f64,
    /// Shear force along the tangent (N, the contact's stored linear shear force on `j`).
    pub shear_force: f64,
}

impl ContactForceSample {
    /// The force on `j` as a vector (N): `normal_force * normal + shear_force * tangent`
    /// (a compressive contact pushes `j` away from `i`), with the tangent
    /// [`PairFrame`]'s, the normal turned by +90 degrees.
    pub fn force_on_j(&self) -> DVec2 {
        self.normal_force * self.normal + self.shear_force * perp(self.normal)
    }
}

/// The forces of the ball-ball contacts that overlap in the current state, in the world's
/// pair order (pairs in the neighbour list but apart carry no force and are left out).
/// Bonded pairs appear when their disks overlap: the contact acts beside the bond.
pub fn contact_forces(world: &World) -> Vec<ContactForceSample> {
    let p = world.particles();
    let (pos, rad) = (p.pos(), p.radius());
    let t = world.config().thickness;
    let m = world.material();
    world
        .pairs()
        .iter()
        .filter_map(|c| {
            let (i, j) = (c.i as usize, c.j as usize);
            let f = PairFrame::ball_ball(pos[i], pos[j], rad[i], rad[j]);
            (f.overlap > 0.0).then(|| {
                let k = ball_ball_stiffness(&m.contact, rad[i], rad[j], t);
                ContactForceSample {
                    i,
                    j,
                    point: pos[i] + f.arm_i * f.normal,
                    normal: f.normal,
                    normal_force: k.kn * f.overlap,
                    shear_force: c.shear,
                }
            })
        })
        .collect()
}
