//! Building and changing a world: particles, walls, material and configuration, velocities,
//! bonds (installing, adding, cutting), particle removal and reordering. Each edit marks the
//! neighbour list stale or relinks the pairs to the bonds, so the next step sees it.

use super::{World, WorldConfig};
use crate::bond_record::Bond;
use crate::error::{finite_vec, in_range, positive, CoreError, Result};
use crate::grid::{neighbour_pairs, CellGrid};
use crate::pairs::{self, Pair};
use crate::params::Material;
use crate::particles::Fixity;
use crate::wall::{Wall, WallContact};
use glam::DVec2;

impl World {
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
}
