//! Disks as a struct of arrays with dense `u32`-sized indices: position, velocity, rotation,
//! radius, mass, inertia, the force and moment of the last step, and fixity flags.
//! Disks have unit out-of-plane thickness by default (PFC2D): `m = rho pi R^2 t`, `I = m R^2 / 2`.

use crate::error::{finite_vec, positive, CoreError, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Fixity flags: a fixed degree of freedom keeps its prescribed velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Fixity(pub u8);

impl Fixity {
    /// All degrees of freedom free.
    pub const FREE: Fixity = Fixity(0);
    /// x velocity fixed.
    pub const X: Fixity = Fixity(1);
    /// y velocity fixed.
    pub const Y: Fixity = Fixity(2);
    /// Angular velocity fixed.
    pub const ROTATION: Fixity = Fixity(4);
    /// Every degree of freedom fixed.
    pub const ALL: Fixity = Fixity(7);

    /// True if every flag of `other` is set in `self`.
    pub fn contains(self, other: Fixity) -> bool {
        self.0 & other.0 == other.0
    }
}

impl std::ops::BitOr for Fixity {
    type Output = Fixity;
    fn bitor(self, rhs: Fixity) -> Fixity {
        Fixity(self.0 | rhs.0)
    }
}

/// The disks of a [`World`](crate::World), one array per quantity.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    pub(crate) pos: Vec<DVec2>,
    pub(crate) vel: Vec<DVec2>,
    pub(crate) angle: Vec<f64>,
    pub(crate) omega: Vec<f64>,
    pub(crate) radius: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    pub(crate) inertia: Vec<f64>,
    pub(crate) force: Vec<DVec2>,
    pub(crate) moment: Vec<f64>,
    pub(crate) fixity: Vec<Fixity>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True if there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Centre positions (m).
    pub fn pos(&self) -> &[DVec2] {
        &self.pos
    }
    /// Translational velocities (m/s), at the half step before the current time.
    pub fn vel(&self) -> &[DVec2] {
        &self.vel
    }
    /// Accumulated rotation angles (rad, counter-clockwise positive).
    pub fn angle(&self) -> &[f64] {
        &self.angle
    }
    /// Angular velocities (rad/s, counter-clockwise positive).
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }
    /// Radii (m).
    pub fn radius(&self) -> &[f64] {
        &self.radius
    }
    /// Masses (kg).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
    /// Moments of inertia about the centre (kg m^2).
    pub fn inertia(&self) -> &[f64] {
        &self.inertia
    }
    /// Resultant force of the last step without damping (N).
    pub fn force(&self) -> &[DVec2] {
        &self.force
    }
    /// Resultant moment of the last step without damping (N m).
    pub fn moment(&self) -> &[f64] {
        &self.moment
    }
    /// Fixity flags.
    pub fn fixity(&self) -> &[Fixity] {
        &self.fixity
    }
    /// Largest radius, 0 if empty.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }
    /// Mean radius (m), summed in index order; 0 if empty.
    ///
    /// ```
    /// use dem_core::{DVec2, Material, World, WorldConfig};
    ///
    /// let mut world = World::new(Material::table2(), WorldConfig::default())?;
    /// assert_eq!(world.particles().mean_radius(), 0.0);
    /// world.add_particle(DVec2::new(0.0, 0.0), 4e-6)?;
    /// world.add_particle(DVec2::new(1e-5, 0.0), 6e-6)?;
    /// assert!((world.particles().mean_radius() - 5e-6).abs() < 1e-18);
    /// # Ok::<(), dem_core::CoreError>(())
    /// ```
    pub fn mean_radius(&self) -> f64 {
        if self.radius.is_empty() {
            0.0
        } else {
            self.radius.iter().sum::<f64>() / self.radius.len() as f64
        }
    }
    /// Smallest radius, infinity if empty.
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }
    /// Total disk area `sum(pi R^2)` (m^2), summed in index order.
    pub fn solid_area(&self) -> f64 {
        self.radius.iter().map(|r| std::f64::consts::PI * r * r).sum()
    }

    pub(crate) fn push(&mut self, pos: DVec2, radius: f64, density: f64, thickness: f64) -> Result<usize> {
        finite_vec(["particle.position.x", "particle.position.y"], pos)?;
        positive("particle.radius", radius)?;
        positive("particle.density", density)?;
        if self.len() >= u32::MAX as usize {
            return Err(CoreError::TooMany { what: "particles", limit: u32::MAX as usize });
        }
        let mass = density * std::f64::consts::PI * radius * radius * thickness;
        self.pos.push(pos);
        self.vel.push(DVec2::ZERO);
        self.angle.push(0.0);
        self.omega.push(0.0);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(0.5 * mass * radius * radius);
        self.force.push(DVec2::ZERO);
        self.moment.push(0.0);
        self.fixity.push(Fixity::FREE);
        Ok(self.len() - 1)
    }

    /// Keeps the particles whose `keep[i]` is true, in order.
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        fn filt<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            for i in 0..v.len() {
                if keep[i] {
                    v[k] = v[i];
                    k += 1;
                }
            }
            v.truncate(k);
        }
        filt(&mut self.pos, keep);
        filt(&mut self.vel, keep);
        filt(&mut self.angle, keep);
        filt(&mut self.omega, keep);
        filt(&mut self.radius, keep);
        filt(&mut self.mass, keep);
        filt(&mut self.inertia, keep);
        filt(&mut self.force, keep);
        filt(&mut self.moment, keep);
        filt(&mut self.fixity, keep);
    }

    /// Reorders the particles so that new index `k` holds old particle `order[k]`.
    pub(crate) fn permute(&mut self, order: &[u32]) {
        fn perm<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let new: Vec<T> = order.iter().map(|&o| v[o as usize]).collect();
            *v = new;
        }
        perm(&mut self.pos, order);
        perm(&mut self.vel, order);
        perm(&mut self.angle, order);
        perm(&mut self.omega, order);
        perm(&mut self.radius, order);
        perm(&mut self.mass, order);
        perm(&mut self.inertia, order);
        perm(&mut self.force, order);
        perm(&mut self.moment, order);
        perm(&mut self.fixity, order);
    }
}
