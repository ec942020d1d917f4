//! The neighbour rebuild: the Verlet criterion, the new interaction list (pairs near within
//! the skin and intact bonds, with their shear histories carried over), the wall candidates
//! and the step size, from the critical time step of the new list.

use super::World;
use crate::error::{CoreError, Result};
use crate::grid::{map_neighbour_chunks, neighbour_grid};
use crate::pairs::{self, Pair};
use crate::particles::Particles;
use crate::timestep::critical_timestep;
use crate::wall::WallContact;
use rayon::prelude::*;

/// Up to this many pairs (old list, or three per particle) a rebuild searches the neighbours
/// once and joins the chunks' lists; above it, it searches twice (count, then write) so that
/// the list is built at its exact length (peak memory of large worlds, as the stepper's
/// scratch rule).
const SINGLE_PASS_PAIRS: usize = 1 << 20;

/// Merges one chunk of particles' near pairs with the old list and the bonds, emitting the
/// new pairs in order (`World::new_pairs`).
type MergeChunk<'a> = dyn Fn(std::ops::Range<usize>, &[(u32, u32)], &mut dyn FnMut(Pair)) + Sync + 'a;

impl World {
    /// True if the neighbour list must be rebuilt before the next step.
    pub(crate) fn needs_rebuild(&self) -> bool {
        let v = &self.verlet;
        v.stale || 2.0 * v.particle_travel >= v.skin || v.particle_travel + v.wall_travel >= v.skin
    }

    /// Rebuilds the neighbour pairs (keeping shear history), the wall candidate lists and the
    /// critical time step; sets `dt` by the [`TimeStep`] rule.
    pub(crate) fn rebuild(&mut self) -> Result<()> {
        if self.particles.is_empty() {
            return Err(CoreError::Empty);
        }
        let skin = self.config.skin_fraction * self.particles.min_radius();
        let old = std::mem::take(&mut self.pairs);
        // The old list is empty at the first build: judge its size by the particles too
        // (about three pairs per disk in a bonded packing).
        let two_pass = old.len() > SINGLE_PASS_PAIRS || 3 * self.particles.len() > SINGLE_PASS_PAIRS;
        self.pairs = self.new_pairs(&old, skin, two_pass);
        drop(old);
        self.finish_rebuild(skin)
    }

    /// The interaction list after a rebuild: the near pairs (surface gap below `skin`) and the
    /// intact bonds, merged chunk by chunk of particles with the `old` list (pairs and bonds are
    /// sorted by `i`), whose shear histories carry over. A small list takes one neighbour
    /// search with the chunks' lists joined (a genesis rebuilds every ~10 steps);
    /// `two_pass` searches twice instead, so that the list is built at its exact length.
    /// Both give the same list.
    fn new_pairs(&self, old: &[Pair], skin: f64, two_pass: bool) -> Vec<Pair> {
        let p = &self.particles;
        let bonds = &self.bonds;
        let merge = |range: std::ops::Range<usize>, near: &[(u32, u32)], emit: &mut dyn FnMut(Pair)| {
            let (lo, hi) = (range.start as u32, range.end as u32);
            let (b0, b1) = (bonds.partition_point(|b| b.i < lo), bonds.partition_point(|b| b.i < hi));
            let (o0, o1) = (old.partition_point(|c| c.i < lo), old.partition_point(|c| c.i < hi));
            pairs::merge_chunk(emit, &old[o0..o1], near, &bonds[b0..b1], b0 as u32);
        };
        let nchunks = p.len().div_ceil(crate::par::CHUNK);
        let grid = neighbour_grid(&p.pos, &p.radius, skin);
        if two_pass {
            return Self::two_pass_pairs(&grid, p, skin, nchunks, &merge);
        }
        let parts =
            map_neighbour_chunks(&grid, &p.pos, &p.radius, skin, vec![(); nchunks], |range, near, ()| {
                let mut part = Vec::new();
                merge(range, near, &mut |c| part.push(c));
                part
            });
        drop(grid);
        parts.concat()
    }

    /// The interaction list of a rebuild in two passes over the neighbour search: count the
    /// new pairs per chunk, then write them into a list of the exact length, so that only the
    /// old and the new list exist at once (no per-chunk copies that the allocator may keep
    /// resident: the 1M-disk memory target).
    fn two_pass_pairs(
        grid: &crate::grid::CellGrid,
        p: &Particles,
        skin: f64,
        nchunks: usize,
        merge: &MergeChunk<'_>,
    ) -> Vec<Pair> {
        let counts =
            map_neighbour_chunks(grid, &p.pos, &p.radius, skin, vec![(); nchunks], |range, near, ()| {
                let mut n = 0usize;
                merge(range, near, &mut |_| n += 1);
                n
            });
        let blank = Pair { i: 0, j: 0, shear: 0.0, bond: pairs::NO_BOND };
        let mut list = vec![blank; counts.iter().sum()];
        let mut parts: Vec<&mut [Pair]> = Vec::with_capacity(nchunks);
        let mut rest: &mut [Pair] = &mut list;
        for &n in &counts {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(n);
            parts.push(head);
            rest = tail;
        }
        map_neighbour_chunks(grid, &p.pos, &p.radius, skin, parts, |range, near, part| {
            let mut k = 0;
            merge(range, near, &mut |c| {
                part[k] = c;
                k += 1;
            });
            assert_eq!(k, part.len(), "both passes see the same pairs");
        });
        list
    }

    /// The rest of a rebuild once the interaction list is new: wall candidates, Verlet
    /// bookkeeping, critical time step.
    fn finish_rebuild(&mut self, skin: f64) -> Result<()> {
        let p = &self.particles;
        for (w, wall) in self.walls.iter().enumerate() {
            let old = std::mem::take(&mut self.wall_contacts[w]);
            // Candidates in particle order, found chunk by chunk in parallel and joined in
            // chunk order; each keeps its shear history from the old list.
            let parts: Vec<Vec<WallContact>> = (0..p.len().div_ceil(crate::par::CHUNK))
                .into_par_iter()
                .map(|c| {
                    let range = c * crate::par::CHUNK..((c + 1) * crate::par::CHUNK).min(p.len());
                    let mut k = old.partition_point(|o| (o.particle as usize) < range.start);
                    let mut list = Vec::new();
                    for q in range {
                        if wall.distance(p.pos[q]) < p.radius[q] + skin {
                            while k < old.len() && (old[k].particle as usize) < q {
                                k += 1;
                            }
                            let shear = if k < old.len() && old[k].particle as usize == q {
                                old[k].shear
                            } else {
                                0.0
                            };
                            list.push(WallContact { particle: q as u32, shear });
                        }
                    }
                    list
                })
                .collect();
            self.wall_contacts[w] = parts.concat();
        }
        self.verlet.skin = skin;
        self.verlet.particle_travel = 0.0;
        self.verlet.wall_travel = 0.0;
        self.verlet.stale = false;
        self.verlet.topology += 1;
        self.verlet.critical_dt = self.critical_timestep();
        self.clock.dt = self.config.timestep.step_size(self.verlet.critical_dt, self.clock.step)?;
        Ok(())
    }

    /// PFC's critical time-step estimate for the current neighbour list, bonds and walls
    /// (see [`crate::TimeStep`]). Each particle counts at least one ball-ball contact with
    /// a twin, so free particles get a sensible value too.
    pub fn critical_timestep(&self) -> f64 {
        critical_timestep(
            &self.particles,
            &self.pairs,
            &self.bonds,
            &self.wall_contacts,
            &self.material,
            self.config.thickness,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Material;
    use crate::world::WorldConfig;
    use crate::Stepper;
    use glam::DVec2;

    /// A 60 x 50 jittered block (three chunks of particles) with bonds, shaken for 200 steps
    /// so that pairs carry shear histories and some bonds have broken.
    fn shaken_block() -> World {
        let s = 11.25e-6;
        let mut m = Material::table2();
        m.bond_gap = 0.15 * s;
        m.bond.tensile_strength = 2e7;
        m.bond.cohesion = 2e7;
        let mut w = World::new(m, WorldConfig::default()).unwrap();
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        let mut unit = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for row in 0..50 {
            for col in 0..60 {
                let base = DVec2::new(col as f64 * s + (row % 2) as f64 * 0.5 * s, row as f64 * s * 0.866);
                w.add_particle(
                    base + 0.02 * s * DVec2::new(unit(), unit()),
                    0.5 * s * (0.97 + 0.06 * unit()),
                )
                .unwrap();
            }
        }
        w.install_bonds();
        for k in 0..w.particles().len() {
            w.set_velocity(k, 1.0 * DVec2::new(unit(), unit())).unwrap();
        }
        Stepper::new().run(&mut w, 200).unwrap();
        w
    }

    #[test]
    fn one_and_two_neighbour_passes_give_the_same_interaction_list() {
        let w = shaken_block();
        let (cracks, contacts) = (w.cracks().len(), w.contact_count());
        assert!(cracks > 10 && contacts > 20, "{cracks} cracks, {contacts} contacts");
        let skin = w.config.skin_fraction * w.particles.min_radius();
        let one = w.new_pairs(&w.pairs, skin, false);
        let two = w.new_pairs(&w.pairs, skin, true);
        assert!(one.len() > w.particles().len());
        assert!(one.iter().any(|c| c.shear != 0.0), "shear histories carried over");
        assert_eq!(one, two);
    }
}
