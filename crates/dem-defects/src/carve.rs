//! Carving pores into a bonded-particle specimen (paper section 3.2): every particle whose
//! centre lies inside a pore is deleted with its bonds and contacts, and the nominal and
//! actual removed amounts are reported.

use crate::ellipse::Ellipse;
use crate::error::{positive, Result};
use crate::poreset;
use crate::union::{overlapping_pairs, union_area};
use dem_core::World;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What [`carve`] did: nominal pore measures (eqs 9, 13) next to what was actually removed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CarveReport {
    /// Number of pores.
    pub pore_count: usize,
    /// Specimen area `A` used for the fractions (m^2).
    pub specimen_area: f64,
    /// Nominal pore content `p = pi sum(a b) / A` (eq 9).
    pub content: f64,
    /// Eccentricity `q = pi sum((a - b)^2) / A` (eq 13).
    pub eccentricity: f64,
    /// Pore density `3p + q`.
    pub density: f64,
    /// Pairs of pores that overlap (conservative test, see [`Ellipse::overlaps`]).
    pub overlapping_pairs: usize,
    /// Area of the union of the pores (m^2); equals `p A` when no pores overlap (see
    /// [`crate::union_area`] for the accuracy). Like `p`, it includes any part of a pore
    /// outside the specimen (possible with [`crate::BoundaryPolicy::CentreInside`]).
    pub pore_union_area: f64,
    /// `pore_union_area / A`: the content corrected for overlaps.
    pub union_content: f64,
    /// Particles deleted.
    pub removed_particles: usize,
    /// Particles left.
    pub remaining_particles: usize,
    /// Bonds deleted (intact or broken) with the particles.
    pub removed_bonds: usize,
    /// Solid area `sum pi R^2` of the deleted particles (m^2). About the packing's solid
    /// fraction times the pore area inside the specimen, since the packing is porous.
    pub removed_solid_area: f64,
    /// `removed_solid_area / A`.
    pub removed_solid_fraction: f64,
}

/// Which particles of `world` have their centre inside any of `pores` (closed ellipses,
/// eqs 11-12); `mask[k]` is true for particle `k`. Does not change the world.
pub fn carve_mask(world: &World, pores: &[Ellipse]) -> Vec<bool> {
    let boxes: Vec<(DVec2, DVec2)> = pores.iter().map(Ellipse::bounding_box).collect();
    world
        .particles()
        .pos()
        .iter()
        .map(|&x| {
            pores.iter().zip(&boxes).any(|(e, (lo, hi))| {
                x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && e.contains(x)
            })
        })
        .collect()
}

/// Deletes every particle of `world` whose centre lies inside any of `pores`, with its bonds,
/// contacts and wall contacts ([`World::remove_particles`]; survivors keep their order), and
/// reports nominal and actual amounts relative to `specimen_area` (m^2, finite and `> 0`).
pub fn carve(world: &mut World, pores: &[Ellipse], specimen_area: f64) -> Result<CarveReport> {
    let area = positive("specimen_area", specimen_area)?;
    let content = poreset::content(pores, area)?;
    let eccentricity = poreset::eccentricity(pores, area)?;
    let mask = carve_mask(world, pores);
    let removed_solid_area: f64 =
        world.particles().radius().iter().zip(&mask).filter(|(_, &m)| m).map(|(r, _)| PI * r * r).sum();
    let removed_particles = mask.iter().filter(|&&m| m).count();
    let bonds_before = world.bonds().len();
    world.remove_particles(&mask)?;
    let union = union_area(pores);
    Ok(CarveReport {
        pore_count: pores.len(),
        specimen_area: area,
        content,
        eccentricity,
        density: 3.0 * content + eccentricity,
        overlapping_pairs: overlapping_pairs(pores).len(),
        pore_union_area: union,
        union_content: union / area,
        removed_particles,
        remaining_particles: world.particles().len(),
        removed_bonds: bonds_before - world.bonds().len(),
        removed_solid_area,
        removed_solid_fraction: removed_solid_area / area,
    })
}
