//! Rigid walls: line segments moving with a prescribed velocity. Each wall reports the force
//! the particles exert on it and its displacement. Ball-wall contacts use the linear law with
//! the deformability stiffness `kn = 2 t E*`.

use crate::error::{finite_vec, non_negative, CoreError, Result};
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A rigid segment wall from `p0` to `p1`.
///
/// A platen moving down onto a disk that rests on a fixed floor: the force the disk exerts
/// on each wall is read back after every step, and the two balance once it is squeezed.
///
/// ```
/// use dem_core::{DampingParams, DVec2, Material, Stepper, Wall, World, WorldConfig};
///
/// let config = WorldConfig { damping: DampingParams::QUASI_STATIC, ..WorldConfig::default() };
/// let mut world = World::new(Material::table2(), config)?;
/// let r = 5e-6;
/// world.add_particle(DVec2::new(0.0, r), r)?;
/// let floor = world.add_wall(Wall::segment(DVec2::new(-2.0 * r, 0.0), DVec2::new(2.0 * r, 0.0))?)?;
/// let platen = Wall::segment(DVec2::new(2.0 * r, 2.0 * r), DVec2::new(-2.0 * r, 2.0 * r))?
///     .with_velocity(DVec2::new(0.0, -0.05));
/// let platen = world.add_wall(platen)?;
/// Stepper::new().run(&mut world, 2_000)?;
/// let (down, up) = (world.walls()[platen].force.y, world.walls()[floor].force.y);
/// assert!(down > 0.0 && up < 0.0, "the disk pushes the platen up and the floor down");
/// assert!((down + up).abs() < 0.05 * down, "near equilibrium: {down:e} against {up:e} N");
/// # Ok::<(), dem_core::CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// First end point (m).
    pub p0: DVec2,
    /// Second end point (m).
    pub p1: DVec2,
    /// Prescribed translational velocity (m/s).
    pub velocity: DVec2,
    /// Friction coefficient of ball-wall contacts; `None` uses the material's.
    pub friction: Option<f64>,
    /// Force exerted by the particles on the wall in the last step (N).
    pub force: DVec2,
    /// Total displacement since creation (m).
    pub displacement: DVec2,
    /// Work done by the wall on the particles so far (J).
    pub work: f64,
}

impl Wall {
    /// A wall segment at rest; errors if the end points coincide or are not finite.
    pub fn segment(p0: DVec2, p1: DVec2) -> Result<Wall> {
        let wall = Wall {
            p0,
            p1,
            velocity: DVec2::ZERO,
            friction: None,
            force: DVec2::ZERO,
            displacement: DVec2::ZERO,
            work: 0.0,
        };
        wall.validate()?;
        Ok(wall)
    }

    /// Checks the fields a user sets: finite end points at a positive distance, a finite
    /// velocity and a friction coefficient (if any) that is finite and `>= 0`.
    /// [`crate::World::add_wall`] calls it, since the fields are public.
    pub fn validate(&self) -> Result<()> {
        finite_vec(["wall.p0.x", "wall.p0.y"], self.p0)?;
        finite_vec(["wall.p1.x", "wall.p1.y"], self.p1)?;
        let len = (self.p1 - self.p0).length();
        if len <= 0.0 {
            return Err(CoreError::InvalidParameter { field: "wall.length", value: len, allowed: "> 0" });
        }
        finite_vec(["wall.velocity.x", "wall.velocity.y"], self.velocity)?;
        if let Some(mu) = self.friction {
            non_negative("wall.friction", mu)?;
        }
        Ok(())
    }

    /// Sets a friction coefficient for this wall's contacts (builder style).
    pub fn with_friction(mut self, friction: f64) -> Result<Wall> {
        non_negative("wall.friction", friction)?;
        self.friction = Some(friction);
        Ok(self)
    }

    /// Sets the prescribed velocity (builder style); checked by [`Wall::validate`] when the
    /// wall is added to a world.
    pub fn with_velocity(mut self, velocity: DVec2) -> Wall {
        self.velocity = velocity;
        self
    }

    /// Closest point of the segment to `x`.
    #[inline]
    pub fn closest_point(&self, x: DVec2) -> DVec2 {
        let e = self.p1 - self.p0;
        let s = ((x - self.p0).dot(e) / e.length_squared()).clamp(0.0, 1.0);
        self.p0 + s * e
    }

    /// Unit normal of the segment, `perp(p1 - p0)` normalised (left side of `p0 -> p1`).
    #[inline]
    pub fn unit_normal(&self) -> DVec2 {
        crate::kinematics::perp((self.p1 - self.p0).normalize())
    }

    /// Distance from `x` to the segment.
    #[inline]
    pub fn distance(&self, x: DVec2) -> f64 {
        (x - self.closest_point(x)).length()
    }
}

/// Persistent state of a potential ball-wall contact (kept in the wall's candidate list).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallContact {
    /// Particle index.
    pub particle: u32,
    /// Linear shear force on the particle along the current tangent (N).
    pub shear: f64,
}
