//! The scalar pair loop of one particle chunk: frames of a block of pairs first (their
//! square roots and divisions overlap), then the laws pair by pair in pair order.

use super::{in_chunk, JSlot, PairInput, BLOCK, FRAME_ZERO};
use crate::bond::update_bond;
use crate::bond_record::{Bond, BreakEvent};
use crate::contact::{ball_ball_stiffness_with, linear_contact, ContactInput};
use crate::kinematics::PairFrame;
use crate::pairs::{Pair, NO_BOND};

/// The pairs of one particle chunk (particles `base..`, whose forces and moments are `force`
/// and `moment`, already holding `m g` and 0): the `i` side added to the particle, the `j`
/// side too if `j` lies in the chunk, else into the next slot of `out`; bonds updated, breaks
/// pushed to `events` in pair order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn chunk_pairs(
    inp: &PairInput,
    base: usize,
    bond_base: u32,
    bonds: &mut [Bond],
    pairs: &mut [Pair],
    out: &mut [JSlot],
    force: &mut [glam::DVec2],
    moment: &mut [f64],
    events: &mut Vec<BreakEvent>,
) {
    let PairInput { pos, vel, omega, radius, mass, contact: cp, law, thickness: t, dt } = *inp;
    let inv_kratio = 1.0 / cp.kratio;
    let damped = cp.damp_normal != 0.0 || cp.damp_shear != 0.0;
    let mut frames = [FRAME_ZERO; BLOCK];
    let mut inv_sums = [0.0; BLOCK];
    let mut next_slot = 0;
    for pairs in pairs.chunks_mut(BLOCK) {
        // First the frames of a block of pairs: they do not depend on each other, so
        // their square roots and divisions overlap instead of forming one chain per pair.
        for (k, c) in pairs.iter().enumerate() {
            let (i, j) = (c.i as usize, c.j as usize);
            let (ri, rj) = (radius[i], radius[j]);
            frames[k] = PairFrame::ball_ball(pos[i], pos[j], ri, rj);
            inv_sums[k] = 1.0 / (ri + rj);
        }
        for (k, c) in pairs.iter_mut().enumerate() {
            let (i, j) = (c.i as usize, c.j as usize);
            let (ri, rj) = (radius[i], radius[j]);
            let (xi, xj) = (pos[i], pos[j]);
            let reach = ri + rj;
            let local_j = in_chunk(j, base, force.len());
            if c.bond == NO_BOND && xi.distance_squared(xj) >= reach * reach {
                // No force: the sides would add zeros.
                c.shear = 0.0;
                if !local_j {
                    out[next_slot] = JSlot::default();
                    next_slot += 1;
                }
                continue;
            }
            let frame = frames[k];
            let vrel = frame.relative_velocity(vel[i], vel[j], omega[i], omega[j]);
            let (r_small, inv_sum) = (ri.min(rj), inv_sums[k]);
            let mut pf = crate::kinematics::PairForce::default();
            if frame.overlap > 0.0 {
                let k = ball_ball_stiffness_with(cp.emod, inv_kratio, r_small, inv_sum, t);
                let (dn, ds) = if damped { dashpots(&cp, k.kn, k.ks, mass[i], mass[j]) } else { (0.0, 0.0) };
                let inp = ContactInput {
                    stiffness: k,
                    friction: cp.friction,
                    relative_velocity: vrel,
                    dt,
                    dashpot_normal: dn,
                    dashpot_shear: ds,
                };
                let out = linear_contact(&frame, c.shear, &inp);
                c.shear = out.shear;
                pf = out.force;
            } else {
                c.shear = 0.0;
            }
            if c.bond != NO_BOND {
                let b = &mut bonds[(c.bond - bond_base) as usize];
                let s = law.section(r_small, inv_sum, t);
                let state = (b.normal, b.shear, b.moment);
                let u = update_bond(&law, &s, &frame, state, vrel, omega[j] - omega[i], dt);
                b.normal = u.normal;
                b.shear = u.shear;
                b.moment = u.moment;
                pf.force_j += u.force.force_j;
                pf.moment_i += u.force.moment_i;
                pf.moment_j += u.force.moment_j;
                if let Some(mode) = u.broke {
                    b.broken = true;
                    let midpoint = xi + frame.arm_i * frame.normal;
                    events.push(BreakEvent::new(c.bond, b, midpoint, frame.tangent, s.radius, mode));
                    c.bond = NO_BOND;
                }
            }
            // Read-modify-write: summing in registers with a branch at each new
            // particle was slower (mispredictions).
            let li = i - base;
            force[li] -= pf.force_j;
            moment[li] += pf.moment_i;
            if local_j {
                force[j - base] += pf.force_j;
                moment[j - base] += pf.moment_j;
            } else {
                out[next_slot] = JSlot { force: pf.force_j, moment: pf.moment_j };
                next_slot += 1;
            }
        }
    }
}

/// Dashpot coefficients `c = 2 beta sqrt(m_eff k)` of a ball-ball contact.
#[inline]
fn dashpots(cp: &crate::params::ContactParams, kn: f64, ks: f64, mi: f64, mj: f64) -> (f64, f64) {
    if cp.damp_normal == 0.0 && cp.damp_shear == 0.0 {
        return (0.0, 0.0);
    }
    let m = mi * mj / (mi + mj);
    (2.0 * cp.damp_normal * (m * kn).sqrt(), 2.0 * cp.damp_shear * (m * ks).sqrt())
}
