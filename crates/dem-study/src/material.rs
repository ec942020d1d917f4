//! The material of a pore study (`"material"` in the study file): Table 2 when absent, else
//! a named set or a file, read as `cargo xtask lab --material` reads it. A set measured on
//! specimens packed with another material (a calibration) packs with that genesis material
//! and then gives the specimen the set's parameters, as the lab and the calibration do.

use crate::specimen_material::SpecimenMaterial;
use dem_core::Material;
use serde::Serialize;
use std::path::Path;

/// Resolves the `material` field of the study file `file`: `table2`, a shipped set, or the
/// path of a `Material` or material-set JSON file, relative to the study file's folder
/// first, then as `cargo xtask lab --material` takes it ([`SpecimenMaterial::named`]). `None`
/// (and Table 2 itself) is `None`: Table 2, so that the studies without the field keep their
/// fingerprints and caches.
pub fn resolve(name: Option<&str>, file: &Path) -> Result<Option<SpecimenMaterial>, crate::StudyError> {
    let Some(name) = name else { return Ok(None) };
    let beside = file.parent().map(|d| d.join(name)).filter(|p| Path::new(name).is_relative() && p.is_file());
    let spelled = beside.as_ref().and_then(|p| p.to_str()).unwrap_or(name);
    let m = SpecimenMaterial::named(spelled).map_err(|e| {
        crate::StudyError::Failed(format!(
            "{}: field `material`: {e} (allowed: \"table2\", a shipped set such as \"calibrated-f2\" or the path of a Material or material-set JSON file)",
            file.display()
        ))
    })?;
    // Table 2 itself is the default: same runs, same cache.
    Ok((m.material != Material::table2() || m.genesis.is_some()).then_some(m))
}

/// The fingerprint of a pore study's run cache over `settings` and its material; Table 2
/// (`None`) leaves it that of `settings` alone, as before studies had a material.
pub fn cache_fingerprint<T: Serialize>(material: Option<&SpecimenMaterial>, settings: &T) -> String {
    cache_fingerprint_at(material, settings, crate::fingerprint::RESULTS_REVISION)
}

/// [`cache_fingerprint`] under results revision `revision` (for older committed records).
pub fn cache_fingerprint_at<T: Serialize>(
    material: Option<&SpecimenMaterial>,
    settings: &T,
    revision: u32,
) -> String {
    match material {
        None => crate::fingerprint::fingerprint_at(settings, revision),
        Some(m) => crate::fingerprint::fingerprint_at(&(settings, m), revision),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_is_table2_and_named_sets_carry_their_genesis() {
        let file = crate::project_root().join("studies/fig11.json");
        assert_eq!(resolve(None, &file).unwrap(), None);
        assert_eq!(resolve(Some("table2"), &file).unwrap(), None);
        let cal = resolve(Some("calibrated"), &file).unwrap().unwrap();
        assert_eq!(cal.genesis, Some(Material::table2()));
        assert_ne!(cal.material, Material::table2());
        // A path relative to the study file's folder.
        let beside = resolve(Some("materials/calibrated-f2.json"), &file).unwrap();
        assert_eq!(beside, Some(cal));
        assert_eq!(cal.pack_material(), Material::table2());
        let settings = ("settings", 1);
        assert_eq!(cache_fingerprint(None, &settings), crate::fingerprint::fingerprint(&settings));
        assert_ne!(cache_fingerprint(Some(&cal), &settings), cache_fingerprint(None, &settings));
        // The cached runs of the studies with a material are keyed by this form: a change
        // to it would orphan them.
        #[derive(Serialize)]
        struct Form {
            material: Material,
            genesis: Option<Material>,
        }
        let form = Form { material: cal.material, genesis: cal.genesis };
        assert_eq!(
            cache_fingerprint(Some(&cal), &settings),
            crate::fingerprint::fingerprint(&(settings, form))
        );
    }

    #[test]
    fn a_bad_material_names_the_field_and_the_file() {
        let file = crate::project_root().join("studies/fig11.json");
        let e = resolve(Some("no-such-material.json"), &file).unwrap_err().to_string();
        assert!(e.contains("fig11.json") && e.contains("field `material`"), "{e}");
        assert!(e.contains("no-such-material.json"), "{e}");
    }
}
