//! The energy ledger of a world: kinetic energy, bond and contact strain energy from the
//! stored forces, damping losses and wall work.

use super::World;
use crate::bond::{bond_strain_energy, BondSection};
use crate::contact::{ball_ball_stiffness, ball_wall_stiffness, contact_strain_energy};
use crate::kinematics::PairFrame;
use crate::par::ordered_sum;
use serde::{Deserialize, Serialize};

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

impl World {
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
}
