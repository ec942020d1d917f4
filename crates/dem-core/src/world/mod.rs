//! The complete, serialisable simulation state: material, configuration, particles, bonds,
//! neighbour pairs with contact history, walls, crack log, clock and energy ledger.
//! A [`World`] reloaded from its JSON continues bit-identically under a new
//! [`Stepper`](crate::Stepper).
//!
//! The state and its accessors are here; the methods that change it are in `editing`, the
//! neighbour rebuild in `rebuild`, the energy ledger in `energies`, checkpoints and their
//! checks in `persistence`.

mod editing;
mod energies;
mod persistence;
mod rebuild;

pub use energies::Energies;

use crate::bond_record::{Bond, BreakEvent, BreakMode};
use crate::error::{in_range, positive, CoreError, Result};
use crate::pairs::Pair;
use crate::params::{DampingParams, Material};
use crate::particles::Particles;
use crate::timestep::TimeStep;
use crate::wall::{Wall, WallContact};
use glam::DVec2;
use serde::{Deserialize, Serialize};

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

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// The stepping configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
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

    /// Records a bond break (called by the stepper in bond order).
    pub(crate) fn record_break(&mut self, event: BreakEvent) {
        match event.mode {
            BreakMode::Tensile => self.broken_tensile += 1,
            BreakMode::Shear => self.broken_shear += 1,
        }
        self.cracks.push(event);
    }
}
