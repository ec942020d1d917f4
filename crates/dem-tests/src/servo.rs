//! Servo-controlled walls: a wall whose velocity follows the difference between the stress
//! it measures and a target stress, as PFC's servo mechanism does (Itasca, PFC2D manual,
//! "servo-control of walls"; Potyondy & Cundall 2004, section 3.2). Used for confining
//! stress in biaxial compression ([`crate::ucs`] with a confinement).
//!
//! Over one step a wall moving at `v` changes the force of its `N_c` contacts by
//! `N_c k_n v dt`; the velocity `v = G (sigma - sigma_target)` with
//! `G = alpha A / (N_c k_n dt)` therefore removes the fraction `alpha` of the stress error
//! per step (A the loaded area, `k_n = 2 t E*` of a ball-wall contact). `alpha` in (0, 1)
//! under-relaxes; at 1 or more a quasi-static wall overshoots, and it oscillates beyond 2.
//! The particles behind the wall make the specimen softer than its contacts alone, so this
//! gain corrects a steady drift (a dilating specimen) only slowly; the wall therefore also
//! moves with the mean velocity of the particles it touches (a feed-forward of the drift),
//! and the gain corrects what is left.

use crate::error::{check, Result};
use dem_core::{contact::ball_wall_stiffness, World};
use serde::{Deserialize, Serialize};

/// A servo on one wall of a world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// Index of the wall in the world.
    pub wall: usize,
    /// Target compressive stress on the wall (Pa, compression positive).
    pub target: f64,
    /// Share `alpha` of the stress error removed per step, in (0, 1) (PFC's 0.5).
    pub relaxation: f64,
    /// Largest wall speed (m/s).
    pub max_speed: f64,
}

/// What a servo measured at its last update.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ServoReading {
    /// Compressive stress on the wall (Pa) before the update.
    pub stress: f64,
    /// Particles in contact with the wall.
    pub contacts: usize,
    /// Wall speed set, positive towards the specimen (m/s).
    pub speed: f64,
    /// Mean speed of the touching particles towards the specimen's inside (m/s).
    pub drift: f64,
}

impl Servo {
    /// Checks the settings: a finite target `>= 0`, a relaxation in (0, 1) and a positive
    /// finite speed limit; the wall must exist in `world`.
    pub fn validate(&self, world: &World) -> Result<()> {
        check("servo.target", self.target, self.target.is_finite() && self.target >= 0.0, ">= 0 Pa, finite")?;
        check(
            "servo.relaxation",
            self.relaxation,
            self.relaxation > 0.0 && self.relaxation < 1.0,
            "in (0, 1): at 1 or more the wall overshoots its target every step",
        )?;
        check(
            "servo.max_speed",
            self.max_speed,
            self.max_speed.is_finite() && self.max_speed > 0.0,
            "> 0 m/s",
        )?;
        check(
            "servo.wall",
            self.wall as f64,
            self.wall < world.walls().len(),
            "the index of a wall of the world",
        )?;
        Ok(())
    }

    /// The compressive stress (Pa) on the wall over the loaded length `length` (m) and the
    /// number of particles touching it. The wall's unit normal (left of `p0 -> p1`) must point
    /// into the specimen.
    pub fn measure(&self, world: &World, length: f64) -> (f64, usize) {
        let (stress, contacts, _) = self.read(world, length);
        (stress, contacts)
    }

    /// Stress, contacts and the touching particles' mean velocity along the inward normal.
    fn read(&self, world: &World, length: f64) -> (f64, usize, f64) {
        let wall = &world.walls()[self.wall];
        let inward = wall.unit_normal();
        let t = world.config().thickness;
        let stress = -wall.force.dot(inward) / (length * t);
        let p = world.particles();
        let (mut contacts, mut drift) = (0usize, 0.0);
        for c in world.wall_contacts(self.wall) {
            let k = c.particle as usize;
            if wall.distance(p.pos()[k]) < p.radius()[k] {
                contacts += 1;
                drift += p.vel()[k].dot(inward);
            }
        }
        (stress, contacts, if contacts > 0 { drift / contacts as f64 } else { 0.0 })
    }

    /// Sets the wall's velocity for the next step from the stress it carried in the last
    /// one, over the loaded length `length` (m).
    pub fn update(&self, world: &mut World, length: f64) -> Result<ServoReading> {
        let (stress, contacts, drift) = self.read(world, length);
        let dt = world.clock().dt;
        let kn = ball_wall_stiffness(&world.material().contact, world.config().thickness).kn;
        let t = world.config().thickness;
        // Towards the specimen while the stress is below its target.
        let speed = if dt > 0.0 {
            let gain = self.relaxation * length * t / (contacts.max(1) as f64 * kn * dt);
            (drift + gain * (self.target - stress)).clamp(-self.max_speed, self.max_speed)
        } else {
            0.0
        };
        let inward = world.walls()[self.wall].unit_normal();
        world.set_wall_velocity(self.wall, inward * speed)?;
        Ok(ServoReading { stress, contacts, speed, drift })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::{DVec2, DampingParams, Material, Stepper, Wall, WorldConfig};

    /// A column of bonded-free disks between a fixed floor and a servo wall on top.
    fn column(n: usize) -> (World, usize, f64) {
        let config = WorldConfig { damping: DampingParams::QUASI_STATIC, ..WorldConfig::default() };
        let mut world = World::new(Material::table2(), config).unwrap();
        let r = 5e-6;
        for i in 0..n {
            world.add_particle(DVec2::new(0.0, r + 2.0 * r * i as f64), r).unwrap();
        }
        let h = 2.0 * r * n as f64;
        world.add_wall(Wall::segment(DVec2::new(-2.0 * r, 0.0), DVec2::new(2.0 * r, 0.0)).unwrap()).unwrap();
        // Normal pointing down, into the column: p0 on the right, p1 on the left.
        let top = world
            .add_wall(
                Wall::segment(DVec2::new(2.0 * r, h + 0.2 * r), DVec2::new(-2.0 * r, h + 0.2 * r)).unwrap(),
            )
            .unwrap();
        (world, top, 2.0 * r)
    }

    #[test]
    fn a_servo_wall_settles_on_its_target_stress() {
        let (mut world, top, width) = column(3);
        let servo = Servo { wall: top, target: 50e6, relaxation: 0.5, max_speed: 0.5 };
        servo.validate(&world).unwrap();
        let mut stepper = Stepper::new();
        let mut last = ServoReading::default();
        for _ in 0..40_000 {
            last = servo.update(&mut world, width).unwrap();
            stepper.step(&mut world).unwrap();
        }
        let (stress, contacts) = servo.measure(&world, width);
        assert_eq!(contacts, 1, "{last:?}");
        assert!((stress / 50e6 - 1.0).abs() < 0.01, "stress {stress:e} Pa against 5e7 ({last:?})");
        // The floor carries the same force: the column is in equilibrium.
        let floor = world.walls()[0].force.y / (width * world.config().thickness);
        assert!((floor + stress).abs() < 0.01 * stress, "floor {floor:e} against {stress:e}");
    }

    #[test]
    fn a_servo_refuses_an_unstable_gain_and_a_bad_target_naming_the_field() {
        let (world, top, _) = column(1);
        for (servo, field) in [
            (Servo { wall: top, target: 1e6, relaxation: 1.0, max_speed: 1.0 }, "servo.relaxation"),
            (Servo { wall: top, target: 1e6, relaxation: 0.0, max_speed: 1.0 }, "servo.relaxation"),
            (Servo { wall: top, target: -1.0, relaxation: 0.5, max_speed: 1.0 }, "servo.target"),
            (Servo { wall: top, target: f64::NAN, relaxation: 0.5, max_speed: 1.0 }, "servo.target"),
            (Servo { wall: top, target: 1e6, relaxation: 0.5, max_speed: 0.0 }, "servo.max_speed"),
            (Servo { wall: 7, target: 1e6, relaxation: 0.5, max_speed: 1.0 }, "servo.wall"),
        ] {
            let e = servo.validate(&world).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
