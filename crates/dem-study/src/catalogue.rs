//! The studies by name: the shipped study files in `studies/`, how a study file is told
//! apart (Table 1, strength, modulus) and checked, and the dispatch to its driver.

use crate::events::ObserverHandle;
use crate::{
    envelope, modulus, sensitivity, spec, strength, strength_run, table1, table4, CmdResult, StudyOptions,
};
use std::path::Path;

/// The studies available now, with one line each.
pub const STUDIES: &[(&str, &str)] = &[
    ("table1", "Table 1: E, nu, UCS, bending strength, K_IC from UCS/3PB/SENB per material set (studies/table1.json)"),
    ("table4", "Table 4: pore content p2 over pore number N and semi-minor axis b2 (Ar = 0.5)"),
    ("fig5", "Fig 5: crack maps at failure over pore content, Ar = 0.5, with the failure mode (studies/fig5.json, runs of fig11)"),
    ("fig5-shear", "Fig 5 with shear-capable bonds (studies/materials/calibrated-shear.json, cohesion 1.28 x tensile strength; studies/fig5-shear.json)"),
    ("fig7", "Fig 7: crack maps for Ar = 1, 0.5, 0.2 at N = 30, p = 0.0212, with the failure mode (studies/fig7.json)"),
    ("fig8", "Fig 8: failure-mode map over 1/Ar and p, regions A/B/C with the seed spread (studies/fig8.json)"),
    ("fig8-shear", "Fig 8 with shear-capable bonds (studies/materials/calibrated-shear.json; studies/fig8-shear.json)"),
    ("modes-blind", "Unseen full-size runs (seeds 6-9; intact, Ar = 0.5 at N = 10, 30, 50, b2 = 40 um) for the blind check of the mode readings (studies/modes-blind.json, docs/modes.md)"),
    ("modes-grid", "Failure modes of all 305 fig11 full-scale runs (Ar = 1, 0.5, 0.2) by both readings, counted in Table 5's p ranges per Ar; crack-map galleries (studies/modes-grid.json, runs of fig11)"),
    ("modes-low-p", "Failure modes of intact and low-porosity (p < 0.01) 2 x 4 mm specimens, shear-capable bonds (studies/modes-low-p.json)"),
    ("fig9", "Fig 9: stress-strain and crack-count curves per aspect ratio (studies/fig9.json, runs of fig11)"),
    ("fig11", "Fig 11: compressive strength against pore content for Ar = 1, 0.5, 0.2 (studies/fig11.json)"),
    ("fig12", "Fig 12: crack-initiation stress against pore content (studies/fig12.json, runs of fig11)"),
    ("resolution", "UCS/UCS0 at the paper's resolution F = 1 beside F = 2, Ar = 0.5, b2 = 40 um, five seeds; E and nu checked statically (`--scale paper`; studies/resolution.json, its F = 2 runs those of fig11 `full`)"),
    ("modes-sensitivity", "How the failure mode moves with settings the paper does not state: platen friction, bond cohesion, moment factor, speed, damping, resolution (studies/modes-sensitivity.json, docs/modes.md)"),
    ("envelope", "Strength envelope of the intact specimen: confined compression at sigma_3 = 0-200 MPa with servo walls, Brazilian disk, direct tension; Mohr-Coulomb and Hoek-Brown fits with the seed scatter, the mode against confinement (studies/envelope.json)"),
    ("fig13", "Fig 13: E/E0 against pore density 3p+q beside Mori-Tanaka and self-consistent (studies/fig13.json)"),
];

/// Runs one study by name (or every study for `all`).
pub fn run_named(name: &str, opts: &StudyOptions, out: &Path) -> CmdResult {
    let opts = opts.clone();
    match name {
        "all" => {
            for (study, _) in STUDIES {
                opts.observer.note(format!("== study {study}"));
                run_named(study, &opts, out)?;
            }
            Ok(())
        }
        "list" => {
            for (name, what) in STUDIES {
                opts.observer.send(crate::events::StudyEvent::Table(format!("{name:<10} {what}")));
            }
            Ok(())
        }
        "table4" => table4::run(&out.join("table4"), &opts.observer),
        // Every other study of the registry is a shipped study file.
        listed if STUDIES.iter().any(|s| s.0 == listed) => {
            run_file(&crate::project_root().join(format!("studies/{listed}.json")), &opts, out)
        }
        other if Path::new(other).is_file() => run_file(Path::new(other), &opts, out),
        other => Err(format!(
            "unknown study '{other}'; available: {}",
            STUDIES.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
        )
        .into()),
    }
}

/// A study file, parsed and checked.
#[non_exhaustive]
pub enum StudyFile {
    /// Table 1.
    Table1(table1::Table1Study),
    /// Figs 9, 11, 12.
    Strength(strength_run::StrengthStudy),
    /// Fig 13.
    Modulus(spec::ModulusStudy),
    /// The failure mode's sensitivity to unstated settings.
    Sensitivity(sensitivity::SensitivityStudy),
    /// The strength envelope: confined compression, Brazilian disk, direct tension.
    Envelope(envelope::EnvelopeStudy),
}

/// Reads and checks the study file `file` completely; its `"kind"` says what it is
/// ([`spec::StudyKind`]).
pub fn load_file(file: &Path) -> Result<StudyFile, crate::StudyError> {
    load_file_noting(file, &ObserverHandle::default())
}

/// As [`load_file`], telling `observer` of a deprecated form (a file without `"kind"`).
pub fn load_file_noting(file: &Path, observer: &ObserverHandle) -> Result<StudyFile, crate::StudyError> {
    parse_study_noting(&crate::input::read_input(file)?, file, observer)
}

/// The kind of a study file from its fields, for files without `"kind"` (deprecated):
/// `materials` is a Table 1 study, `plot` a strength study, anything else a modulus study.
fn inferred_kind(value: &serde_json::Value) -> spec::StudyKind {
    if value.get("materials").is_some() {
        spec::StudyKind::Table1
    } else if value.get("plot").is_some() {
        spec::StudyKind::Strength
    } else {
        spec::StudyKind::Modulus
    }
}

/// Parses and checks the text of a study file as [`load_file`] does; `file` names it in
/// errors, and material files it names are found relative to its folder. A file without
/// `"kind"` still loads, its kind told from its fields, with a deprecation notice.
pub fn parse_study(text: &str, file: &Path) -> Result<StudyFile, crate::StudyError> {
    parse_study_noting(text, file, &ObserverHandle::default())
}

/// As [`parse_study`], telling `observer` of a deprecated form (a file without `"kind"`).
pub fn parse_study_noting(
    text: &str,
    file: &Path,
    observer: &ObserverHandle,
) -> Result<StudyFile, crate::StudyError> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| crate::StudyError::Failed(format!("{}: not valid JSON: {e}", file.display())))?;
    let kind = match value.get("kind") {
        Some(k) => serde_json::from_value::<spec::StudyKind>(k.clone()).map_err(|e| {
            crate::StudyError::Failed(format!(
                "{}: field `kind` = {k}: {e} (allowed: \"strength\", \"modulus\", \"table1\", \"sensitivity\", \"envelope\")",
                file.display()
            ))
        })?,
        None => {
            let kind = inferred_kind(&value);
            observer.note(format!(
                "{}: no `kind` field; read as a {} study from its fields (deprecated: add \"kind\": \"{}\")",
                file.display(),
                kind.name(),
                kind.name()
            ));
            kind
        }
    };
    Ok(match kind {
        spec::StudyKind::Table1 => {
            let study: table1::Table1Study = spec::parse(text, file)?;
            study.validate(file)?;
            StudyFile::Table1(study)
        }
        spec::StudyKind::Strength => {
            let study: strength_run::StrengthStudy = spec::parse(text, file)?;
            study.validate(file)?;
            StudyFile::Strength(study)
        }
        spec::StudyKind::Modulus => {
            let study: spec::ModulusStudy = spec::parse(text, file)?;
            study.validate(file)?;
            StudyFile::Modulus(study)
        }
        spec::StudyKind::Sensitivity => {
            let study: sensitivity::SensitivityStudy = spec::parse(text, file)?;
            study.validate(file)?;
            study.base_study(file)?;
            StudyFile::Sensitivity(study)
        }
        spec::StudyKind::Envelope => {
            let study: envelope::EnvelopeStudy = spec::parse(text, file)?;
            study.validate(file)?;
            StudyFile::Envelope(study)
        }
    })
}

/// Runs the study defined by `file`, checked completely before anything is packed or run.
pub fn run_file(file: &Path, opts: &StudyOptions, out: &Path) -> CmdResult {
    let study = load_file_noting(file, &opts.observer)?;
    if opts.sets.is_some() && !matches!(study, StudyFile::Table1(_)) {
        return Err(crate::StudyError::option(
            "sets",
            file.display(),
            "only for Table 1 studies (this one has no material sets)",
        ));
    }
    if opts.tests.is_some() && !matches!(study, StudyFile::Table1(_)) {
        return Err(crate::StudyError::option(
            "tests",
            file.display(),
            "only for Table 1 studies (this one has no lab tests)",
        ));
    }
    if opts.levels.is_some() && !matches!(study, StudyFile::Sensitivity(_)) {
        return Err(crate::StudyError::option(
            "levels",
            file.display(),
            "only for sensitivity studies (this one has no levels)",
        ));
    }
    match study {
        StudyFile::Table1(mut study) => {
            let scale_sets = study.scales.get(&opts.scale).and_then(|s| s.sets.clone());
            if let Some(names) = opts.sets.as_ref().or(scale_sets.as_ref()) {
                let known: Vec<String> = study.materials.iter().map(|m| m.name.clone()).collect();
                // An old set name (`calibrated`) picks the set it now stands for.
                let names: Vec<String> = names
                    .iter()
                    .map(|n| crate::specimen_material::canonical_set_name(n).to_string())
                    .collect();
                if let Some(bad) = names.iter().find(|n| !known.contains(n)) {
                    return Err(format!(
                        "--sets: no material set '{bad}' in {} (has: {})",
                        file.display(),
                        known.join(", ")
                    )
                    .into());
                }
                study.materials.retain(|m| names.contains(&m.name));
            }
            table1::run(&study, opts, &out.join(&study.name))
        }
        StudyFile::Strength(study) => strength::run(&study, opts, file, out, &out.join(&study.name)),
        StudyFile::Modulus(study) => modulus::run(&study, opts, file, &out.join(&study.name)),
        StudyFile::Sensitivity(study) => sensitivity::run(&study, opts, file, out, &out.join(&study.name)),
        StudyFile::Envelope(study) => envelope::run(&study, opts, file, out, &out.join(&study.name)),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_shipped_study_file_is_valid() {
        let dir = crate::project_root().join("studies");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "json") {
                if let Err(e) = crate::catalogue::load_file(&path) {
                    panic!("{e}");
                }
                // Listed, so that `cargo xtask study list` and `all` know it.
                let stem = path.file_stem().and_then(|s| s.to_str()).unwrap();
                assert!(crate::catalogue::STUDIES.iter().any(|s| s.0 == stem), "{stem} is not in STUDIES");
                n += 1;
            }
        }
        assert!(n >= 5, "found {n} study files");
    }

    #[test]
    fn a_study_file_says_its_kind_and_one_without_it_still_loads() {
        let file = crate::project_root().join("studies/fig11.json");
        let text = std::fs::read_to_string(&file).unwrap();
        let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(value["kind"], "strength");
        // Every shipped file says its kind.
        for (name, _) in super::STUDIES.iter().filter(|s| s.0 != "table4") {
            let path = crate::project_root().join(format!("studies/{name}.json"));
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            assert!(v["kind"].is_string(), "{name} has no kind");
        }
        // Without it: the old inference.
        value.as_object_mut().unwrap().remove("kind");
        assert!(matches!(super::parse_study(&value.to_string(), &file), Ok(super::StudyFile::Strength(_))));
        // A wrong kind is refused, naming the field and the allowed kinds.
        value["kind"] = serde_json::Value::String("elastic".into());
        let e = super::parse_study(&value.to_string(), &file).err().expect("refused").to_string();
        assert!(e.contains("field `kind`") && e.contains("\"modulus\""), "{e}");
        // A kind that does not fit the fields: the fields are checked as that kind.
        value["kind"] = serde_json::Value::String("modulus".into());
        let e = super::parse_study(&value.to_string(), &file).err().expect("refused").to_string();
        assert!(e.contains("unknown field"), "{e}");
    }

    #[test]
    fn a_material_path_to_a_device_or_a_huge_file_is_refused_before_reading() {
        // A study naming /dev/zero as its material made the loader read without end.
        let file = crate::project_root().join("studies/fig11.json");
        let text = std::fs::read_to_string(&file).unwrap();
        let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
        value["material"] = serde_json::Value::String("/dev/zero".into());
        let e = super::parse_study(&value.to_string(), &file).err().expect("refused").to_string();
        assert!(
            e.contains("field `material`") && e.contains("/dev/zero") && e.contains("not a regular file"),
            "{e}"
        );
        let big = std::env::temp_dir().join(format!("dem-study-big-{}.json", std::process::id()));
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(crate::input::MAX_INPUT_BYTES + 1).unwrap();
        let e = super::load_file(&big).err().expect("refused").to_string();
        assert!(e.contains("at most") && e.contains(&big.display().to_string()), "{e}");
        std::fs::remove_file(&big).ok();
    }
}
