//! The complete, serialisable simulation state: material, configuration, particles, bonds,
//! neighbour pairs with contact history, walls, crack log, clock and energy ledger.
//! A [`World`] reloaded from its JSON continues bit-identically under a new
//! [`Stepper`](crate::Stepper).

use crate::bond::{bond_strain_energy, Bond, BondSection, BreakEvent, BreakMode};
use crate::contact::{ball_ball_stiffness, ball_wall_stiffness, contact_strain_energy};
use crate::error::{finite_vec, in_range, non_negative, positive, CoreError, Result};
use crate::grid::{map_neighbour_chunks, neighbour_grid, neighbour_pairs, CellGrid};
use crate::kinematics::PairFrame;
use crate::pairs::{self, Pair};
use crate::par::ordered_sum;
use crate::params::{DampingParams, Material};
use crate::particles::{Fixity, Particles};
use crate::timestep::{StiffnessSum, TimeStep};
use rayon::prelude::*;

/// Up to this many pairs (old list, or three per particle) a rebuild searches the neighbours
/// once and joins the chunks' lists; above it, it searches twice (count, then write) so that
/// the list is built at its exact length (peak memory of large worlds, as the stepper's
/// scratch rule).
const SINGLE_PASS_PAIRS: usize = 1 << 20;

/// Largest step or event counter that a loaded state may hold (`clock.step`,
/// `verlet.topology`, `verlet.mass_epoch`, `broken_tensile`, `broken_shear`): far above any
/// run, and far enough below `u64::MAX` that stepping never overflows one.
const MAX_COUNTER: u64 = 1 << 62;

/// Merges one chunk of particles' near pairs with the old list and the bonds, emitting the
/// new pairs in order (`World::new_pairs`).
type MergeChunk<'a> = dyn Fn(std::ops::Range<usize>, &[(u32, u32)], &mut dyn FnMut(Pair)) + Sync + 'a;
use crate::wall::{Wall, WallContact};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Settings of the stepping scheme (not of the material).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldConfig {
    /// Out-of-plane thickness `t` (m); PFC2D uses 1 m.
    pub thickness: f64,
    /// Damping of the equations of motion.
    pub damping: DampingParams,
    /// Time-step choice.
    pub timestep: TimeStep,
    /// Verlet skin as a fraction of the smallest radius (-), in `(0, 2]`.
    pub skin_fraction: f64,
    /// Body-force acceleration (m/s^2), zero by default.
    pub gravity: DVec2,
    /// Runaway limit: a particle moving more than this fraction of its radius in one step
    /// stops the run with [`CoreError::Runaway`], a wall moving more than this fraction of the
    /// smallest radius with [`CoreError::WallRunaway`]; in `(0, 1]`.
    pub runaway_fraction: f64,
}

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            thickness: 1.0,
            damping: DampingParams::QUASI_STATIC,
            timestep: TimeStep::default(),
            skin_fraction: 0.2,
            gravity: DVec2::ZERO,
            runaway_fraction: 0.5,
        }
    }
}

impl WorldConfig {
    /// Checks every field; the error names the field, value and allowed range.
    pub fn validate(&self) -> Result<()> {
        positive("config.thickness", self.thickness)?;
        self.damping.validate()?;
        match self.timestep {
            TimeStep::Auto { safety } => {
                in_range("config.timestep.safety", safety, f64::MIN_POSITIVE, 1.0, "in (0, 1]")?;
            }
            TimeStep::Fixed(dt) => {
                positive("config.timestep.fixed", dt)?;
            }
        }
        in_range("config.skin_fraction", self.skin_fraction, f64::MIN_POSITIVE, 2.0, "in (0, 2]")?;
        for g in [self.gravity.x, self.gravity.y] {
            if !g.is_finite() {
                return Err(CoreError::InvalidParameter {
                    field: "config.gravity",
                    value: g,
                    allowed: "finite",
                });
            }
        }
        in_range("config.runaway_fraction", self.runaway_fraction, f64::MIN_POSITIVE, 1.0, "in (0, 1]")?;
        Ok(())
    }
}

/// Energy terms of the world (J).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Energies {
    /// Translational plus rotational kinetic energy (half-step velocities).
    pub kinetic: f64,
    /// Strain energy of intact bonds.
    pub bond_strain: f64,
    /// Strain energy of ball-ball and ball-wall contacts.
    pub contact_strain: f64,
    /// Energy dissipated by local and viscous damping so far.
    pub damping_dissipated: f64,
    /// Work done by walls on the particles so far.
    pub wall_work: f64,
}

/// Counters and clock of a world.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Steps taken.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Current time step (s); 0 until the first step.
    pub dt: f64,
}

/// Verlet-list bookkeeping: displacement bounds since the last rebuild.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Verlet {
    /// Skin of the current list (m).
    pub skin: f64,
    /// Upper bound of any particle's displacement since the last rebuild (m).
    pub particle_travel: f64,
    /// Largest wall displacement since the last rebuild (m).
    pub wall_travel: f64,
    /// The list is stale (structure changed) and must be rebuilt before the next step.
    pub stale: bool,
    /// Incremented whenever pairs, bonds or particle indices change.
    pub topology: u64,
    /// Critical step of the current list (s).
    pub critical_dt: f64,
    /// Incremented whenever masses change without a topology change. The stepper no longer
    /// caches anything per mass; the field stays so that checkpoints keep their layout.
    pub mass_epoch: u64,
}

/// The whole state of a simulation. Build it with [`World::new`], add particles, walls and
/// bonds, then advance it with a [`Stepper`](crate::Stepper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct World {
    pub(crate) material: Material,
    pub(crate) config: WorldConfig,
    pub(crate) particles: Particles,
    pub(crate) bonds: Vec<Bond>,
    pub(crate) pairs: Vec<Pair>,
    pub(crate) walls: Vec<Wall>,
    pub(crate) wall_contacts: Vec<Vec<WallContact>>,
    pub(crate) cracks: Vec<BreakEvent>,
    pub(crate) clock: Clock,
    pub(crate) verlet: Verlet,
    pub(crate) damping_dissipated: f64,
    pub(crate) broken_tensile: u64,
    pub(crate) broken_shear: u64,
}

impl World {
    /// An empty world; both the material and the configuration are validated.
    pub fn new(material: Material, config: WorldConfig) -> Result<World> {
        material.validate()?;
        config.validate()?;
        Ok(World {
            material,
            config,
            particles: Particles::default(),
            bonds: Vec::new(),
            pairs: Vec::new(),
            walls: Vec::new(),
            wall_contacts: Vec::new(),
            cracks: Vec::new(),
            clock: Clock::default(),
            verlet: Verlet { stale: true, ..Verlet::default() },
            damping_dissipated: 0.0,
            broken_tensile: 0,
            broken_shear: 0,
        })
    }

    /// Adds a disk of `radius` at `pos` with the material's density; returns its index.
    ///
    /// Bad input is refused with an error that names the field, the value and the range:
    ///
    /// ```
    /// use dem_core::{CoreError, DVec2, Material, World, WorldConfig};
    ///
    /// let mut world = World::new(Material::table2(), WorldConfig::default())?;
    /// let err = world.add_particle(DVec2::ZERO, -1e-6).unwrap_err();
    /// assert!(matches!(err, CoreError::InvalidParameter { field: "particle.radius", .. }));
    /// assert_eq!(err.to_string(), "invalid particle.radius = -1e-6: allowed finite and > 0");
    /// assert!(world.add_particle(DVec2::new(f64::NAN, 0.0), 1e-6).is_err());
    /// # Ok::<(), CoreError>(())
    /// ```
    pub fn add_particle(&mut self, pos: DVec2, radius: f64) -> Result<u32> {
        let k = self.particles.push(pos, radius, self.material.density, self.config.thickness)?;
        self.mark_stale();
        Ok(k as u32)
    }

    /// Adds a wall; returns its index.
    /// The wall is validated first ([`Wall::validate`]): its fields are public, so a wall
    /// built or changed by hand is checked here.
    pub fn add_wall(&mut self, wall: Wall) -> Result<usize> {
        wall.validate()?;
        self.walls.push(wall);
        self.wall_contacts.push(Vec::new());
        self.mark_stale();
        Ok(self.walls.len() - 1)
    }

    /// Removes every wall (e.g. releasing a specimen from its vessel).
    pub fn clear_walls(&mut self) {
        self.walls.clear();
        self.wall_contacts.clear();
        self.mark_stale();
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }
    /// The stepping configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }
    /// Replaces the stepping configuration (validated), e.g. to change damping between stages.
    /// A new thickness recomputes every mass and inertia (`m = rho pi R^2 t`), as
    /// [`World::set_material`] does for a new density.
    pub fn set_config(&mut self, config: WorldConfig) -> Result<()> {
        config.validate()?;
        let new_thickness = config.thickness != self.config.thickness;
        self.config = config;
        if new_thickness {
            for k in 0..self.particles.len() {
                let r = self.particles.radius[k];
                self.set_mass_from_radius(k, r);
            }
        }
        self.mark_stale();
        Ok(())
    }
    /// Replaces the material (validated); masses are recomputed from the new density.
    pub fn set_material(&mut self, material: Material) -> Result<()> {
        material.validate()?;
        self.material = material;
        for k in 0..self.particles.len() {
            let r = self.particles.radius[k];
            self.set_mass_from_radius(k, r);
        }
        self.mark_stale();
        Ok(())
    }
    /// Replaces the material (validated) keeping the specimen's deformation: every stored
    /// force of the linear laws is a stiffness times an accumulated displacement, so bond
    /// normal forces are rescaled by the ratio of `Ebar* lambda`, bond shear forces by that of
    /// `Ebar* lambda / kappabar*`, bond moments by that of `Ebar* lambda^3` (eqs 5-7:
    /// `kn_bar A`, `ks_bar A`, `kn_bar I` with `A = 2 lambda R t`, `I = (2/3) lambda^3 R^3 t`)
    /// and contact shear forces (ball-ball and ball-wall) by that of `E* / kappa*` (eq 4).
    /// The result is the state the specimen would have if it had been bonded with the new
    /// stiffnesses. Strengths and friction act from the next step. Masses follow the density.
    pub fn set_material_keeping_strains(&mut self, material: Material) -> Result<()> {
        material.validate()?;
        let (old, new) = (self.material, material);
        let (ob, nb) = (old.bond, new.bond);
        let lambda = nb.radius_multiplier / ob.radius_multiplier;
        let normal = nb.emod / ob.emod * lambda;
        let shear = normal * ob.kratio / nb.kratio;
        let moment = normal * lambda * lambda;
        for b in &mut self.bonds {
            b.normal *= normal;
            b.shear *= shear;
            b.moment *= moment;
        }
        let contact_shear = (new.contact.emod / new.contact.kratio) / (old.contact.emod / old.contact.kratio);
        for c in &mut self.pairs {
            c.shear *= contact_shear;
        }
        for list in &mut self.wall_contacts {
            for c in list {
                c.shear *= contact_shear;
            }
        }
        self.set_material(material)
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }
    /// All bonds, intact and broken, sorted by `(i, j)`.
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }
    /// Interaction pairs of the current Verlet list: contacts, near-contacts and intact bonds.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }
    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }
    /// Candidate ball-wall contacts of wall `k` (particles within the skin), empty if `k`
    /// does not exist.
    pub fn wall_contacts(&self, k: usize) -> &[WallContact] {
        self.wall_contacts.get(k).map(|v| &v[..]).unwrap_or(&[])
    }
    /// Every bond break so far, in the order they happened.
    pub fn cracks(&self) -> &[BreakEvent] {
        &self.cracks
    }
    /// Steps, time and current time step.
    pub fn clock(&self) -> Clock {
        self.clock
    }
    /// Number of bonds broken in tension and in shear so far.
    pub fn broken_counts(&self) -> (u64, u64) {
        (self.broken_tensile, self.broken_shear)
    }
    /// Number of intact bonds.
    pub fn intact_bonds(&self) -> usize {
        self.bonds.iter().filter(|b| !b.broken).count()
    }
    /// Number of ball-ball contacts with positive overlap.
    pub fn contact_count(&self) -> usize {
        let p = &self.particles;
        self.pairs
            .iter()
            .filter(|c| {
                let (i, j) = (c.i as usize, c.j as usize);
                p.pos[i].distance(p.pos[j]) < p.radius[i] + p.radius[j]
            })
            .count()
    }

    fn check_particle(&self, k: usize) -> Result<()> {
        if k < self.particles.len() {
            Ok(())
        } else {
            Err(CoreError::IndexOutOfRange { what: "particle", index: k, len: self.particles.len() })
        }
    }

    fn check_wall(&self, k: usize) -> Result<()> {
        if k < self.walls.len() {
            Ok(())
        } else {
            Err(CoreError::IndexOutOfRange { what: "wall", index: k, len: self.walls.len() })
        }
    }

    fn mark_stale(&mut self) {
        self.verlet.stale = true;
    }

    /// Points every pair's bond link at its intact bond in the current bond list, or at
    /// [`pairs::NO_BOND`] (one linear merge; both lists are sorted by `(i, j)`). Called after
    /// each edit of the bonds or particles, so that [`World::pairs`] and the measures that
    /// read its links stay right between the edit and the next rebuild. A new bond whose pair
    /// is not yet in the list gets its pair at that rebuild.
    fn relink_pairs(&mut self) {
        let bonds = &self.bonds;
        let mut b = 0;
        for pair in &mut self.pairs {
            let key = (pair.i, pair.j);
            while b < bonds.len() && (bonds[b].i, bonds[b].j) < key {
                b += 1;
            }
            pair.bond = match bonds.get(b) {
                Some(bond) if (bond.i, bond.j) == key && !bond.broken => b as u32,
                _ => pairs::NO_BOND,
            };
        }
    }

    fn set_mass_from_radius(&mut self, k: usize, r: f64) {
        let m = self.material.density * std::f64::consts::PI * r * r * self.config.thickness;
        self.particles.radius[k] = r;
        self.particles.mass[k] = m;
        self.particles.inertia[k] = 0.5 * m * r * r;
    }

    /// Sets the (half-step) velocity of particle `k` (m/s).
    pub fn set_velocity(&mut self, k: usize, v: DVec2) -> Result<()> {
        self.check_particle(k)?;
        finite_vec(["particle.velocity.x", "particle.velocity.y"], v)?;
        self.particles.vel[k] = v;
        Ok(())
    }

    /// Sets the angular velocity of particle `k` (rad/s).
    pub fn set_omega(&mut self, k: usize, w: f64) -> Result<()> {
        self.check_particle(k)?;
        if !w.is_finite() {
            return Err(CoreError::InvalidParameter { field: "particle.omega", value: w, allowed: "finite" });
        }
        self.particles.omega[k] = w;
        Ok(())
    }

    /// Moves particle `k` to `pos` (m); the neighbour list is rebuilt before the next step.
    pub fn set_position(&mut self, k: usize, pos: DVec2) -> Result<()> {
        self.check_particle(k)?;
        finite_vec(["particle.position.x", "particle.position.y"], pos)?;
        self.particles.pos[k] = pos;
        self.mark_stale();
        Ok(())
    }

    /// Sets the fixity flags of particle `k`.
    pub fn set_fixity(&mut self, k: usize, f: Fixity) -> Result<()> {
        self.check_particle(k)?;
        self.particles.fixity[k] = f;
        Ok(())
    }

    /// Sets the radius of particle `k` (m); mass and inertia follow.
    pub fn set_radius(&mut self, k: usize, r: f64) -> Result<()> {
        self.check_particle(k)?;
        positive("particle.radius", r)?;
        self.set_mass_from_radius(k, r);
        self.mark_stale();
        Ok(())
    }

    /// Multiplies every radius by `factor` (radius expansion); mass and inertia follow.
    pub fn scale_radii(&mut self, factor: f64) -> Result<()> {
        positive("scale_radii.factor", factor)?;
        for k in 0..self.particles.len() {
            let r = self.particles.radius[k] * factor;
            self.set_mass_from_radius(k, r);
        }
        self.mark_stale();
        Ok(())
    }

    /// Grows every radius by `factor` in `[1, 1 + skin_fraction / 4]` without forcing a
    /// neighbour rebuild: the growth counts as particle travel for the Verlet criterion (radius
    /// expansion during genesis). Masses and inertias follow.
    pub fn grow_radii(&mut self, factor: f64) -> Result<()> {
        in_range(
            "grow_radii.factor",
            factor,
            1.0,
            1.0 + 0.25 * self.config.skin_fraction,
            "in [1, 1 + skin_fraction/4]",
        )?;
        let growth = (factor - 1.0) * self.particles.max_radius();
        let f2 = factor * factor;
        let p = &mut self.particles;
        p.radius.iter_mut().for_each(|r| *r *= factor);
        p.mass.iter_mut().for_each(|m| *m *= f2);
        p.inertia.iter_mut().for_each(|i| *i *= f2 * f2);
        self.verlet.particle_travel += growth;
        self.verlet.mass_epoch += 1;
        Ok(())
    }

    /// Sets the prescribed velocity of wall `k` (m/s).
    pub fn set_wall_velocity(&mut self, k: usize, v: DVec2) -> Result<()> {
        self.check_wall(k)?;
        finite_vec(["wall.velocity.x", "wall.velocity.y"], v)?;
        self.walls[k].velocity = v;
        Ok(())
    }

    /// Moves wall `k` by `offset` (m) instantly; the neighbour list is rebuilt.
    pub fn translate_wall(&mut self, k: usize, offset: DVec2) -> Result<()> {
        self.check_wall(k)?;
        finite_vec(["wall.offset.x", "wall.offset.y"], offset)?;
        let w = &mut self.walls[k];
        w.p0 += offset;
        w.p1 += offset;
        w.displacement += offset;
        self.mark_stale();
        Ok(())
    }

    /// Starts a fresh history: clock, crack log, broken-bond counters, damping and wall work
    /// back to zero, bonds that already broke stay broken. Used between genesis and a test.
    pub fn reset_history(&mut self) {
        self.clock.step = 0;
        self.clock.time = 0.0;
        self.cracks.clear();
        self.broken_tensile = 0;
        self.broken_shear = 0;
        self.damping_dissipated = 0.0;
        for w in &mut self.walls {
            w.work = 0.0;
            w.displacement = DVec2::ZERO;
        }
    }

    /// Sets every velocity and angular velocity to zero.
    pub fn zero_velocities(&mut self) {
        self.particles.vel.iter_mut().for_each(|v| *v = DVec2::ZERO);
        self.particles.omega.iter_mut().for_each(|w| *w = 0.0);
    }

    /// Installs a parallel bond between every not yet bonded pair whose surface gap is at most
    /// the material's `bond_gap` (overlapping pairs included). Returns how many were added.
    pub fn install_bonds(&mut self) -> usize {
        let g = self.material.bond_gap;
        let p = &self.particles;
        // Strictly closer than g + a hair, so that gap == g is included.
        let keys = neighbour_pairs(&p.pos, &p.radius, g * (1.0 + 1e-12) + f64::MIN_POSITIVE);
        let old = std::mem::take(&mut self.bonds);
        let mut merged = Vec::with_capacity(old.len() + keys.len());
        let (mut a, mut b) = (0, 0);
        let mut added = 0;
        while a < old.len() || b < keys.len() {
            let ka = old.get(a).map(|x| (x.i, x.j));
            let kb = keys.get(b).copied();
            match (ka, kb) {
                (Some(x), Some(y)) if x == y => {
                    merged.push(old[a]);
                    a += 1;
                    b += 1;
                }
                (Some(x), Some(y)) if x < y => {
                    merged.push(old[a]);
                    a += 1;
                }
                (Some(_), None) => {
                    merged.push(old[a]);
                    a += 1;
                }
                (_, Some(y)) => {
                    merged.push(Bond::new(y.0, y.1));
                    added += 1;
                    b += 1;
                }
                (None, None) => unreachable!(),
            }
        }
        self.bonds = merged;
        self.relink_pairs();
        self.mark_stale();
        added
    }

    /// Adds one bond between particles `i` and `j` (any gap). Errors for a self bond or a
    /// missing particle; bonding an already bonded pair is a no-op returning `false`.
    pub fn add_bond(&mut self, i: usize, j: usize) -> Result<bool> {
        self.check_particle(i)?;
        self.check_particle(j)?;
        if i == j {
            return Err(CoreError::SelfBond(i));
        }
        let b = Bond::new(i as u32, j as u32);
        match self.bonds.binary_search_by(|x| (x.i, x.j).cmp(&(b.i, b.j))) {
            Ok(_) => Ok(false),
            Err(pos) => {
                self.bonds.insert(pos, b);
                self.relink_pairs();
                self.mark_stale();
                Ok(true)
            }
        }
    }

    /// Removes every bond (intact or broken) whose centre line crosses the segment `a`-`b`:
    /// a pre-crack of zero width, e.g. a sharp notch or a joint. The particles and their
    /// contacts stay, so the crack faces still push on each other in compression. The cut is
    /// not a break: nothing enters the crack log. Returns how many bonds were removed; errors
    /// if an endpoint is not finite or the segment has zero length.
    ///
    /// A bond's centre line crosses the cut if its two centres lie strictly on opposite
    /// sides of the cut's line and the crossing point lies on the cut (endpoints included).
    ///
    /// ```
    /// use dem_core::{DVec2, Material, World, WorldConfig};
    /// let mut world = World::new(Material::table2(), WorldConfig::default())?;
    /// for k in 0..4 {
    ///     world.add_particle(DVec2::new(2e-6 * k as f64, 0.0), 1e-6)?;
    /// }
    /// assert_eq!(world.install_bonds(), 3);
    /// // A vertical cut between the second and the third disk.
    /// let cut = world.cut_bonds(DVec2::new(3e-6, -1e-6), DVec2::new(3e-6, 1e-6))?;
    /// assert_eq!((cut, world.bonds().len()), (1, 2));
    /// # Ok::<(), dem_core::CoreError>(())
    /// ```
    pub fn cut_bonds(&mut self, a: DVec2, b: DVec2) -> Result<usize> {
        let a = finite_vec(["cut.a.x", "cut.a.y"], a)?;
        let b = finite_vec(["cut.b.x", "cut.b.y"], b)?;
        let along = b - a;
        if along.length_squared() == 0.0 {
            return Err(CoreError::InvalidParameter {
                field: "cut length",
                value: 0.0,
                allowed: "> 0 m (distinct endpoints)",
            });
        }
        let pos = &self.particles.pos;
        let crosses = |bond: &Bond| {
            let (pi, pj) = (pos[bond.i as usize], pos[bond.j as usize]);
            let side_i = along.perp_dot(pi - a);
            let side_j = along.perp_dot(pj - a);
            let centre_line = pj - pi;
            let side_a = centre_line.perp_dot(a - pi);
            let side_b = centre_line.perp_dot(b - pi);
            side_i * side_j < 0.0 && side_a * side_b <= 0.0
        };
        let before = self.bonds.len();
        self.bonds.retain(|bond| !crosses(bond));
        let removed = before - self.bonds.len();
        if removed == 0 {
            return Ok(0);
        }
        self.relink_pairs();
        self.mark_stale();
        self.verlet.topology += 1;
        Ok(removed)
    }

    /// Removes every particle with `remove[k] == true`, with its bonds, contacts and wall
    /// contacts; survivors keep their order. Returns the new index of each old particle.
    /// The crack log keeps the indices valid at the time of each break.
    pub fn remove_particles(&mut self, remove: &[bool]) -> Result<Vec<Option<u32>>> {
        if remove.len() != self.particles.len() {
            return Err(CoreError::LengthMismatch {
                what: "removal mask",
                len: remove.len(),
                expected: self.particles.len(),
            });
        }
        let mut map = vec![None; remove.len()];
        let mut next = 0u32;
        for (k, &r) in remove.iter().enumerate() {
            if !r {
                map[k] = Some(next);
                next += 1;
            }
        }
        let keep: Vec<bool> = remove.iter().map(|r| !r).collect();
        self.particles.retain(&keep);
        let remap = |i: u32, j: u32| -> Option<(u32, u32)> { Some((map[i as usize]?, map[j as usize]?)) };
        self.bonds =
            self.bonds.iter().filter_map(|b| remap(b.i, b.j).map(|(i, j)| Bond { i, j, ..*b })).collect();
        self.pairs =
            self.pairs.iter().filter_map(|c| remap(c.i, c.j).map(|(i, j)| Pair { i, j, ..*c })).collect();
        self.relink_pairs();
        for list in &mut self.wall_contacts {
            *list = list
                .iter()
                .filter_map(|c| map[c.particle as usize].map(|p| WallContact { particle: p, ..*c }))
                .collect();
        }
        self.mark_stale();
        self.verlet.topology += 1;
        Ok(map)
    }

    /// Renumbers the particles in cell order of a uniform grid (better memory locality for
    /// stepping). Bonds, pairs and wall contacts follow. Returns `order`, where new index `k`
    /// is old particle `order[k]`.
    pub fn sort_by_cell(&mut self) -> Vec<u32> {
        let rmax = self.particles.max_radius();
        let order = CellGrid::new(&self.particles.pos, 2.0 * rmax).cell_order().to_vec();
        let mut inverse = vec![0u32; order.len()];
        for (new, &old) in order.iter().enumerate() {
            inverse[old as usize] = new as u32;
        }
        self.particles.permute(&order);
        let fix = |i: u32, j: u32| {
            let (a, b) = (inverse[i as usize], inverse[j as usize]);
            if a < b {
                (a, b, false)
            } else {
                (b, a, true)
            }
        };
        for b in &mut self.bonds {
            let (i, j, swapped) = fix(b.i, b.j);
            *b = Bond { i, j, ..*b };
            if swapped {
                // n and t both flip, so the shear component keeps its sign; the couple on the
                // new j is the old couple on i.
                b.moment = -b.moment;
            }
        }
        self.bonds.sort_by_key(|b| (b.i, b.j));
        for c in &mut self.pairs {
            let (i, j, _) = fix(c.i, c.j);
            *c = Pair { i, j, ..*c };
        }
        self.pairs.sort_by_key(|c| (c.i, c.j));
        self.relink_pairs();
        for list in &mut self.wall_contacts {
            for c in list.iter_mut() {
                c.particle = inverse[c.particle as usize];
            }
            list.sort_by_key(|c| c.particle);
        }
        self.mark_stale();
        self.verlet.topology += 1;
        order
    }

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
        self.clock.dt = match self.config.timestep {
            TimeStep::Auto { safety } => safety * self.verlet.critical_dt,
            TimeStep::Fixed(dt) => {
                if dt > self.verlet.critical_dt {
                    return Err(CoreError::TimeStepTooLarge {
                        dt,
                        critical: self.verlet.critical_dt,
                        step: self.clock.step,
                    });
                }
                dt
            }
        };
        Ok(())
    }

    /// PFC's critical time-step estimate for the current neighbour list, bonds and walls
    /// (see [`crate::TimeStep`]). Each particle counts at least one ball-ball contact with
    /// a twin, so free particles get a sensible value too.
    pub fn critical_timestep(&self) -> f64 {
        let p = &self.particles;
        let t = self.config.thickness;
        let mut sums = vec![StiffnessSum::default(); p.len()];
        let cp = &self.material.contact;
        for c in &self.pairs {
            let (i, j) = (c.i as usize, c.j as usize);
            let k = ball_ball_stiffness(cp, p.radius[i], p.radius[j], t);
            sums[i].add(k.kn, k.ks, p.radius[i], 0.0);
            sums[j].add(k.kn, k.ks, p.radius[j], 0.0);
        }
        for b in self.bonds.iter().filter(|b| !b.broken) {
            let (i, j) = (b.i as usize, b.j as usize);
            let s = BondSection::new(&self.material.bond, p.radius[i], p.radius[j], t);
            let (kn, ks, kr) = (s.kn * s.area, s.ks * s.area, s.kn * s.inertia);
            sums[i].add(kn, ks, p.radius[i], kr);
            sums[j].add(kn, ks, p.radius[j], kr);
        }
        let kw = ball_wall_stiffness(cp, t);
        for list in &self.wall_contacts {
            for c in list {
                let q = c.particle as usize;
                sums[q].add(kw.kn, kw.ks, p.radius[q], 0.0);
            }
        }
        let mut dt = f64::INFINITY;
        for q in 0..p.len() {
            let own = ball_ball_stiffness(cp, p.radius[q], p.radius[q], t);
            let mut s = sums[q];
            s.translation = s.translation.max(own.kn + own.ks);
            s.rotation = s.rotation.max(own.ks * p.radius[q] * p.radius[q]);
            dt = dt.min(s.critical(p.mass[q], p.inertia[q]));
        }
        dt
    }

    /// Current energies. Strain energies are evaluated from the stored forces and overlaps.
    ///
    /// Without damping, kinetic plus strain energy is conserved. The kinetic energy uses
    /// half-step velocities, so the total wobbles within a period; its mean over a window does
    /// not drift. A bonded pair (with a gap, so that only the bond acts) set vibrating:
    ///
    /// ```
    /// use dem_core::{DampingParams, DVec2, Material, Stepper, World, WorldConfig};
    ///
    /// let config = WorldConfig { damping: DampingParams::NONE, ..WorldConfig::default() };
    /// let mut world = World::new(Material::table2(), config)?;
    /// let r = 5e-6;
    /// world.add_particle(DVec2::ZERO, r)?;
    /// world.add_particle(DVec2::new(2.0 * r + 1e-7, 0.0), r)?; // a 0.1 um gap
    /// assert_eq!(world.install_bonds(), 1, "bonded: the material's bond_gap is 0.2 um");
    /// world.set_velocity(1, DVec2::new(1e-3, 0.0))?;
    /// let mut stepper = Stepper::new();
    /// let mut total = Vec::new();
    /// for _ in 0..5_000 {
    ///     stepper.step(&mut world)?;
    ///     let e = world.energies();
    ///     total.push(e.kinetic + e.bond_strain + e.contact_strain);
    /// }
    /// let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    /// let (first, last) = (mean(&total[..500]), mean(&total[4_500..]));
    /// assert!((last / first - 1.0).abs() < 1e-3, "{first:e} J, then {last:e} J");
    /// # Ok::<(), dem_core::CoreError>(())
    /// ```
    pub fn energies(&self) -> Energies {
        let p = &self.particles;
        let t = self.config.thickness;
        let kinetic = ordered_sum(p.len(), |k| {
            0.5 * p.mass[k] * p.vel[k].length_squared() + 0.5 * p.inertia[k] * p.omega[k] * p.omega[k]
        });
        let bp = &self.material.bond;
        let bond_strain = ordered_sum(self.bonds.len(), |k| {
            let b = &self.bonds[k];
            if b.broken {
                return 0.0;
            }
            let s = BondSection::new(bp, p.radius[b.i as usize], p.radius[b.j as usize], t);
            bond_strain_energy(&s, b.normal, b.shear, b.moment)
        });
        let cp = &self.material.contact;
        let mut contact_strain = ordered_sum(self.pairs.len(), |k| {
            let c = &self.pairs[k];
            let (i, j) = (c.i as usize, c.j as usize);
            let f = PairFrame::ball_ball(p.pos[i], p.pos[j], p.radius[i], p.radius[j]);
            if f.overlap <= 0.0 {
                return 0.0;
            }
            let k = ball_ball_stiffness(cp, p.radius[i], p.radius[j], t);
            contact_strain_energy(k, k.kn * f.overlap, c.shear)
        });
        let kw = ball_wall_stiffness(cp, t);
        for (w, list) in self.wall_contacts.iter().enumerate() {
            for c in list {
                let q = c.particle as usize;
                let overlap = p.radius[q] - self.walls[w].distance(p.pos[q]);
                if overlap > 0.0 {
                    contact_strain += contact_strain_energy(kw, kw.kn * overlap, c.shear);
                }
            }
        }
        Energies {
            kinetic,
            bond_strain,
            contact_strain,
            damping_dissipated: self.damping_dissipated,
            wall_work: self.walls.iter().map(|w| w.work).sum(),
        }
    }

    /// Records a bond break (called by the stepper in bond order).
    pub(crate) fn record_break(&mut self, event: BreakEvent) {
        match event.mode {
            BreakMode::Tensile => self.broken_tensile += 1,
            BreakMode::Shear => self.broken_shear += 1,
        }
        self.cracks.push(event);
    }

    /// Serialises the whole state to JSON (every `f64` round-trips exactly).
    ///
    /// A checkpoint continues bit-identically: stepping the reloaded world gives the state the
    /// uninterrupted run reaches.
    ///
    /// ```
    /// use dem_core::{DVec2, Material, Stepper, World, WorldConfig};
    ///
    /// let mut world = World::new(Material::table2(), WorldConfig::default())?;
    /// let r = 5e-6;
    /// for k in 0..4 {
    ///     world.add_particle(DVec2::new(2.0 * r * k as f64, 0.0), r)?;
    /// }
    /// world.install_bonds();
    /// world.set_velocity(3, DVec2::new(0.02, 0.01))?;
    /// Stepper::new().run(&mut world, 200)?;
    ///
    /// let checkpoint = world.to_json()?;
    /// Stepper::new().run(&mut world, 300)?;
    /// let mut resumed = World::from_json(&checkpoint)?;
    /// Stepper::new().run(&mut resumed, 300)?;
    /// assert_eq!(resumed.to_json()?, world.to_json()?);
    /// # Ok::<(), dem_core::CoreError>(())
    /// ```
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string(self).map_err(|e| CoreError::Checkpoint(e.to_string()))
    }

    /// Reads a state written by [`World::to_json`], validating material and configuration.
    pub fn from_json(text: &str) -> Result<World> {
        let w: World = serde_json::from_str(text).map_err(|e| CoreError::Checkpoint(e.to_string()))?;
        w.material.validate()?;
        w.config.validate()?;
        w.check_consistency()?;
        Ok(w)
    }

    /// Writes the JSON state atomically: to `<path>.tmp`, then renamed over `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = self.to_json()?;
        crate::files::write_atomic(path, text.as_bytes()).map_err(|e| CoreError::Checkpoint(e.to_string()))
    }

    /// Loads a state saved by [`World::save`]; the error names the file and the problem.
    pub fn load(path: &Path) -> Result<World> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CoreError::Checkpoint(format!("{}: {e}", path.display())))?;
        World::from_json(&text).map_err(|e| CoreError::Checkpoint(format!("{}: {e}", path.display())))
    }

    /// Checks a state deserialised by other means than [`World::from_json`] (e.g. inside a
    /// larger checkpoint): material, configuration, array lengths, indices, radii, masses, walls
    /// and counters.
    pub fn check(&self) -> Result<()> {
        self.material.validate()?;
        self.config.validate()?;
        self.check_consistency()
    }

    /// Checks array lengths, indices, sort orders, pair-bond links, walls and counters of a
    /// deserialised state.
    fn check_consistency(&self) -> Result<()> {
        let p = &self.particles;
        let n = p.pos.len();
        let lens = [
            p.vel.len(),
            p.angle.len(),
            p.omega.len(),
            p.radius.len(),
            p.mass.len(),
            p.inertia.len(),
            p.force.len(),
            p.moment.len(),
            p.fixity.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(CoreError::Checkpoint("particle arrays have different lengths".into()));
        }
        let bad = |i: u32, j: u32| i >= j || j as usize >= n;
        if let Some(b) = self.bonds.iter().find(|b| bad(b.i, b.j)) {
            return Err(CoreError::IndexOutOfRange { what: "bond particle", index: b.j as usize, len: n });
        }
        if let Some(c) = self.pairs.iter().find(|c| bad(c.i, c.j)) {
            return Err(CoreError::IndexOutOfRange { what: "pair particle", index: c.j as usize, len: n });
        }
        let sorted = |a: (u32, u32), b: (u32, u32)| a < b;
        if !self.bonds.windows(2).all(|w| sorted((w[0].i, w[0].j), (w[1].i, w[1].j))) {
            return Err(CoreError::Checkpoint("bonds are not sorted by (i, j) without duplicates".into()));
        }
        if !self.pairs.windows(2).all(|w| sorted((w[0].i, w[0].j), (w[1].i, w[1].j))) {
            return Err(CoreError::Checkpoint("pairs are not sorted by (i, j) without duplicates".into()));
        }
        // A stale list is rebuilt (and its bonds relinked) before the next step; a current one
        // is used as it is, so each link must name the pair's own intact bond.
        let nb = self.bonds.len();
        let mut linked = 0;
        for c in self.pairs.iter().filter(|c| c.bond != pairs::NO_BOND && !self.verlet.stale) {
            let b = self.bonds.get(c.bond as usize).ok_or(CoreError::IndexOutOfRange {
                what: "pair bond",
                index: c.bond as usize,
                len: nb,
            })?;
            if (b.i, b.j) != (c.i, c.j) || b.broken {
                return Err(CoreError::Checkpoint(format!(
                    "pair ({}, {}) links bond {} of particles ({}, {}){}",
                    c.i,
                    c.j,
                    c.bond,
                    b.i,
                    b.j,
                    if b.broken { ", a broken bond" } else { "" }
                )));
            }
            linked += 1;
        }
        let intact = self.bonds.iter().filter(|b| !b.broken).count();
        if !self.verlet.stale && linked != intact {
            return Err(CoreError::Checkpoint(format!(
                "{intact} intact bonds but {linked} pairs link one (the neighbour list is not stale)"
            )));
        }
        if self.wall_contacts.len() != self.walls.len() {
            return Err(CoreError::Checkpoint("wall contact lists do not match walls".into()));
        }
        for list in &self.wall_contacts {
            if let Some(c) = list.iter().find(|c| c.particle as usize >= n) {
                return Err(CoreError::IndexOutOfRange {
                    what: "wall contact particle",
                    index: c.particle as usize,
                    len: n,
                });
            }
        }
        for k in 0..n {
            positive("particle.radius", p.radius[k])?;
            positive("particle.mass", p.mass[k])?;
        }
        non_negative("clock.dt", self.clock.dt)?;
        // The walls as `add_wall` takes them: a loaded wall of zero length or with a negative
        // friction would act on no particle, or push them the wrong way, without an error.
        for wall in &self.walls {
            wall.validate()?;
        }
        let counters = [
            ("clock.step", self.clock.step),
            ("verlet.topology", self.verlet.topology),
            ("verlet.mass_epoch", self.verlet.mass_epoch),
            ("broken_tensile", self.broken_tensile),
            ("broken_shear", self.broken_shear),
        ];
        for (field, count) in counters {
            if count > MAX_COUNTER {
                return Err(CoreError::InvalidParameter {
                    field,
                    value: count as f64,
                    allowed: "an integer <= 2^62 (so that stepping cannot overflow it)",
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Stepper;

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
