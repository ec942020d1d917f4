//! The interaction stage's pair loop in four-lane AVX2 arithmetic (x86-64 CPUs with AVX2,
//! undamped contacts). Each lane performs the scalar loop's IEEE operations in the scalar
//! loop's order (no FMA), and its branches become lane selects, so the results are
//! bit-identical to the scalar loop ([`super::scalar`]); `tests/determinism.rs` checks
//! both against each other and against a pinned digest.

use super::{in_chunk, JSlot};
use crate::bond::THIRD;
use crate::bond_record::{Bond, BreakEvent, BreakMode};
use crate::lanes::{lanes, lanes4, xy4};
use crate::pairs::{Pair, NO_BOND};
use glam::DVec2;
use std::arch::x86_64::*;

use super::PairInput;

/// Force state `(normal, shear, moment)` of a pair's bond, read without a branch: a pair
/// without a bond reads the chunk's last bond, and the caller masks such lanes to zero.
/// `bonds` must not be empty.
#[inline]
fn bond_state(bonds: &[Bond], bond_base: u32, c: &Pair) -> (f64, f64, f64) {
    // NO_BOND - bond_base is past the end, so the min picks the last bond.
    let b = &bonds[(c.bond.wrapping_sub(bond_base) as usize).min(bonds.len() - 1)];
    (b.normal, b.shear, b.moment)
}

/// The pairs of a group of one to four, as four lanes: lanes past the end repeat the last
/// pair (they are computed and never stored).
#[inline]
fn four(cs: &[Pair]) -> [&Pair; 4] {
    if let [a, b, c, d] = cs {
        return [a, b, c, d];
    }
    let last = cs.len() - 1;
    [&cs[0], &cs[1.min(last)], &cs[2.min(last)], &cs[3.min(last)]]
}

/// The pairs of one particle chunk (particles `base..`, whose forces and moments are `force`
/// and `moment`, already holding `m g` and 0), as the scalar loop ([`super::scalar::chunk_pairs`])
/// does them: `i` side added to the particle, `j` side too if `j` lies in the chunk, else
/// into the next slot of `out`; bonds updated, breaks pushed to `events` in pair order.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn chunk_pairs(
    inp: &PairInput,
    base: usize,
    bond_base: u32,
    bonds: &mut [Bond],
    pairs: &mut [Pair],
    out: &mut [JSlot],
    force: &mut [DVec2],
    moment: &mut [f64],
    events: &mut Vec<BreakEvent>,
) {
    // One length for all particle arrays, so that one bounds check of an index covers them.
    let np = inp.pos.len();
    let (pos, vel, omega, radius) = (inp.pos, &inp.vel[..np], &inp.omega[..np], &inp.radius[..np]);
    let mut next_slot = 0;
    let cp = inp.contact;
    let bp = inp.law.params;
    let splat = _mm256_set1_pd;
    let zero = _mm256_setzero_pd();
    let sign = splat(-0.0);
    let (half, one) = (splat(0.5), splat(1.0));
    let dt = splat(inp.dt);
    // Contact stiffness factor `2 t` (`ball_ball_stiffness_with`), shear ratio, friction;
    // dashpots are zero on this path (the caller checks).
    let two_t = splat(2.0 * inp.thickness);
    let c_emod = splat(cp.emod);
    let c_inv_kratio = splat(1.0 / cp.kratio);
    let mu = splat(cp.friction);
    let (b_mult, b_emod, b_inv_kratio) =
        (splat(bp.radius_multiplier), splat(bp.emod), splat(inp.law.inv_kratio));
    let (two, t, third) = (splat(2.0), splat(inp.thickness), splat(THIRD));
    let (three_mf, sigma_t, coh, tan_phi) = (
        splat(3.0 * bp.moment_factor),
        splat(bp.tensile_strength),
        splat(bp.cohesion),
        splat(inp.law.tan_phi),
    );
    let n = pairs.len();
    // One group of four pairs at a time, geometry and laws together: an earlier version
    // computed the geometry of four groups ahead of their laws (so that square roots and
    // divisions would overlap) and was 14 % slower, its lookahead held in memory.
    for g in (0..n).step_by(4) {
        let active = (n - g).min(4);
        let c = four(&pairs[g..g + active]);
        let bonded = [c[0].bond != NO_BOND, c[1].bond != NO_BOND, c[2].bond != NO_BOND, c[3].bond != NO_BOND];
        let (i, j) = (
            [c[0].i as usize, c[1].i as usize, c[2].i as usize, c[3].i as usize],
            [c[0].j as usize, c[1].j as usize, c[2].j as usize, c[3].j as usize],
        );
        let (xi, yi) = xy4(pos[i[0]], pos[i[1]], pos[i[2]], pos[i[3]]);
        let (xj, yj) = xy4(pos[j[0]], pos[j[1]], pos[j[2]], pos[j[3]]);
        let (dx, dy) = (_mm256_sub_pd(xj, xi), _mm256_sub_pd(yj, yi));
        let ri = lanes4!(|k| radius[i[k]]);
        let rj = lanes4!(|k| radius[j[k]]);
        let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
        let d = _mm256_sqrt_pd(d2);
        let inv_d = _mm256_div_pd(one, d);
        let inv_sum = _mm256_div_pd(one, _mm256_add_pd(ri, rj));
        let (vxi, vyi) = xy4(vel[i[0]], vel[i[1]], vel[i[2]], vel[i[3]]);
        let (vxj, vyj) = xy4(vel[j[0]], vel[j[1]], vel[j[2]], vel[j[3]]);
        let wi = lanes4!(|k| omega[i[k]]);
        let wj = lanes4!(|k| omega[j[k]]);
        let shear_old = lanes4!(|k| c[k].shear);
        let bonded_mask = lanes4!(|k| if bonded[k] { f64::from_bits(u64::MAX) } else { 0.0 });
        // Zeros for the lanes without a bond, as the scalar loop has them.
        let (bn0, bs0, bm0) = if bonds.is_empty() {
            (zero, zero, zero)
        } else {
            let state = [
                bond_state(bonds, bond_base, c[0]),
                bond_state(bonds, bond_base, c[1]),
                bond_state(bonds, bond_base, c[2]),
                bond_state(bonds, bond_base, c[3]),
            ];
            (
                _mm256_and_pd(lanes4!(|k| state[k].0), bonded_mask),
                _mm256_and_pd(lanes4!(|k| state[k].1), bonded_mask),
                _mm256_and_pd(lanes4!(|k| state[k].2), bonded_mask),
            )
        };

        // PairFrame::ball_ball.
        let apart = _mm256_cmp_pd::<_CMP_GT_OQ>(d, zero);
        let nx = _mm256_blendv_pd(one, _mm256_mul_pd(dx, inv_d), apart);
        let ny = _mm256_blendv_pd(zero, _mm256_mul_pd(dy, inv_d), apart);
        let (tx, ty) = (_mm256_xor_pd(ny, sign), nx);
        let reach = _mm256_add_pd(ri, rj);
        let overlap = _mm256_sub_pd(reach, d);
        let arm_i = _mm256_mul_pd(half, _mm256_sub_pd(_mm256_add_pd(d, ri), rj));
        let arm_j = _mm256_sub_pd(d, arm_i);
        let r_small = _mm256_min_pd(ri, rj);
        // PairFrame::relative_velocity.
        let spin = _mm256_add_pd(_mm256_mul_pd(wi, arm_i), _mm256_mul_pd(wj, arm_j));
        let vrx = _mm256_sub_pd(_mm256_sub_pd(vxj, vxi), _mm256_mul_pd(spin, tx));
        let vry = _mm256_sub_pd(_mm256_sub_pd(vyj, vyi), _mm256_mul_pd(spin, ty));
        let vn = _mm256_add_pd(_mm256_mul_pd(vrx, nx), _mm256_mul_pd(vry, ny));
        let vs = _mm256_add_pd(_mm256_mul_pd(vrx, tx), _mm256_mul_pd(vry, ty));

        // contact::linear_contact with ball_ball_stiffness_with, no dashpots.
        let kn = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(two_t, r_small), c_emod), inv_sum);
        let ks = _mm256_mul_pd(kn, c_inv_kratio);
        let normal = _mm256_mul_pd(kn, overlap);
        let trial = _mm256_sub_pd(shear_old, _mm256_mul_pd(_mm256_mul_pd(ks, vs), dt));
        let cap = _mm256_mul_pd(mu, normal);
        let sliding = _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_andnot_pd(sign, trial), cap);
        let capped = _mm256_or_pd(_mm256_andnot_pd(sign, cap), _mm256_and_pd(sign, trial));
        let shear = _mm256_blendv_pd(trial, capped, sliding);
        let total_normal = _mm256_max_pd(_mm256_sub_pd(normal, _mm256_mul_pd(zero, vn)), zero);
        let total_shear = _mm256_blendv_pd(_mm256_sub_pd(shear, _mm256_mul_pd(zero, vs)), shear, sliding);
        let touching = _mm256_cmp_pd::<_CMP_GT_OQ>(overlap, zero);
        let c_fx = _mm256_add_pd(_mm256_mul_pd(total_normal, nx), _mm256_mul_pd(total_shear, tx));
        let c_fy = _mm256_add_pd(_mm256_mul_pd(total_normal, ny), _mm256_mul_pd(total_shear, ty));
        let c_mi = _mm256_sub_pd(_mm256_mul_pd(_mm256_xor_pd(arm_i, sign), total_shear), zero);
        let c_mj = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(arm_j, sign), total_shear), zero);
        let pair_shear = _mm256_blendv_pd(zero, shear, touching);
        let mut fx = _mm256_blendv_pd(zero, c_fx, touching);
        let mut fy = _mm256_blendv_pd(zero, c_fy, touching);
        let mut mi = _mm256_blendv_pd(zero, c_mi, touching);
        let mut mj = _mm256_blendv_pd(zero, c_mj, touching);

        // BondLaw::section and bond::update_bond.
        let rad = _mm256_mul_pd(b_mult, r_small);
        let bkn = _mm256_mul_pd(b_emod, inv_sum);
        let area = _mm256_mul_pd(_mm256_mul_pd(two, rad), t);
        let inertia = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(area, rad), rad), third);
        let bks = _mm256_mul_pd(bkn, b_inv_kratio);
        let bn = _mm256_add_pd(bn0, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(bkn, area), vn), dt));
        let bs = _mm256_sub_pd(bs0, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(bks, area), vs), dt));
        let rel_w = _mm256_sub_pd(wj, wi);
        let bm = _mm256_sub_pd(bm0, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(bkn, inertia), rel_w), dt));
        let tensile = _mm256_cmp_pd::<_CMP_GE_OQ>(
            _mm256_add_pd(_mm256_mul_pd(bn, rad), _mm256_mul_pd(three_mf, _mm256_andnot_pd(sign, bm))),
            _mm256_mul_pd(_mm256_mul_pd(sigma_t, area), rad),
        );
        let sheared = _mm256_cmp_pd::<_CMP_GE_OQ>(
            _mm256_andnot_pd(sign, bs),
            _mm256_sub_pd(_mm256_mul_pd(coh, area), _mm256_mul_pd(bn, tan_phi)),
        );
        let broke = _mm256_and_pd(_mm256_or_pd(tensile, sheared), bonded_mask);
        let neg_bn = _mm256_xor_pd(bn, sign);
        let b_fx =
            _mm256_blendv_pd(_mm256_add_pd(_mm256_mul_pd(neg_bn, nx), _mm256_mul_pd(bs, tx)), zero, broke);
        let b_fy =
            _mm256_blendv_pd(_mm256_add_pd(_mm256_mul_pd(neg_bn, ny), _mm256_mul_pd(bs, ty)), zero, broke);
        let b_mi =
            _mm256_blendv_pd(_mm256_sub_pd(_mm256_mul_pd(_mm256_xor_pd(arm_i, sign), bs), bm), zero, broke);
        let b_mj =
            _mm256_blendv_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(arm_j, sign), bs), bm), zero, broke);
        fx = _mm256_blendv_pd(fx, _mm256_add_pd(fx, b_fx), bonded_mask);
        fy = _mm256_blendv_pd(fy, _mm256_add_pd(fy, b_fy), bonded_mask);
        mi = _mm256_blendv_pd(mi, _mm256_add_pd(mi, b_mi), bonded_mask);
        mj = _mm256_blendv_pd(mj, _mm256_add_pd(mj, b_mj), bonded_mask);

        // Back to the pairs, in pair order.
        let (pair_shear, fx, fy, mi, mj) = (lanes(pair_shear), lanes(fx), lanes(fy), lanes(mi), lanes(mj));
        let (bn, bs, bm) = (lanes(bn), lanes(bs), lanes(bm));
        let broke_bits = _mm256_movemask_pd(broke);
        let tensile_bits = _mm256_movemask_pd(tensile);
        let rad_lanes = lanes(rad);
        for (k, c) in pairs[g..g + active].iter_mut().enumerate() {
            // An unbonded pair out of reach (the scalar loop's early exit) needs no branch
            // here: its lanes hold +0 shear, force and moments (not touching, since
            // `sqrt(fl(r^2)) = r`), and adding +0 leaves the particle's sums as they are.
            c.shear = pair_shear[k];
            if bonded[k] {
                let b = &mut bonds[(c.bond - bond_base) as usize];
                b.normal = bn[k];
                b.shear = bs[k];
                b.moment = bm[k];
                if broke_bits & (1 << k) != 0 {
                    b.broken = true;
                    let frame = lane_frame(nx, ny, arm_i, k);
                    let (normal, tangent) = (frame.0, DVec2::new(-frame.0.y, frame.0.x));
                    let mode =
                        if tensile_bits & (1 << k) != 0 { BreakMode::Tensile } else { BreakMode::Shear };
                    let midpoint = pos[i[k]] + frame.1 * normal;
                    events.push(BreakEvent::new(c.bond, b, midpoint, tangent, rad_lanes[k], mode));
                    c.bond = NO_BOND;
                }
            }
            let li = i[k] - base;
            let fj = DVec2::new(fx[k], fy[k]);
            force[li] -= fj;
            moment[li] += mi[k];
            if in_chunk(j[k], base, force.len()) {
                force[j[k] - base] += fj;
                moment[j[k] - base] += mj[k];
            } else {
                out[next_slot] = JSlot { force: fj, moment: mj[k] };
                next_slot += 1;
            }
        }
    }
}

/// Normal and `arm_i` of lane `k` (for a break event).
#[inline]
#[target_feature(enable = "avx2")]
fn lane_frame(nx: __m256d, ny: __m256d, arm_i: __m256d, k: usize) -> (DVec2, f64) {
    (DVec2::new(lanes(nx)[k], lanes(ny)[k]), lanes(arm_i)[k])
}
