//! Checkpoints: the whole state as JSON (every `f64` round-trips exactly), atomic saving,
//! loading, and the consistency checks a deserialised state must pass before it is stepped.

use super::World;
use crate::error::{non_negative, positive, CoreError, Result};
use crate::pairs;
use std::path::Path;

/// Largest step or event counter that a loaded state may hold (`clock.step`,
/// `verlet.topology`, `verlet.mass_epoch`, `broken_tensile`, `broken_shear`): far above any
/// run, and far enough below `u64::MAX` that stepping never overflows one.
const MAX_COUNTER: u64 = 1 << 62;

impl World {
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
