//! The stepper: advances a [`World`] by one step at a time, holding only scratch buffers
//! (interaction force slots and the per-particle gather adjacency). Stage order: rebuild the
//! neighbour list if the skin is exceeded -> contact and bond forces, bond breaks ->
//! gather per particle -> wall forces -> integrate -> move walls. Each stage is timed.
//!
//! Force accumulation: the pair list is sorted by `(i, j)`, so the pairs of particle `i` as
//! the lower index are contiguous. The interaction stage runs over fixed chunks of particles
//! (2048 particles, `par::CHUNK`) with their pairs; it starts each particle's force at `m g`
//! (moment 0) and adds both sides of every pair whose particles lie in the chunk directly, in
//! pair order. The `j` side of a pair whose `j` lies in a later chunk goes to a force slot,
//! and the gather then adds a particle's slots in pair order. The summation order of every
//! particle is thus fixed by the pair list and the fixed chunks alone, whatever the thread
//! count.
//!
//! On x86-64 CPUs with AVX2 the pair loop (with undamped contacts, the lab tests' setting)
//! and the integration run four pairs or particles at a time (`interactions::avx`,
//! `integration::avx`), bit-identical to their scalar twins beside them;
//! [`Stepper::scalar`] keeps the scalar loops.

use crate::bond::BondLaw;
use crate::bond_record::{Bond, BreakEvent};
use crate::contact::{ball_wall_stiffness, linear_contact, ContactInput};
use crate::error::Result;
use crate::fire::Fire;
use crate::integration::integrate;
use crate::interactions::{JSlot, PairInput};
use crate::kinematics::PairFrame;
use crate::pairs::{Pair, NO_BOND};
use crate::par::ordered_sum;
use crate::par::CHUNK;
use crate::world::World;
use glam::DVec2;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Wall-clock time spent in each stage since the stepper was created.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Neighbour-list rebuilds and adjacency construction.
    pub rebuild: Duration,
    /// Ball-ball contact and parallel-bond forces, bond failure.
    pub interactions: Duration,
    /// Per-particle gather of interaction forces.
    pub gather: Duration,
    /// Ball-wall contacts.
    pub walls: Duration,
    /// Integration of the equations of motion.
    pub integrate: Duration,
}

/// Above this many pairs the stepper frees its scratch before a neighbour rebuild (peak
/// memory); below it keeps the buffers for reuse (about 350k disks of a bonded packing).
const RELEASE_SCRATCH_PAIRS: usize = 1 << 20;

/// One particle chunk's share of the interaction stage: the index of its first bond, its
/// bonds, its pairs and their slots.
type ChunkWork<'a> = (u32, &'a mut [Bond], &'a mut [Pair], &'a mut [JSlot]);

/// Scratch state for stepping a [`World`]. Holds nothing that the world's future depends
/// on: any fresh stepper continues a world bit-identically.
///
/// It also times its stages, which tells where a run spends its time:
///
/// ```
/// use dem_core::{DVec2, Material, Stepper, World, WorldConfig};
///
/// let mut world = World::new(Material::table2(), WorldConfig::default())?;
/// let r = 5e-6;
/// for k in 0..100 {
///     world.add_particle(DVec2::new(2.0 * r * (k % 10) as f64, 2.0 * r * (k / 10) as f64), r)?;
/// }
/// world.install_bonds();
/// let mut stepper = Stepper::new();
/// stepper.run(&mut world, 50)?;
/// let t = stepper.stage_times();
/// let total = t.rebuild + t.interactions + t.gather + t.walls + t.integrate;
/// println!("interactions: {:.0} % of {total:?}", 100.0 * t.interactions.as_secs_f64() / total.as_secs_f64());
/// assert_eq!(world.clock().step, 50);
/// # Ok::<(), dem_core::CoreError>(())
/// ```
#[derive(Debug, Default)]
pub struct Stepper {
    topology: Option<u64>,
    /// The particles that take slots (the `j` of a pair whose `i` lies in an earlier chunk),
    /// ascending.
    targets: Vec<u32>,
    /// `adj_start[t]..adj_start[t + 1]` indexes `adj`: the slots of `targets[t]`, in pair
    /// order.
    adj_start: Vec<u32>,
    adj: Vec<u32>,
    /// Particle chunk `c` holds `targets[target_split[c]..target_split[c + 1]]`.
    target_split: Vec<u32>,
    /// Force and moment on `j` of every pair whose `j` lies in a later chunk than its `i`, in
    /// pair order.
    slots: Vec<JSlot>,
    /// Particle chunk `c` writes `slots[slot_split[c]..slot_split[c + 1]]`.
    slot_split: Vec<u32>,
    /// Particle chunk `c` (particles `c * CHUNK..`) owns the pairs
    /// `pair_split[c]..pair_split[c + 1]` (those whose `i` lies in the chunk).
    pair_split: Vec<u32>,
    /// Particle chunk `c` owns `bonds[bond_split[c]..bond_split[c + 1]]`.
    bond_split: Vec<u32>,
    times: StageTimes,
    /// Use the scalar pair loop and integration even where the AVX2 ones could run.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    scalar_only: bool,
}

impl Stepper {
    /// A stepper with empty scratch buffers; they are sized at the first step.
    pub fn new() -> Stepper {
        Stepper::default()
    }

    /// A stepper that always runs the scalar pair loop and integration, not the AVX2 ones
    /// (x86-64). Both give bit-identical results; this one exists to show it, and to compare
    /// their speed.
    pub fn scalar() -> Stepper {
        Stepper { scalar_only: true, ..Stepper::default() }
    }

    /// Whether the AVX2 loops may run: an x86-64 CPU with AVX2 (detected once, then cached by
    /// the standard library), unless this is a [`Stepper::scalar`].
    fn simd(&self) -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            !self.scalar_only && std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }

    /// Time spent per stage so far.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    /// Advances `world` by `n` steps, stopping at the first error.
    pub fn run(&mut self, world: &mut World, n: u64) -> Result<()> {
        for _ in 0..n {
            self.step(world)?;
        }
        Ok(())
    }

    /// Advances `world` by one time step.
    pub fn step(&mut self, world: &mut World) -> Result<()> {
        self.step_inner(world, None)
    }

    /// One FIRE relaxation step (see [`crate::Fire`]): forces as in [`Stepper::step`], then the
    /// translational velocities are mixed by `fire` before the usual update; rotation keeps the
    /// configured damping. For reaching equilibrium, not for dynamics.
    pub fn step_fire(&mut self, world: &mut World, fire: &mut Fire) -> Result<()> {
        self.step_inner(world, Some(fire))
    }

    fn step_inner(&mut self, world: &mut World, fire: Option<&mut Fire>) -> Result<()> {
        let t0 = Instant::now();
        if world.needs_rebuild() {
            // The topology changes. In a large world free the scratch first, so that it does
            // not add to the rebuild's peak memory (both pair lists are alive during the
            // merge); in a small one keep it: reallocating it at every rebuild cost 7 % of a
            // genesis, which rebuilds every ~10 steps while it rearranges.
            if world.pairs.len() > RELEASE_SCRATCH_PAIRS {
                self.release_scratch();
            }
            world.rebuild()?;
        }
        if self.topology != Some(world.verlet.topology) {
            self.build_adjacency(world);
            self.topology = Some(world.verlet.topology);
        }
        let t1 = Instant::now();
        self.times.rebuild += t1 - t0;
        self.interactions(world);
        let t3 = Instant::now();
        self.times.interactions += t3 - t1;
        self.gather(world);
        let t4 = Instant::now();
        self.times.gather += t4 - t3;
        wall_forces(world);
        let t5 = Instant::now();
        self.times.walls += t5 - t4;
        let mix = fire.map(|f| {
            let p = &world.particles;
            let n = p.len();
            let power = ordered_sum(n, |k| p.force[k].dot(p.vel[k]));
            let v2 = ordered_sum(n, |k| p.vel[k].length_squared());
            let f2 = ordered_sum(n, |k| p.force[k].length_squared());
            f.mix(power, v2.sqrt(), f2.sqrt())
        });
        let result = integrate(world, mix, self.simd());
        self.times.integrate += t5.elapsed();
        result
    }

    /// Frees the buffers that depend on the topology; the next step rebuilds them.
    fn release_scratch(&mut self) {
        self.topology = None;
        self.targets = Vec::new();
        self.adj_start = Vec::new();
        self.adj = Vec::new();
        self.slots = Vec::new();
    }

    fn build_adjacency(&mut self, world: &World) {
        let n = world.particles.len();
        let pairs = &world.pairs;
        let nchunks = n.div_ceil(CHUNK);
        let crosses = |c: &Pair| c.j as usize / CHUNK != c.i as usize / CHUNK;
        // The j side of the pairs across chunks: a counting sort of their slots by j, stable,
        // so in pair order. Slots are numbered in pair order over those pairs alone, so chunk
        // c's slots follow those of the chunks before it.
        let mut start = vec![0u32; n + 1];
        let mut slot_split = vec![0u32; nchunks + 1];
        for c in pairs.iter().filter(|c| crosses(c)) {
            start[c.j as usize + 1] += 1;
            slot_split[c.i as usize / CHUNK + 1] += 1;
        }
        for c in 0..nchunks {
            slot_split[c + 1] += slot_split[c];
        }
        // The particles that take slots.
        let targets: Vec<u32> = (0..n as u32).filter(|&p| start[p as usize + 1] > 0).collect();
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut adj = vec![0u32; start[n] as usize];
        // `start[j]` runs ahead while filling and ends at the next particle's start.
        for (slot, c) in pairs.iter().filter(|c| crosses(c)).enumerate() {
            let j = c.j as usize;
            adj[start[j] as usize] = slot as u32;
            start[j] += 1;
        }
        // So `start[p]` is now where particle p + 1's slots begin.
        let mut adj_start: Vec<u32> =
            targets.iter().map(|&p| if p == 0 { 0 } else { start[p as usize - 1] }).collect();
        adj_start.push(start[n]);
        self.target_split =
            (0..=nchunks).map(|c| targets.partition_point(|&p| (p as usize) < c * CHUNK) as u32).collect();
        self.slots = vec![JSlot::default(); adj.len()];
        self.slot_split = slot_split;
        self.targets = targets;
        self.adj_start = adj_start;
        self.adj = adj;
        // Pairs per particle chunk (sorted by i), and the bonds they refer to: bond indices
        // increase along the sorted pair list, so chunk c owns bonds[bond_split[c]..bond_split[c + 1]].
        self.pair_split =
            (0..=nchunks).map(|c| pairs.partition_point(|p| (p.i as usize) < c * CHUNK) as u32).collect();
        let mut split = vec![world.bonds.len() as u32; nchunks + 1];
        for c in (0..nchunks).rev() {
            let first = pairs[self.pair_split[c] as usize..self.pair_split[c + 1] as usize]
                .iter()
                .find(|p| p.bond != NO_BOND)
                .map(|p| p.bond);
            split[c] = first.unwrap_or(split[c + 1]);
        }
        if let Some(s0) = split.first_mut() {
            *s0 = 0;
        }
        self.bond_split = split;
    }

    /// Contact and bond forces of every pair, in parallel over fixed chunks of particles with
    /// the pairs whose `i` they hold; each chunk owns the contiguous range of bonds its pairs
    /// refer to. The chunk's particle forces start at `m g` and take both sides of the pairs
    /// within the chunk; the `j` side of a pair into a later chunk goes to a slot. Breaks are
    /// recorded in pair order (bond order).
    fn interactions(&mut self, world: &mut World) {
        let g = world.config.gravity;
        let p = &mut world.particles;
        // All of length n, so one bounds check of an index covers every array.
        let n = p.pos.len();
        let (pos, vel, omega, radius, mass) =
            (&p.pos[..], &p.vel[..n], &p.omega[..n], &p.radius[..n], &p.mass[..n]);
        let cp = world.material.contact;
        let law = BondLaw::new(world.material.bond);
        let damped = cp.damp_normal != 0.0 || cp.damp_shear != 0.0;
        #[cfg(target_arch = "x86_64")]
        let use_avx = !damped && self.simd();
        let t = world.config.thickness;
        let dt = world.clock.dt;
        let nchunks = self.pair_split.len().saturating_sub(1);
        let mut work: Vec<ChunkWork> = Vec::with_capacity(nchunks);
        let mut rest_bonds: &mut [Bond] = &mut world.bonds;
        let mut rest_pairs: &mut [Pair] = &mut world.pairs;
        let mut rest_slots: &mut [JSlot] = &mut self.slots;
        for c in 0..nchunks {
            let (lo, hi) = (self.bond_split[c], self.bond_split[c + 1]);
            let (bonds, tail) = std::mem::take(&mut rest_bonds).split_at_mut((hi - lo) as usize);
            rest_bonds = tail;
            let len = (self.pair_split[c + 1] - self.pair_split[c]) as usize;
            let (pairs, tail) = std::mem::take(&mut rest_pairs).split_at_mut(len);
            rest_pairs = tail;
            let own_slots = (self.slot_split[c + 1] - self.slot_split[c]) as usize;
            let (slots, tail) = std::mem::take(&mut rest_slots).split_at_mut(own_slots);
            rest_slots = tail;
            work.push((lo, bonds, pairs, slots));
        }
        let breaks: Vec<Vec<BreakEvent>> = p
            .force
            .par_chunks_mut(CHUNK)
            .zip(p.moment.par_chunks_mut(CHUNK))
            .zip(work.into_par_iter())
            .enumerate()
            .map(|(chunk, ((force, moment), (bond_base, bonds, pairs, out)))| {
                let base = chunk * CHUNK;
                for (k, (f, m)) in force.iter_mut().zip(moment.iter_mut()).enumerate() {
                    *f = g * mass[base + k];
                    *m = 0.0;
                }
                let mut events = Vec::new();
                let inp = PairInput { pos, vel, omega, radius, mass, contact: cp, law, thickness: t, dt };
                #[cfg(target_arch = "x86_64")]
                if use_avx {
                    // SAFETY: `use_avx` is set only when the CPU reports AVX2 at run time.
                    #[allow(unsafe_code)]
                    unsafe {
                        crate::interactions::avx::chunk_pairs(
                            &inp,
                            base,
                            bond_base,
                            bonds,
                            pairs,
                            out,
                            force,
                            moment,
                            &mut events,
                        )
                    };
                    return events;
                }
                crate::interactions::scalar::chunk_pairs(
                    &inp,
                    base,
                    bond_base,
                    bonds,
                    pairs,
                    out,
                    force,
                    moment,
                    &mut events,
                );
                events
            })
            .collect();
        let (step, time) = (world.clock.step, world.clock.time);
        for mut e in breaks.into_iter().flatten() {
            e.step = step;
            e.time = time;
            world.record_break(e);
        }
    }

    /// Adds the slots (the `j` side of the pairs across chunks) to their particles, in pair
    /// order (parallel over fixed chunks of particles).
    fn gather(&mut self, world: &mut World) {
        let p = &mut world.particles;
        let (targets, adj_start, adj, slots) = (&self.targets, &self.adj_start, &self.adj, &self.slots);
        let split = &self.target_split;
        p.force.par_chunks_mut(CHUNK).zip(p.moment.par_chunks_mut(CHUNK)).enumerate().for_each(
            |(chunk, (force, moment))| {
                let base = chunk * CHUNK;
                for t in split[chunk] as usize..split[chunk + 1] as usize {
                    let k = targets[t] as usize - base;
                    let (mut fsum, mut msum) = (force[k], moment[k]);
                    for &e in &adj[adj_start[t] as usize..adj_start[t + 1] as usize] {
                        let s = &slots[e as usize];
                        fsum += s.force;
                        msum += s.moment;
                    }
                    force[k] = fsum;
                    moment[k] = msum;
                }
            },
        );
    }
}

/// Ball-wall contacts, serially in wall and candidate order (deterministic), added to the
/// particle forces; each wall's force is the reaction.
fn wall_forces(world: &mut World) {
    let cp = world.material.contact;
    let k = ball_wall_stiffness(&cp, world.config.thickness);
    let dt = world.clock.dt;
    let p = &mut world.particles;
    for (w, wall) in world.walls.iter_mut().enumerate() {
        let mu = wall.friction.unwrap_or(cp.friction);
        let fallback = wall.unit_normal();
        let mut total = DVec2::ZERO;
        for c in world.wall_contacts[w].iter_mut() {
            let q = c.particle as usize;
            let closest = wall.closest_point(p.pos[q]);
            let frame = PairFrame::ball_wall(closest, p.pos[q], p.radius[q], fallback);
            if frame.overlap <= 0.0 {
                c.shear = 0.0;
                continue;
            }
            let (dn, ds) = if cp.damp_normal == 0.0 && cp.damp_shear == 0.0 {
                (0.0, 0.0)
            } else {
                let m = p.mass[q];
                (2.0 * cp.damp_normal * (m * k.kn).sqrt(), 2.0 * cp.damp_shear * (m * k.ks).sqrt())
            };
            let out = linear_contact(
                &frame,
                c.shear,
                &ContactInput {
                    stiffness: k,
                    friction: mu,
                    relative_velocity: frame.relative_velocity(wall.velocity, p.vel[q], 0.0, p.omega[q]),
                    dt,
                    dashpot_normal: dn,
                    dashpot_shear: ds,
                },
            );
            c.shear = out.shear;
            p.force[q] += out.force.force_j;
            p.moment[q] += out.force.moment_j;
            total -= out.force.force_j;
        }
        wall.force = total;
    }
}
