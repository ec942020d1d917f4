//! The material of a specimen: the micro-parameters of its tests and, for a set measured on
//! specimens packed with another material (a calibration), that genesis material. The one
//! place that reads `--material` / `"material"` and packs such a specimen, for the lab, the
//! calibration, Table 1 and the pore studies alike.

use dem_core::Material;
use dem_pack::{pack, Assembly, PackError, PackSpec};
use serde::Deserialize;
use serde::Serialize;
use std::path::Path;

/// A named material set: a study file's `materials` entry, a shipped
/// `studies/materials/*.json` file or a calibration's `set.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSet {
    /// Short name (file-name safe).
    pub name: String,
    /// What it is.
    pub note: String,
    /// The micro-parameters.
    pub material: Material,
    /// Pack with this material instead, then give the specimens `material` (keeping their
    /// strains, bonding the further pairs a larger gap reaches): how a calibration measured it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub genesis: Option<Material>,
}

/// The project's calibrated material set, fitted at F = 2 and checked at F = 1
/// (`studies/materials/calibrated-f2.json`; `calibrated` is its alias, [`SET_ALIASES`]).
pub const CALIBRATED_F2: &str = "studies/materials/calibrated-f2.json";

/// The calibrated material set's file.
#[deprecated(
    since = "0.6.0",
    note = "`calibrated.json` was the same set as `calibrated-f2.json` under a second name; use CALIBRATED_F2"
)]
pub const CALIBRATED: &str = CALIBRATED_F2;

/// Old names of the shipped sets and the set each now names: `calibrated` had the same
/// parameters as `calibrated-f2` (fitted at F = 2), so it is kept only as an alias of it.
pub const SET_ALIASES: [(&str, &str); 1] = [("calibrated", "calibrated-f2")];

/// The shipped set's one name for `name`: the set an alias stands for, else `name` itself.
pub fn canonical_set_name(name: &str) -> &str {
    SET_ALIASES.iter().find(|(alias, _)| *alias == name).map_or(name, |(_, set)| set)
}

/// The folder of the shipped material sets, relative to the project root: each
/// `<name>.json` in it is the set `<name>` ([`SpecimenMaterial::named`]).
pub const SHIPPED_DIR: &str = "studies/materials";

/// The shipped material sets by name, compiled in (the files of [`SHIPPED_DIR`], sorted), so
/// that a name resolves without the checkout: in an installed Python package, say. A test
/// keeps the list equal to the folder.
pub const SHIPPED_SETS: [(&str, &str); 3] = [
    ("calibrated-f2", include_str!("../../../studies/materials/calibrated-f2.json")),
    ("calibrated-f4", include_str!("../../../studies/materials/calibrated-f4.json")),
    ("calibrated-shear", include_str!("../../../studies/materials/calibrated-shear.json")),
];

/// The names of the shipped material sets, sorted ([`SHIPPED_SETS`]).
pub fn shipped_sets() -> Vec<String> {
    SHIPPED_SETS.iter().map(|(name, _)| name.to_string()).collect()
}

/// A specimen's micro-parameters and the material it is packed and bonded with.
///
/// The serialized form (`material`, `genesis`) is part of the pore studies' cache
/// fingerprints: keep the field names and their order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpecimenMaterial {
    /// The micro-parameters of the tests.
    pub material: Material,
    /// The material the specimen is packed and bonded with, if not `material`; the specimen
    /// is then given `material` keeping its strains (`Assembly::apply_material`).
    pub genesis: Option<Material>,
}

impl SpecimenMaterial {
    /// Table 2, packed with itself.
    pub fn table2() -> SpecimenMaterial {
        SpecimenMaterial { material: Material::table2(), genesis: None }
    }

    /// Reads a material the way `--material` takes it: `table2`, the name of a shipped set
    /// ([`shipped_sets`]: `calibrated-f2`, `calibrated-f4`, ..., each with its genesis; an
    /// old name of [`SET_ALIASES`] reads the set it stands for), or the
    /// path of a JSON file holding a `Material` or a material set (the `set.json` of
    /// `cargo xtask calibrate`). A relative path that does not exist from here is read from
    /// the workspace root. An unknown bare name lists the known sets. Every material is
    /// validated.
    pub fn named(name: &str) -> Result<SpecimenMaterial, crate::StudyError> {
        let name = canonical_set_name(name);
        let shipped = shipped_sets();
        let (text, path) = match name {
            "table2" => return Ok(SpecimenMaterial::table2()),
            set if shipped.iter().any(|s| s == set) => {
                let text = SHIPPED_SETS.iter().find(|(n, _)| *n == set).map(|(_, t)| t.to_string());
                (text.ok_or_else(|| crate::StudyError::from(set)), format!("{SHIPPED_DIR}/{set}.json"))
            }
            // A bare word that names no shipped set and no file: say which sets exist.
            word if !word.contains(['/', '\\', '.']) && !Path::new(word).exists() => {
                return Err(format!(
                    "unknown material set {word:?}: the named sets are table2, {} (studies/materials/; \
                     also {}), or give the path of a Material or material-set JSON file",
                    shipped.join(", "),
                    SET_ALIASES.iter().map(|(a, s)| format!("{a} for {s}")).collect::<Vec<_>>().join(", ")
                )
                .into());
            }
            path => {
                let root = crate::project_root().join(path);
                let path = if Path::new(path).is_relative() && !Path::new(path).exists() && root.exists() {
                    root.to_str().unwrap_or(path).to_string()
                } else {
                    path.to_string()
                };
                (crate::input::read_input(Path::new(&path)), path)
            }
        };
        let text = text?;
        let set = |s: MaterialSet| SpecimenMaterial { material: s.material, genesis: s.genesis };
        let this = if shipped.iter().any(|s| s == name) {
            serde_json::from_str::<MaterialSet>(&text)
                .map(set)
                .map_err(|e| crate::StudyError::Failed(format!("{path}: {e}")))?
        } else {
            match serde_json::from_str::<Material>(&text) {
                Ok(material) => SpecimenMaterial { material, genesis: None },
                Err(as_material) => serde_json::from_str::<MaterialSet>(&text).map(set).map_err(|_| {
                    format!(
                        "{path}: neither a Material nor a material set (name, note, material, genesis): \
                         {as_material}"
                    )
                })?,
            }
        };
        for m in std::iter::once(&this.material).chain(this.genesis.as_ref()) {
            m.validate().map_err(|e| crate::StudyError::Failed(format!("{path}: {e}")))?;
        }
        Ok(this)
    }

    /// The material the specimen is packed and bonded with.
    pub fn pack_material(&self) -> Material {
        self.genesis.unwrap_or(self.material)
    }

    /// Packs the specimen of `spec` (whose `material` is replaced by [`Self::pack_material`])
    /// and, with a genesis material, gives it `material`; returns the assembly and the bonds
    /// a larger bond gap added. The error is dem-pack's, so that a caller can tell bad
    /// input from a genesis that failed.
    pub fn pack(&self, spec: &PackSpec) -> Result<(Assembly, usize), PackError> {
        let spec = PackSpec { material: self.pack_material(), ..spec.clone() };
        let mut asm = pack(&spec)?;
        let added = match self.genesis {
            Some(_) => asm.apply_material(self.material)?,
            None => 0,
        };
        Ok((asm, added))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_materials_carry_their_genesis_and_bad_files_name_themselves() {
        assert_eq!(SpecimenMaterial::named("table2").unwrap(), SpecimenMaterial::table2());
        let cal = SpecimenMaterial::named("calibrated").unwrap();
        assert_eq!(cal.genesis, Some(Material::table2()));
        assert_eq!(cal.pack_material(), Material::table2());
        assert_eq!(SpecimenMaterial::named(CALIBRATED_F2).unwrap(), cal);
        assert_eq!(SpecimenMaterial::named("calibrated-f2").unwrap(), cal, "the alias reads its set");
        let e = SpecimenMaterial::named("no-such-material.json").unwrap_err().to_string();
        assert!(e.contains("no-such-material.json"), "{e}");
        let e = SpecimenMaterial::named("Cargo.toml").unwrap_err().to_string();
        assert!(e.contains("neither a Material nor a material set"), "{e}");
    }

    #[test]
    fn the_compiled_in_sets_are_the_files_of_the_materials_folder() {
        let mut files: Vec<(String, String)> = std::fs::read_dir(crate::project_root().join(SHIPPED_DIR))
            .unwrap()
            .filter_map(|e| {
                let path = e.ok()?.path();
                let name = path.file_name()?.to_str()?.strip_suffix(".json")?.to_string();
                Some((name, std::fs::read_to_string(&path).ok()?))
            })
            .collect();
        files.sort();
        let compiled: Vec<(String, String)> =
            SHIPPED_SETS.iter().map(|(n, t)| (n.to_string(), t.to_string())).collect();
        assert_eq!(compiled, files, "add the new set of studies/materials/ to SHIPPED_SETS");
    }

    #[test]
    fn every_shipped_set_resolves_by_name_and_an_unknown_name_lists_them() {
        let sets = shipped_sets();
        assert!(sets.iter().any(|s| s == "calibrated-f2"), "{sets:?}");
        for set in &sets {
            let by_name = SpecimenMaterial::named(set).unwrap();
            let by_path = SpecimenMaterial::named(&format!("{SHIPPED_DIR}/{set}.json")).unwrap();
            assert_eq!(by_name, by_path, "{set}");
        }
        let e = SpecimenMaterial::named("nonsense").unwrap_err().to_string();
        assert!(
            e.contains("\"nonsense\"")
                && e.contains("table2, calibrated-f2,")
                && e.contains("calibrated for calibrated-f2"),
            "{e}"
        );
    }

    #[test]
    fn packing_with_a_genesis_gives_the_specimen_the_set_material() {
        let spec =
            PackSpec { width: 0.3e-3, height: 0.3e-3, resolution: 4.0, seed: 3, ..PackSpec::default() };
        let cal = SpecimenMaterial::named("calibrated").unwrap();
        let (with_set, _) = cal.pack(&spec).unwrap();
        let (plain, added) = SpecimenMaterial::table2().pack(&spec).unwrap();
        assert_eq!(added, 0);
        // The world holds the bond gap scaled by the resolution; the rest as given.
        assert_eq!(plain.world.material().bond, Material::table2().bond);
        assert_eq!(with_set.world.material().bond, cal.material.bond);
        assert_eq!(with_set.world.material().contact, cal.material.contact);
        // Same disks: the genesis packed both.
        assert_eq!(with_set.world.particles().len(), plain.world.particles().len());
        // By hand: pack with the genesis material, then give the specimen the set's.
        let mut by_hand = pack(&PackSpec { material: Material::table2(), ..spec.clone() }).unwrap();
        by_hand.apply_material(cal.material).unwrap();
        assert_eq!(
            serde_json::to_string(&with_set.world).unwrap(),
            serde_json::to_string(&by_hand.world).unwrap()
        );
    }
}
