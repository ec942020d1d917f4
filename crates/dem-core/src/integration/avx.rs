//! The integration stage in four-lane AVX2 arithmetic (x86-64 CPUs with AVX2; damped steps
//! and FIRE steps). Four particles at a time take exactly the scalar loop's IEEE operations in
//! its order (`super::advance`, eqs 1-2 with local and viscous damping), with the branches
//! as lane selects; the sums that run over particles (damping work) stay sequential, so the
//! results are bit-identical to the scalar loop of [`super::integrate`].

use crate::fire::FireMix;
use crate::lanes::{lanes, lanes4, xy4};
use crate::params::DampingParams;
use crate::particles::Fixity;
use glam::DVec2;
use std::arch::x86_64::*;

/// What the integration reads, for one chunk of particles (all slices of one length).
pub(crate) struct IntegrateInput<'a> {
    pub force: &'a [DVec2],
    pub moment: &'a [f64],
    pub mass: &'a [f64],
    pub inertia: &'a [f64],
    pub radius: &'a [f64],
    pub fixity: &'a [Fixity],
    pub dt: f64,
    pub translational: DampingParams,
    pub rotational: DampingParams,
    pub runaway: f64,
    /// FIRE's velocity mixing of this step, if the step is a FIRE step.
    pub fire: Option<FireMix>,
}

/// What the integration writes, for the same chunk.
pub(crate) struct IntegrateState<'a> {
    pub pos: &'a mut [DVec2],
    pub vel: &'a mut [DVec2],
    pub angle: &'a mut [f64],
    pub omega: &'a mut [f64],
}

/// Running results of a chunk: damping work (summed in particle order), the largest squared
/// travel, and the first particle (chunk index) that failed the fault check.
pub(crate) struct IntegrateTally {
    pub damping_work: f64,
    pub max_travel2: f64,
    pub first_fault: Option<usize>,
}

/// `super::advance` in four lanes: the new velocity and the damping force.
#[inline]
#[target_feature(enable = "avx2")]
fn advance4(
    damping: &DampingParams,
    force: __m256d,
    velocity: __m256d,
    inertia: __m256d,
    dt_over_inertia: __m256d,
    fixed: __m256d,
) -> (__m256d, __m256d) {
    let zero = _mm256_setzero_pd();
    let sign = _mm256_set1_pd(-0.0);
    // local_damping: 0 at rest, else (-alpha |F|) signum(v); f64::signum gives NaN for NaN.
    let signum = _mm256_or_pd(_mm256_and_pd(velocity, sign), _mm256_set1_pd(1.0));
    let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(velocity, velocity);
    let signum = _mm256_blendv_pd(signum, _mm256_set1_pd(f64::NAN), nan);
    let local =
        _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(-damping.local), _mm256_andnot_pd(sign, force)), signum);
    let local = _mm256_blendv_pd(local, zero, _mm256_cmp_pd::<_CMP_EQ_OQ>(velocity, zero));
    let fd = _mm256_sub_pd(
        local,
        _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(damping.viscous), inertia), velocity),
    );
    let v = _mm256_add_pd(velocity, _mm256_mul_pd(_mm256_add_pd(force, fd), dt_over_inertia));
    (_mm256_blendv_pd(v, velocity, fixed), _mm256_blendv_pd(fd, zero, fixed))
}

/// Integrates the particles of a chunk in groups of four, as far as whole groups go, and
/// returns how many it did; the caller does the rest with the scalar loop.
#[target_feature(enable = "avx2")]
pub(crate) fn integrate_groups(
    inp: &IntegrateInput,
    st: &mut IntegrateState,
    tally: &mut IntegrateTally,
) -> usize {
    let len = st.pos.len();
    let (force, moment, mass, inertia, radius, fixity) = (
        &inp.force[..len],
        &inp.moment[..len],
        &inp.mass[..len],
        &inp.inertia[..len],
        &inp.radius[..len],
        &inp.fixity[..len],
    );
    let (vel, angle, omega) = (&mut st.vel[..len], &mut st.angle[..len], &mut st.omega[..len]);
    let pos = &mut st.pos[..len];
    let dt = _mm256_set1_pd(inp.dt);
    let half = _mm256_set1_pd(0.5);
    let runaway = _mm256_set1_pd(inp.runaway);
    let flag = |k: usize, f: Fixity| if fixity[k].contains(f) { -0.0 } else { 0.0 };
    let mut max_travel2 = _mm256_setzero_pd();
    let groups = len / 4;
    for g in 0..groups {
        let b = 4 * g;
        let (fx, fy) = xy4(force[b], force[b + 1], force[b + 2], force[b + 3]);
        let m = lanes4!(|k| moment[b + k]);
        let (mut v0x, mut v0y) = xy4(vel[b], vel[b + 1], vel[b + 2], vel[b + 3]);
        let w0 = lanes4!(|k| omega[b + k]);
        let ms = lanes4!(|k| mass[b + k]);
        let is = lanes4!(|k| inertia[b + k]);
        let fixed_x = lanes4!(|k| flag(b + k, Fixity::X));
        let fixed_y = lanes4!(|k| flag(b + k, Fixity::Y));
        let fixed_r = lanes4!(|k| flag(b + k, Fixity::ROTATION));
        if let Some(mix) = inp.fire {
            // v <- keep v + push F, per component not fixed.
            let (keep, push) = (_mm256_set1_pd(mix.keep), _mm256_set1_pd(mix.push));
            let mixed_x = _mm256_add_pd(_mm256_mul_pd(keep, v0x), _mm256_mul_pd(push, fx));
            let mixed_y = _mm256_add_pd(_mm256_mul_pd(keep, v0y), _mm256_mul_pd(push, fy));
            v0x = _mm256_blendv_pd(mixed_x, v0x, fixed_x);
            v0y = _mm256_blendv_pd(mixed_y, v0y, fixed_y);
        }
        let dt_m = _mm256_div_pd(dt, ms);
        let (vx, fdx) = advance4(&inp.translational, fx, v0x, ms, dt_m, fixed_x);
        let (vy, fdy) = advance4(&inp.translational, fy, v0y, ms, dt_m, fixed_y);
        let dt_i = _mm256_div_pd(dt, is);
        let (w, md) = advance4(&inp.rotational, m, w0, is, dt_i, fixed_r);
        let (sx, sy) = (_mm256_mul_pd(vx, dt), _mm256_mul_pd(vy, dt));
        let (px0, py0) = xy4(pos[b], pos[b + 1], pos[b + 2], pos[b + 3]);
        let (px, py) = (_mm256_add_pd(px0, sx), _mm256_add_pd(py0, sy));
        let a = _mm256_add_pd(lanes4!(|k| angle[b + k]), _mm256_mul_pd(w, dt));
        let work = _mm256_mul_pd(
            _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_mul_pd(_mm256_mul_pd(fdx, half), _mm256_add_pd(v0x, vx)),
                    _mm256_mul_pd(_mm256_mul_pd(fdy, half), _mm256_add_pd(v0y, vy)),
                ),
                _mm256_mul_pd(_mm256_mul_pd(md, half), _mm256_add_pd(w0, w)),
            ),
            dt,
        );
        let travel2 = _mm256_add_pd(_mm256_mul_pd(sx, sx), _mm256_mul_pd(sy, sy));
        // f64::max ignores a NaN travel (the fault check reports it): max_pd returns its
        // second operand when the first is NaN.
        max_travel2 = _mm256_max_pd(travel2, max_travel2);
        let mut probe = _mm256_add_pd(_mm256_add_pd(fx, fy), m);
        probe = _mm256_add_pd(_mm256_add_pd(probe, px), py);
        probe = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(probe, vx), vy), w);
        let limit = _mm256_mul_pd(runaway, lanes4!(|k| radius[b + k]));
        // !probe.is_finite(): |probe| is not below infinity (NaN compares false).
        let infinite = _mm256_cmp_pd::<_CMP_NLT_UQ>(
            _mm256_andnot_pd(_mm256_set1_pd(-0.0), probe),
            _mm256_set1_pd(f64::INFINITY),
        );
        let too_far = _mm256_cmp_pd::<_CMP_GT_OQ>(travel2, _mm256_mul_pd(limit, limit));
        let fault_bits = _mm256_movemask_pd(_mm256_or_pd(infinite, too_far));
        let (px, py, vx, vy, a, w, work) =
            (lanes(px), lanes(py), lanes(vx), lanes(vy), lanes(a), lanes(w), lanes(work));
        for k in 0..4 {
            pos[b + k] = DVec2::new(px[k], py[k]);
            vel[b + k] = DVec2::new(vx[k], vy[k]);
            angle[b + k] = a[k];
            omega[b + k] = w[k];
            tally.damping_work -= work[k];
        }
        if tally.first_fault.is_none() && fault_bits != 0 {
            tally.first_fault = Some(b + fault_bits.trailing_zeros() as usize);
        }
    }
    for x in lanes(max_travel2) {
        tally.max_travel2 = tally.max_travel2.max(x);
    }
    4 * groups
}
