//! Study `table1`: the paper's Table 1 from virtual tests. For each material set of the study
//! file and each seed: a UCS test on the 2 x 4 mm specimen (E, nu, UCS), a three-point bending
//! test on the 3.6 x 0.75 mm beam (bending strength) and a SENB test on the same beam with the
//! 0.375 mm notch (K_IC). Mean and s.d. over seeds beside the paper's DEM column.

pub mod table;

use crate::fingerprint::{fingerprint, fingerprint_at};
use crate::recipe::SpecimenRecipe;
use crate::records::Records;
use crate::run_file::write_text;
use crate::runner::{run_jobs_recorded, Job};
use crate::specimen_material::{MaterialSet, SpecimenMaterial};
use crate::stats::mean_sd;
use crate::test_kind::TestKind;
use crate::StudyOptions;
use dem_core::Material;
use dem_pack::PackSpec;
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::bending::{run_bend, BendConfig, NotchShape};
use dem_tests::loading::AdaptiveLoading;
use dem_tests::modes::{analyse, FailureMode, ModeConfig};
use dem_tests::ucs::{run_ucs, UcsConfig};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Resolution and seeds of a scale.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1Scale {
    /// Coarsening F (radii multiplied by F); `coarsening` or `resolution` in the file.
    #[serde(alias = "coarsening")]
    pub resolution: f64,
    /// Seeds.
    pub seeds: Vec<u64>,
    /// Keep every finished run as a committed record (`studies/results/table1-<scale>-<fp>/`),
    /// as the pore studies' `full` scale does, so that the table redraws on a fresh clone.
    /// Left out of the fingerprints: it says where runs are kept, not what they compute.
    #[serde(default, skip_serializing)]
    pub records: bool,
    /// The material sets this scale runs unless `--sets` names others (absent: all). Left
    /// out of the fingerprints: it picks runs, it does not change them.
    #[serde(default, skip_serializing)]
    pub sets: Option<Vec<String>>,
}

/// Loading speeds.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UcsSpeed {
    /// Platen speed (m/s each).
    pub platen_speed: f64,
    /// Platen speed multiplier until the first bond break (`dem_tests::loading`); absent:
    /// that of `AdaptiveLoading::RECOMMENDED`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_factor: Option<f64>,
}

impl UcsSpeed {
    /// The UCS settings at this speed (defaults for the rest).
    pub fn config(&self) -> UcsConfig {
        UcsConfig {
            platen_speed: self.platen_speed,
            adaptive: AdaptiveLoading::RECOMMENDED.with_elastic_factor(self.elastic_factor),
            ..UcsConfig::default()
        }
    }
}

/// Loading speed of the bending tests.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BendSpeed {
    /// Pin speed (m/s).
    pub pin_speed: f64,
    /// Pin speed multiplier until the first bond break (`dem_tests::loading`); absent: that of
    /// `AdaptiveLoading::RECOMMENDED_BENDING`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_factor: Option<f64>,
}

impl BendSpeed {
    /// The settings of a bending test at this speed, from `base` (3PB or SENB).
    pub fn config(&self, base: BendConfig) -> BendConfig {
        BendConfig {
            pin_speed: self.pin_speed,
            adaptive: AdaptiveLoading::RECOMMENDED_BENDING.with_elastic_factor(self.elastic_factor),
            ..base
        }
    }
}

/// The study file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table1Study {
    /// The study kind (`"kind"` in the file); absent in files written before it was
    /// required, whose kind is told from their fields.
    #[serde(default, skip_serializing)]
    pub kind: Option<crate::spec::StudyKind>,
    /// Study name.
    pub name: String,
    /// Title.
    pub title: String,
    /// Scales.
    pub scales: BTreeMap<String, Table1Scale>,
    /// Material sets.
    pub materials: Vec<MaterialSet>,
    /// UCS settings.
    pub ucs: UcsSpeed,
    /// Bending settings.
    pub bending: BendSpeed,
    /// The paper's DEM column (for the comparison).
    pub paper: BTreeMap<String, f64>,
}

impl Table1Study {
    /// Checks the whole file; the error names the file and every bad field.
    pub fn validate(&self, file: &Path) -> Result<(), crate::StudyError> {
        let mut p = crate::spec::Problems::default();
        p.check(!self.scales.is_empty(), "scales", "{}", "at least one scale");
        for (name, s) in &self.scales {
            let f = s.resolution;
            p.check(f.is_finite() && f > 0.0, &format!("scales.{name}.resolution"), f, "> 0");
            p.check(!s.seeds.is_empty(), &format!("scales.{name}.seeds"), "[]", "at least one seed");
            for set in s.sets.iter().flatten() {
                p.check(
                    self.materials.iter().any(|m| &m.name == set),
                    &format!("scales.{name}.sets"),
                    set,
                    "names of the file's material sets",
                );
            }
        }
        p.check(!self.materials.is_empty(), "materials", "[]", "at least one material set");
        for (k, m) in self.materials.iter().enumerate() {
            if let Err(e) = m.material.validate() {
                p.0.push(format!("field `materials[{k}].material` ({}): {e}", m.name));
            }
            if let Some(Err(e)) = m.genesis.map(|g| g.validate()) {
                p.0.push(format!("field `materials[{k}].genesis` ({}): {e}", m.name));
            }
        }
        let (u, b) = (self.ucs.platen_speed, self.bending.pin_speed);
        p.check(u.is_finite() && u > 0.0, "ucs.platen_speed", u, "> 0 m/s");
        p.check(b.is_finite() && b > 0.0, "bending.pin_speed", b, "> 0 m/s");
        for (field, factor) in [
            ("ucs.elastic_factor", self.ucs.elastic_factor),
            ("bending.elastic_factor", self.bending.elastic_factor),
        ] {
            if let Some(f) = factor {
                p.check((1.0..=100.0).contains(&f), field, f, "in [1, 100]");
            }
        }
        p.into_result(file)
    }
}

/// One test's figures.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Table1Run {
    /// Material set name.
    pub material: String,
    /// Seed.
    pub seed: u64,
    /// The test (`ucs`, `3pb`, `senb` or `senb-crack` in the file).
    pub test: TestKind,
    /// Properties by key (`E_GPa`, `nu`, `UCS_MPa`, `bending_MPa`, `KIC_MPa_sqrt_m`, ...).
    pub values: BTreeMap<String, f64>,
    /// Stress-strain curve of a UCS run (strain, MPa), thinned.
    pub curve: Vec<(f64, f64)>,
    /// Particles, steps, seconds.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Failure mode of a UCS run (`dem_tests::modes`, docs/modes.md); its axial fraction is
    /// in `values` as `axial_fraction`.
    #[serde(default)]
    pub mode: Option<FailureMode>,
}

/// One lab test of material set `set` on a specimen of seed `seed` at resolution `f`, with the study's loading speeds. The specimen is packed and bonded with
/// `genesis` if given (then given `set`'s material keeping its strains, see
/// `World::set_material_keeping_strains`), else with `set`'s material.
#[allow(clippy::too_many_arguments)]
pub fn one(
    set: &MaterialSet,
    seed: u64,
    test: TestKind,
    f: f64,
    ucs: UcsSpeed,
    bending: BendSpeed,
    genesis: Option<Material>,
) -> Result<Table1Run, crate::StudyError> {
    let base = if test == TestKind::Ucs { PackSpec::default() } else { PackSpec::beam() };
    let spec = PackSpec { resolution: f, seed, ..base };
    let (specimen, _) = SpecimenRecipe::intact(SpecimenMaterial { material: set.material, genesis }, spec)
        .pack()
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", set.name)))?;
    let mut values = BTreeMap::new();
    let mut mode = None;
    let (particles, steps, seconds, curve) = match test {
        TestKind::Ucs => {
            let cfg = ucs.config();
            let r = run_ucs(&specimen, &cfg).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            let p = r.properties;
            if let Some(e) = p.youngs_modulus {
                values.insert("E_GPa".into(), e / 1e9);
            }
            if let Some(nu) = p.poisson_ratio {
                values.insert("nu".into(), nu);
            }
            values.insert("UCS_MPa".into(), p.peak_stress / 1e6);
            values.insert("strain_at_peak".into(), p.strain_at_peak);
            if let Some(s) = p.crack_initiation_stress {
                values.insert("sigma_ci_MPa".into(), s / 1e6);
            }
            let (t, s) = r.samples.last().map(|s| (s.cracks_tensile, s.cracks_shear)).unwrap_or((0, 0));
            values.insert("cracks_tensile".into(), t as f64);
            values.insert("cracks_shear".into(), s as f64);
            let mean_radius = specimen.world.particles().mean_radius();
            let a = analyse(&r.cracks, &specimen.specimen, &[], mean_radius, &ModeConfig::default())
                .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            if let Some(f) = a.features.axial_fraction {
                values.insert("axial_fraction".into(), f);
            }
            mode = Some(a.mode);
            let every = (r.samples.len() / 200).max(1);
            let curve =
                r.samples.iter().step_by(every).map(|s| (s.axial_strain, s.axial_stress / 1e6)).collect();
            (r.particles, r.steps, r.seconds, curve)
        }
        TestKind::ThreePointBending | TestKind::Senb | TestKind::SharpSenb => {
            let base = match test {
                TestKind::Senb => BendConfig::senb(),
                TestKind::SharpSenb => BendConfig { notch_shape: NotchShape::Crack, ..BendConfig::senb() },
                _ => BendConfig::default(),
            };
            let cfg = bending.config(base);
            let r = run_bend(&specimen, &cfg).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            if test == TestKind::Senb {
                values.insert("KIC_MPa_sqrt_m".into(), r.fracture_toughness.unwrap_or(f64::NAN) / 1e6);
            } else if test == TestKind::SharpSenb {
                values.insert("KIC_sharp_MPa_sqrt_m".into(), r.fracture_toughness.unwrap_or(f64::NAN) / 1e6);
            } else {
                values.insert("bending_MPa".into(), r.bending_strength / 1e6);
            }
            (r.particles, r.steps, r.seconds, Vec::new())
        }
    };
    Ok(Table1Run { material: set.name.clone(), seed, test, values, curve, mode, particles, steps, seconds })
}

/// The tests to run: all of [`TestKind::ALL`], or those in `only`, in the order of
/// [`TestKind::ALL`].
pub(crate) fn selected_tests(only: Option<&[TestKind]>) -> Result<Vec<TestKind>, crate::StudyError> {
    let Some(chosen) = only else { return Ok(TestKind::ALL.to_vec()) };
    if chosen.is_empty() {
        return Err(crate::StudyError::option(
            "tests",
            "none",
            format!("at least one of {}", TestKind::names()),
        ));
    }
    Ok(TestKind::ALL.into_iter().filter(|t| chosen.contains(t)).collect())
}

/// Run-id suffix of a test's set-up revision: bending runs carry
/// [`dem_tests::bending::SETUP_REVISION`] (`-b5`) and UCS runs, from revision 2 on,
/// [`dem_tests::ucs::SETUP_REVISION`] (`-u2`), so a changed beam set-up recomputes the
/// bending runs of a cache and keeps its UCS runs, and the other way round.
pub fn setup_tag(test: TestKind) -> String {
    match test {
        TestKind::ThreePointBending | TestKind::Senb | TestKind::SharpSenb => {
            format!("-b{}", dem_tests::bending::SETUP_REVISION)
        }
        TestKind::Ucs if dem_tests::ucs::SETUP_REVISION > 1 => {
            format!("-u{}", dem_tests::ucs::SETUP_REVISION)
        }
        TestKind::Ucs => String::new(),
    }
}

/// Expected relative cost of one lab test at resolution `f`: the UCS specimen or the beam,
/// loaded to about the same strain.
pub fn test_cost(test: TestKind, f: f64) -> f64 {
    let spec = if test == TestKind::Ucs { PackSpec::default() } else { PackSpec::beam() };
    crate::cost::run_cost(spec.width * spec.height, spec.height.max(spec.width) * 3e-3, f)
}

/// Runs the study into `dir`.
pub fn run(study: &Table1Study, opts: &StudyOptions, dir: &Path) -> Result<(), crate::StudyError> {
    let scale = study
        .scales
        .get(&opts.scale)
        .ok_or_else(|| crate::StudyError::Failed(format!("study table1 has no scale '{}'", opts.scale)))?;
    let seeds: Vec<u64> = match opts.seeds {
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    for m in &study.materials {
        m.material
            .validate()
            .map_err(|e| crate::StudyError::Failed(format!("material set '{}': {e}", m.name)))?;
    }
    let tests = selected_tests(opts.tests.as_deref())?;
    // Each run's id carries a fingerprint of its material set, and the cache directory one of
    // the settings shared by all sets: a changed or added set recomputes only its own runs.
    let mut jobs = Vec::new();
    for set in &study.materials {
        let set_fp = fingerprint(&(set.material, set.genesis));
        for &seed in &seeds {
            for &test in &tests {
                let (set, s, f) = (set.clone(), study.clone(), scale.resolution);
                jobs.push(Job {
                    id: format!("{}-{}-s{seed}-{test}{}", set.name, &set_fp[..8], setup_tag(test)),
                    cost: test_cost(test, f),
                    work: Box::new(move || one(&set, seed, test, f, s.ucs, s.bending, set.genesis)),
                });
            }
        }
    }
    opts.observer.note(format!(
        "study table1 at scale '{}' (resolution {}): {} material set(s) x {} seed(s) x {} tests",
        opts.scale,
        scale.resolution,
        study.materials.len(),
        seeds.len(),
        tests.len()
    ));
    let settings = (scale, &study.ucs, &study.bending);
    let fp = fingerprint(&settings);
    let records = scale.records.then(|| {
        Records::new(
            &opts.records,
            &format!("table1-{}", opts.scale),
            |rev| fingerprint_at(&settings, rev),
            &opts.accept_revisions,
            Table1Run::clone,
        )
    });
    let results =
        run_jobs_recorded(&dir.join(format!("cache-{}-{fp}", opts.scale)), jobs, opts, records.as_ref())?;
    let failed: Vec<String> = results.iter().filter(|r| r.1.is_err()).map(|r| r.0.clone()).collect();
    let provenance = records.as_ref().map(|r| r.provenance(results.iter().map(|x| x.0.as_str())));
    let runs: Vec<Table1Run> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    if !opts.summarises() {
        return crate::runner::shard_outcome(&failed, failed.len() + runs.len());
    }
    let keys = ["E_GPa", "nu", "UCS_MPa", "bending_MPa", "KIC_MPa_sqrt_m", "KIC_sharp_MPa_sqrt_m"];
    let mut sets = serde_json::Map::new();
    for m in &study.materials {
        let mut props = serde_json::Map::new();
        for key in keys {
            let v: Vec<f64> = runs
                .iter()
                .filter(|r| r.material == m.name)
                .filter_map(|r| r.values.get(key).copied())
                .collect();
            if v.is_empty() {
                continue;
            }
            let (mean, sd) = mean_sd(&v);
            props.insert(key.into(), serde_json::json!({"mean": mean, "sd": sd, "seeds": v.len()}));
        }
        // Failure modes of the intact UCS specimens: counts per mode.
        let mut modes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in runs.iter().filter(|r| r.material == m.name) {
            if let Some(mode) = r.mode {
                *modes.entry(mode.label()).or_default() += 1;
            }
        }
        if !modes.is_empty() {
            props.insert("ucs_failure_modes".into(), serde_json::json!(modes));
        }
        sets.insert(m.name.clone(), serde_json::Value::Object(props));
    }
    let table = table::markdown(study, &runs, provenance.as_ref());
    write_text(&dir.join("table1-seeds.md"), &table::by_seed(study, &runs))?;
    let summary = serde_json::json!({
        "study": study.name, "scale": opts.scale, "resolution": scale.resolution, "seeds": seeds,
        "material_sets": sets, "paper": study.paper, "records": provenance,
    });
    crate::provenance::write_summary(dir, summary)?;
    write_text(&dir.join("table1.md"), &table)?;
    opts.observer.send(crate::events::StudyEvent::Table(table.to_string()));
    // Stress-strain curves of the UCS runs.
    let mut series = Vec::new();
    let mut ymax: f64 = 100.0;
    let mut xmax: f64 = 1e-3;
    for (k, r) in runs.iter().filter(|r| r.test == TestKind::Ucs).enumerate() {
        let colour = study.materials.iter().position(|m| m.name == r.material).unwrap_or(k);
        for &(x, y) in &r.curve {
            ymax = ymax.max(y);
            xmax = xmax.max(x);
        }
        series.push(Series {
            label: format!("{} seed {}", r.material, r.seed),
            points: r.curve.iter().map(|&(x, y)| (x * 100.0, y, 0.0)).collect(),
            kind: Kind::Line,
            colour,
        });
    }
    let fig = Figure {
        title: format!("UCS stress-strain curves ({} scale, resolution {})", opts.scale, scale.resolution),
        x_label: "axial strain (%)".into(),
        y_label: "axial stress (MPa)".into(),
        x_range: (0.0, xmax * 100.0 * 1.05),
        y_range: (0.0, ymax * 1.1),
        series,
    };
    opts.observer.figure(plot::write(&fig, &dir.join("table1_ucs_curves")));
    opts.observer.wrote(dir.join("summary.json"));
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} runs failed: {failed:?} (see runs/*.failed.txt)", failed.len()).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_test_subset_keeps_the_study_order() {
        assert_eq!(selected_tests(None).unwrap(), TestKind::ALL.to_vec());
        let only = TestKind::parse_list("senb-crack,3pb").unwrap();
        assert_eq!(
            selected_tests(Some(&only)).unwrap(),
            vec![TestKind::ThreePointBending, TestKind::SharpSenb]
        );
        assert!(selected_tests(Some(&[])).unwrap_err().to_string().contains("at least one"));
    }

    /// A scale with `records` keeps each run as a record under `opts.records`; a fresh output
    /// folder then redraws the same table from the records alone (merge mode computes
    /// nothing), and the record folder's name does not depend on the `records` flag.
    #[test]
    fn a_recorded_scale_redraws_from_its_records() {
        let file = crate::project_root().join("studies/table1.json");
        let crate::catalogue::StudyFile::Table1(mut study) = crate::catalogue::load_file(&file).unwrap()
        else {
            panic!("table1.json is a Table 1 study")
        };
        study.materials.retain(|m| m.name == "table2");
        let tiny = Table1Scale { resolution: 8.0, seeds: vec![1], records: true, sets: None };
        study.scales = BTreeMap::from([("tiny".to_string(), tiny.clone())]);
        let root = std::env::temp_dir().join(format!("table1-records-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let opts = StudyOptions {
            tests: Some(vec![TestKind::Ucs]),
            records: root.join("records"),
            allow_dirty: true,
            ..StudyOptions::local("tiny", None, 1)
        };
        run(&study, &opts, &root.join("first")).unwrap();
        let folders: Vec<String> = std::fs::read_dir(root.join("records"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        let unflagged = Table1Scale { records: false, ..tiny };
        let fp = fingerprint(&(&unflagged, &study.ucs, &study.bending));
        assert_eq!(folders, vec![format!("table1-tiny-{fp}")]);
        let recorded = std::fs::read_dir(root.join("records").join(&folders[0])).unwrap().count();
        assert_eq!(recorded, 1, "one record per run");
        run(&study, &StudyOptions { merge: true, ..opts }, &root.join("second")).unwrap();
        let table = |d: &str| std::fs::read_to_string(root.join(d).join("table1.md")).unwrap();
        assert!(table("first").contains("| UCS (MPa) |"), "{}", table("first"));
        assert_eq!(table("first"), table("second"));
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn run_ids_and_setup_tags_spell_the_tests_as_before() {
        assert_eq!(setup_tag(TestKind::SharpSenb), format!("-b{}", dem_tests::bending::SETUP_REVISION));
        assert_eq!(setup_tag(TestKind::ThreePointBending), setup_tag(TestKind::Senb));
        let ucs = if dem_tests::ucs::SETUP_REVISION > 1 {
            format!("-u{}", dem_tests::ucs::SETUP_REVISION)
        } else {
            String::new()
        };
        assert_eq!(setup_tag(TestKind::Ucs), ucs);
        let names: Vec<String> = TestKind::ALL.iter().map(|t| format!("{t}")).collect();
        assert_eq!(names, ["ucs", "3pb", "senb", "senb-crack"]);
    }
}
