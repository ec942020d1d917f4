//! The material of a pore study (`"material"` in the study file): Table 2 when absent, else
//! a named set or a file, read as `cargo xtask lab --material` reads it. A set measured on
//! specimens packed with another material (a calibration) packs with that genesis material
//! and then gives the specimen the set's parameters, as the lab and the calibration do.

use dem_core::Material;
use dem_pack::{Assembly, PackSpec};
use serde::Serialize;
use std::path::Path;

/// A pore study's material, resolved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StudyMaterial {
    /// The micro-parameters of the tests.
    pub material: Material,
    /// The material the specimens are packed and bonded with, if not `material`.
    pub genesis: Option<Material>,
}

impl StudyMaterial {
    /// Resolves the `material` field of the study file `file`: `table2`, `calibrated`, or the
    /// path of a `Material` or material-set JSON file, relative to the study file's folder
    /// first, then as `cargo xtask lab --material` takes it. `None` (and Table 2
    /// itself) is `None`: Table 2, so that the studies without the field keep their
    /// fingerprints and caches.
    pub fn resolve(name: Option<&str>, file: &Path) -> Result<Option<StudyMaterial>, String> {
        let Some(name) = name else { return Ok(None) };
        let beside =
            file.parent().map(|d| d.join(name)).filter(|p| Path::new(name).is_relative() && p.is_file());
        let spelled = beside.as_ref().and_then(|p| p.to_str()).unwrap_or(name);
        let (material, genesis) = crate::lab::material(spelled).map_err(|e| {
            format!(
                "{}: field `material`: {e} (allowed: \"table2\", \"calibrated\" or the path of a Material or material-set JSON file)",
                file.display()
            )
        })?;
        // Table 2 itself is the default: same runs, same cache.
        Ok((material != Material::table2() || genesis.is_some())
            .then_some(StudyMaterial { material, genesis }))
    }

    /// The fingerprint of a pore study's run cache over `settings` and this material; Table 2
    /// (`None`) leaves it that of `settings` alone, as before studies had a material.
    pub fn cache_fingerprint<T: Serialize>(this: Option<&StudyMaterial>, settings: &T) -> String {
        match this {
            None => super::runner::fingerprint(settings),
            Some(m) => super::runner::fingerprint(&(settings, m)),
        }
    }

    /// The packing settings of a specimen of this material: packed and bonded with the
    /// genesis material if there is one.
    pub fn pack_spec(this: Option<&StudyMaterial>, spec: PackSpec) -> PackSpec {
        match this {
            None => spec,
            Some(m) => PackSpec { material: m.genesis.unwrap_or(m.material), ..spec },
        }
    }

    /// Gives a specimen packed with [`StudyMaterial::pack_spec`] the set's parameters (a
    /// no-op without a genesis material); returns the bonds added by a larger bond gap.
    pub fn apply(this: Option<&StudyMaterial>, asm: &mut Assembly) -> Result<usize, String> {
        match this {
            Some(StudyMaterial { material, genesis: Some(_) }) => {
                asm.apply_material(*material).map_err(|e| e.to_string())
            }
            _ => Ok(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_is_table2_and_named_sets_carry_their_genesis() {
        let file = crate::project_root().join("studies/fig11.json");
        assert_eq!(StudyMaterial::resolve(None, &file).unwrap(), None);
        assert_eq!(StudyMaterial::resolve(Some("table2"), &file).unwrap(), None);
        let cal = StudyMaterial::resolve(Some("calibrated"), &file).unwrap().unwrap();
        assert_eq!(cal.genesis, Some(Material::table2()));
        assert_ne!(cal.material, Material::table2());
        // A path relative to the study file's folder.
        let beside = StudyMaterial::resolve(Some("materials/calibrated.json"), &file).unwrap();
        assert_eq!(beside, Some(cal));
        let spec = StudyMaterial::pack_spec(Some(&cal), PackSpec::default());
        assert_eq!(spec.material, Material::table2());
        let settings = ("settings", 1);
        assert_eq!(
            StudyMaterial::cache_fingerprint(None, &settings),
            super::super::runner::fingerprint(&settings)
        );
        assert_ne!(
            StudyMaterial::cache_fingerprint(Some(&cal), &settings),
            StudyMaterial::cache_fingerprint(None, &settings)
        );
    }

    #[test]
    fn a_bad_material_names_the_field_and_the_file() {
        let file = crate::project_root().join("studies/fig11.json");
        let e = StudyMaterial::resolve(Some("no-such-material.json"), &file).unwrap_err();
        assert!(e.contains("fig11.json") && e.contains("field `material`"), "{e}");
        assert!(e.contains("no-such-material.json"), "{e}");
    }
}
