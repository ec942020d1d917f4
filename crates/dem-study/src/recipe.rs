//! The one specimen recipe of the project: material (with its genesis material) + geometry +
//! seed -> pack -> place pores by a policy -> carve. The lab, the studies, the calibration,
//! the UCS benchmark and the Python module all make their specimens through it.

use crate::specimen_material::SpecimenMaterial;
use dem_core::Rect;
use dem_defects::{
    carve, place, BoundaryPolicy, CarveReport, DefectError, Ellipse, OverlapPolicy, Placement, PoreSpec,
};
use dem_pack::{Assembly, PackError, PackSpec};

/// How the pores of a specimen are drawn: the pore set, the placement policy and the seed of
/// the draw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoreRecipe {
    /// Count, aspect ratio and semi-minor axis.
    pub spec: PoreSpec,
    /// Whether pores may overlap, and the gap kept between them if not.
    pub overlap: OverlapPolicy,
    /// Whether a pore's centre or the whole pore must lie inside the specimen.
    pub boundary: BoundaryPolicy,
    /// Seed of the draw.
    pub seed: u64,
}

impl PoreRecipe {
    /// `spec` drawn with seed `seed` under dem-defects' default policy (overlaps allowed,
    /// centres inside).
    pub fn new(spec: PoreSpec, seed: u64) -> PoreRecipe {
        PoreRecipe { spec, overlap: OverlapPolicy::Allow, boundary: BoundaryPolicy::CentreInside, seed }
    }

    /// Draws the pores inside the specimen rectangle of `asm`.
    pub fn place(&self, asm: &Assembly) -> Result<Vec<Ellipse>, crate::StudyError> {
        let region = Rect::try_new(asm.specimen.min, asm.specimen.max)
            .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
        self.place_in(region, Placement::DEFAULT_MAX_TRIES)
            .map_err(|e| crate::StudyError::Failed(e.to_string()))
    }

    /// Draws the pores in `region`, with up to `max_tries` candidates per pore.
    pub fn place_in(&self, region: Rect, max_tries: u32) -> Result<Vec<Ellipse>, DefectError> {
        let placement = Placement::new(region)
            .with_overlap(self.overlap)
            .with_boundary(self.boundary)
            .with_max_tries(max_tries);
        place(&self.spec, &placement, self.seed)
    }
}

/// A specimen to make: its material, what to pack, and the pores to carve.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecimenRecipe {
    /// The test material, and the genesis material it is packed with if another.
    pub material: SpecimenMaterial,
    /// Geometry, resolution and seed of the packing (its `material` is replaced by the
    /// genesis material of `material`).
    pub pack: PackSpec,
    /// Pores to place and carve, if any.
    pub pores: Option<PoreRecipe>,
}

/// A specimen made by a [`SpecimenRecipe`].
#[derive(Debug, Clone)]
pub struct Specimen {
    /// The packed (and carved) specimen.
    pub assembly: Assembly,
    /// Bonds a calibrated set's larger bond gap added after packing.
    pub bonds_added: usize,
    /// The pores carved (empty without pores).
    pub pores: Vec<Ellipse>,
    /// What carving removed, if pores were carved.
    pub carve: Option<CarveReport>,
}

impl SpecimenRecipe {
    /// The intact specimen of `material` at `pack`.
    pub fn intact(material: SpecimenMaterial, pack: PackSpec) -> SpecimenRecipe {
        SpecimenRecipe { material, pack, pores: None }
    }

    /// Packs the intact specimen: returns it and the bonds a genesis material's larger bond
    /// gap added ([`SpecimenMaterial::pack`]).
    pub fn pack(&self) -> Result<(Assembly, usize), PackError> {
        self.material.pack(&self.pack)
    }

    /// Packs the specimen, then places and carves its pores.
    pub fn make(&self) -> Result<Specimen, crate::StudyError> {
        let (mut assembly, bonds_added) =
            self.pack().map_err(|e| crate::StudyError::Failed(e.to_string()))?;
        let (pores, carve) = match &self.pores {
            None => (Vec::new(), None),
            Some(recipe) => {
                let pores = recipe.place(&assembly)?;
                let report = carve_pores(&mut assembly, &pores)
                    .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
                (pores, Some(report))
            }
        };
        Ok(Specimen { assembly, bonds_added, pores, carve })
    }
}

/// Carves `pores` from the specimen: pore content measured against the specimen rectangle.
pub fn carve_pores(asm: &mut Assembly, pores: &[Ellipse]) -> Result<CarveReport, DefectError> {
    let area = asm.specimen.area();
    carve(&mut asm.world, pores, area)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recipe_packs_places_and_carves_as_the_steps_do_by_hand() {
        let pack =
            PackSpec { width: 0.4e-3, height: 0.6e-3, resolution: 4.0, seed: 5, ..PackSpec::default() };
        let pores = PoreRecipe::new(PoreSpec::new(3, 0.5, 30e-6).unwrap(), 11);
        let recipe = SpecimenRecipe {
            pores: Some(pores),
            ..SpecimenRecipe::intact(SpecimenMaterial::table2(), pack.clone())
        };
        let made = recipe.make().unwrap();
        // By hand: pack, place with the default placement, carve.
        let mut by_hand = dem_pack::pack(&pack).unwrap();
        let region = dem_defects::Rect::try_new(by_hand.specimen.min, by_hand.specimen.max).unwrap();
        let drawn = place(&pores.spec, &Placement::new(region), 11).unwrap();
        let area = by_hand.specimen.area();
        let report = carve(&mut by_hand.world, &drawn, area).unwrap();
        assert_eq!(made.pores, drawn);
        assert_eq!(made.carve, Some(report));
        assert_eq!(made.bonds_added, 0);
        assert_eq!(
            serde_json::to_string(&made.assembly.world).unwrap(),
            serde_json::to_string(&by_hand.world).unwrap()
        );
    }
}
