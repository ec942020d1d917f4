//! Central-difference (leapfrog) integration of translation and rotation (paper eqs 1-2)
//! with Cundall's local non-viscous damping and mass-proportional viscous damping.
//! Velocities live at half steps: `v(t + dt/2) = v(t - dt/2) + (F + F_d) dt / m`,
//! `x(t + dt) = x(t) + v(t + dt/2) dt`.
//!
//! [`integrate`] runs the stage over a whole world (parallel over fixed chunks, fault checks,
//! walls moved, clock advanced); its scalar loop and the four-lane AVX2 twin (`avx`,
//! x86-64) sit side by side and give the same bits.

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx;

use crate::error::{CoreError, Result};
use crate::fire::FireMix;
use crate::par::CHUNK;
use crate::params::DampingParams;
use crate::particles::Fixity;
use crate::world::World;
use glam::DVec2;
use rayon::prelude::*;

/// Local damping force of one component: `-alpha |F| sign(v)`, zero for `v = 0` (PFC).
#[inline]
pub fn local_damping(alpha: f64, force: f64, velocity: f64) -> f64 {
    if velocity == 0.0 {
        0.0
    } else {
        -alpha * force.abs() * velocity.signum()
    }
}

/// One degree of freedom's update. Returns `(new velocity, damping force used)`.
/// `inertia` is the mass or the moment of inertia, `dt_over_inertia` is `dt / inertia`
/// (passed in so that callers share the division), `fixed` keeps the velocity as it is.
#[inline]
pub(crate) fn advance(
    damping: &DampingParams,
    force: f64,
    velocity: f64,
    inertia: f64,
    dt_over_inertia: f64,
    fixed: bool,
) -> (f64, f64) {
    if fixed {
        return (velocity, 0.0);
    }
    let fd = local_damping(damping.local, force, velocity) - damping.viscous * inertia * velocity;
    (velocity + (force + fd) * dt_over_inertia, fd)
}

/// Per-chunk integration outcome.
#[derive(Default, Clone, Copy)]
struct ChunkReport {
    max_travel: f64,
    damping_work: f64,
    fault: Option<(usize, Fault)>,
}

#[derive(Clone, Copy)]
enum Fault {
    NonFinite(&'static str),
    Runaway(f64, f64),
}

/// What went wrong with a particle that failed the fault check after its update.
fn classify_fault(f: DVec2, m: f64, pos: DVec2, v: DVec2, w: f64, travel2: f64, limit: f64) -> Fault {
    if !(f.is_finite() && m.is_finite()) {
        Fault::NonFinite("force")
    } else if !(pos.is_finite() && v.is_finite() && w.is_finite()) {
        Fault::NonFinite("position or velocity")
    } else {
        Fault::Runaway(travel2.sqrt(), limit)
    }
}

/// Integrates every particle (parallel over fixed chunks), checks for faults, then moves the
/// walls and advances the clock. With `simd` (AVX2 present), whole groups of four particles
/// go through [`avx`], bit-identical to the loop here.
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
pub(crate) fn integrate(world: &mut World, fire: Option<FireMix>, simd: bool) -> Result<()> {
    let dt = world.clock.dt;
    let damping = world.config.damping;
    // Under FIRE the translational damping is FIRE's mixing.
    let translational = if fire.is_some() { DampingParams::NONE } else { damping };
    let runaway = world.config.runaway_fraction;
    // The smallest radius at the last rebuild is skin / skin_fraction.
    let wall_limit = runaway * world.verlet.skin / world.config.skin_fraction;
    if let Some((wall, d)) = world
        .walls
        .iter()
        .map(|w| (w.velocity * dt).length())
        .enumerate()
        .find(|&(_, d)| d > wall_limit || d.is_nan())
    {
        return Err(CoreError::WallRunaway {
            step: world.clock.step,
            wall,
            displacement: d,
            limit: wall_limit,
            fraction: runaway,
        });
    }
    let p = &mut world.particles;
    let (force, moment, mass, inertia, radius, fixity) =
        (&p.force[..], &p.moment[..], &p.mass[..], &p.inertia[..], &p.radius[..], &p.fixity[..]);
    let reports: Vec<ChunkReport> = p
        .pos
        .par_chunks_mut(CHUNK)
        .zip(p.vel.par_chunks_mut(CHUNK))
        .zip(p.angle.par_chunks_mut(CHUNK).zip(p.omega.par_chunks_mut(CHUNK)))
        .enumerate()
        .map(|(chunk, ((pos, vel), (angle, omega)))| {
            let mut r = ChunkReport::default();
            let mut max_travel2: f64 = 0.0;
            let base = chunk * CHUNK;
            // Chunk slices of one length: no bounds checks in the loop.
            let len = pos.len();
            let (vel, angle, omega) = (&mut vel[..len], &mut angle[..len], &mut omega[..len]);
            let range = base..base + len;
            let (force, moment, fixity) =
                (&force[range.clone()], &moment[range.clone()], &fixity[range.clone()]);
            let (mass, inertia, radius) =
                (&mass[range.clone()], &inertia[range.clone()], &radius[range.clone()]);
            let mut first = 0;
            #[cfg(target_arch = "x86_64")]
            if simd {
                use crate::integration::avx::{
                    integrate_groups, IntegrateInput, IntegrateState, IntegrateTally,
                };
                let inp = IntegrateInput {
                    force,
                    moment,
                    mass,
                    inertia,
                    radius,
                    fixity,
                    dt,
                    translational,
                    rotational: damping,
                    runaway,
                    fire,
                };
                let mut st = IntegrateState {
                    pos: &mut pos[..],
                    vel: &mut vel[..],
                    angle: &mut angle[..],
                    omega: &mut omega[..],
                };
                let mut tally = IntegrateTally { damping_work: 0.0, max_travel2: 0.0, first_fault: None };
                // SAFETY: `simd` is set only when the CPU reports AVX2 at run time.
                #[allow(unsafe_code)]
                {
                    first = unsafe { integrate_groups(&inp, &mut st, &mut tally) };
                }
                r.damping_work = tally.damping_work;
                max_travel2 = tally.max_travel2;
                if let Some(k) = tally.first_fault {
                    let (v, w) = (vel[k], omega[k]);
                    let travel2 = (v * dt).length_squared();
                    let fault =
                        classify_fault(force[k], moment[k], pos[k], v, w, travel2, runaway * radius[k]);
                    r.fault = Some((base + k, fault));
                }
            }
            for k in first..len {
                let q = base + k;
                let (f, m, fx) = (force[k], moment[k], fixity[k]);
                let v0 = match fire {
                    None => vel[k],
                    Some(mix) => {
                        let mixed = mix.keep * vel[k] + mix.push * f;
                        DVec2::new(
                            if fx.contains(Fixity::X) { vel[k].x } else { mixed.x },
                            if fx.contains(Fixity::Y) { vel[k].y } else { mixed.y },
                        )
                    }
                };
                let w0 = omega[k];
                // Divided here rather than stored as 1/m and 1/I: saves 16 B per particle.
                let dt_m = dt / mass[k];
                let (vx, fdx) = advance(&translational, f.x, v0.x, mass[k], dt_m, fx.contains(Fixity::X));
                let (vy, fdy) = advance(&translational, f.y, v0.y, mass[k], dt_m, fx.contains(Fixity::Y));
                let dt_i = dt / inertia[k];
                let (w, md) = advance(&damping, m, w0, inertia[k], dt_i, fx.contains(Fixity::ROTATION));
                let v = DVec2::new(vx, vy);
                let step = v * dt;
                pos[k] += step;
                vel[k] = v;
                angle[k] += w * dt;
                omega[k] = w;
                // Work of the damping forces over the step, with mid-step velocities.
                r.damping_work -=
                    (fdx * 0.5 * (v0.x + vx) + fdy * 0.5 * (v0.y + vy) + md * 0.5 * (w0 + w)) * dt;
                let travel2 = step.length_squared();
                max_travel2 = max_travel2.max(travel2);
                // One sum catches any NaN or infinity among these (inf - inf is NaN too).
                let probe = f.x + f.y + m + pos[k].x + pos[k].y + vx + vy + w;
                let limit = runaway * radius[k];
                if r.fault.is_none() && (!probe.is_finite() || travel2 > limit * limit) {
                    r.fault = Some((q, classify_fault(f, m, pos[k], v, w, travel2, limit)));
                }
            }
            r.max_travel = max_travel2.sqrt();
            r
        })
        .collect();
    let step = world.clock.step;
    let mut max_travel: f64 = 0.0;
    for r in &reports {
        if let Some((particle, fault)) = r.fault {
            return Err(match fault {
                Fault::NonFinite(quantity) => CoreError::NonFinite { step, particle, quantity },
                Fault::Runaway(displacement, limit) => {
                    CoreError::Runaway { step, particle, displacement, limit, fraction: runaway }
                }
            });
        }
        max_travel = max_travel.max(r.max_travel);
        world.damping_dissipated += r.damping_work;
    }
    let mut wall_travel: f64 = 0.0;
    for wall in &mut world.walls {
        let d = wall.velocity * dt;
        wall.p0 += d;
        wall.p1 += d;
        wall.displacement += d;
        // Work on the particles = -(force on wall) . displacement.
        wall.work -= wall.force.dot(d);
        wall_travel = wall_travel.max(d.length());
    }
    world.verlet.particle_travel += max_travel;
    world.verlet.wall_travel += wall_travel;
    world.clock.step += 1;
    world.clock.time += dt;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_damping_opposes_velocity_with_fraction_of_force() {
        assert_eq!(local_damping(0.7, -10.0, 2.0), -7.0);
        assert_eq!(local_damping(0.7, 10.0, -2.0), 7.0);
        assert_eq!(local_damping(0.7, 10.0, 0.0), 0.0);
    }

    #[test]
    fn undamped_free_body_moves_by_force_over_mass() {
        let (v, fd) = advance(&DampingParams::NONE, 2.0, 1.0, 4.0, 0.5 / 4.0, false);
        assert_eq!((v, fd), (1.25, 0.0));
        let (v, _) = advance(&DampingParams::NONE, 2.0, 1.0, 4.0, 0.5 / 4.0, true);
        assert_eq!(v, 1.0);
    }
}
