//! The calibration objective: a targets file (targets, free variables, scales, loading
//! speeds), the lab-test evaluation of one candidate material over seeds (cached jobs on the
//! same specimens for every candidate) and the files a finished calibration writes. The
//! search itself is `dem_tests::calibrate`; `cargo xtask calibrate` is its command line.

use crate::fingerprint::fingerprint;
use crate::run_file::write_text;
use crate::runner::{run_jobs, Job};
use crate::specimen_material::{MaterialSet, SpecimenMaterial};
use crate::stats::mean_sd;
use crate::table1::{one, setup_tag, test_cost, BendSpeed, Table1Run, Table1Scale, UcsSpeed};
use crate::test_kind::TestKind;
use crate::StudyOptions;
use dem_core::Material;
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::calibrate::{
    calibrate, targets_from_specs, CalibrationReport, Evaluation, FreeVariable, LabTest, MacroProperty,
    Problem, TargetSpec,
};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The starting material: a named set or an inline one.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Start {
    /// `"table2"`, `"calibrated"` or the path of a `Material` JSON file.
    Named(String),
    /// A full material.
    Inline(Material),
}

/// A targets file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetsFile {
    /// Name (file-name safe).
    pub name: String,
    /// What the targets are.
    #[serde(default)]
    pub note: String,
    /// Starting material.
    pub start: Start,
    /// Targets by property key, in the key's unit.
    pub targets: BTreeMap<MacroProperty, TargetSpec>,
    /// Free variables with bounds.
    pub free: Vec<FreeVariable>,
    /// Most evaluations.
    pub budget: usize,
    /// Resolution and seeds per scale.
    pub scales: BTreeMap<String, Table1Scale>,
    /// UCS loading.
    pub ucs: UcsSpeed,
    /// Bending loading.
    pub bending: BendSpeed,
}

impl TargetsFile {
    /// Reads and checks a targets file; errors name the file.
    pub fn load(path: &Path) -> Result<TargetsFile, crate::StudyError> {
        TargetsFile::parse(&crate::input::read_input(path)?, path)
    }

    /// Parses and checks the text of a targets file as [`TargetsFile::load`] does; `path`
    /// names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<TargetsFile, crate::StudyError> {
        let f: TargetsFile = serde_json::from_str(text)
            .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
        let (start, _) =
            f.start_material().map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
        for v in &f.free {
            v.validate(&start).map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
        }
        targets_from_specs(&f.targets)
            .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", path.display())))?;
        if f.name.is_empty() || !f.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(
                format!("{}: name '{}' must be non-empty [A-Za-z0-9_-]", path.display(), f.name).into()
            );
        }
        Ok(f)
    }

    /// The starting material and the genesis material the specimens are packed and bonded
    /// with: `"table2"` (both Table 2), `"calibrated-f2"` (`studies/materials/calibrated-f2.json`,
    /// packed with its genesis material) or the path of a `Material` JSON file, both as
    /// `--material` of `cargo xtask lab` reads them; an inline material is also its genesis.
    pub fn start_material(&self) -> Result<(Material, Material), crate::StudyError> {
        let (m, genesis) = match &self.start {
            Start::Named(n) => {
                let m = SpecimenMaterial::named(n)
                    .map_err(|e| crate::StudyError::Failed(format!("start: {e}")))?;
                (m.material, m.genesis)
            }
            Start::Inline(m) => (*m, None),
        };
        m.validate().map_err(|e| crate::StudyError::Failed(format!("start: {e}")))?;
        Ok((m, genesis.unwrap_or(m)))
    }
}

/// The lab-test evaluation of one material: the needed tests x seeds as cached jobs, then
/// the seed means of every measured property (SI). Every candidate is tested on the same
/// specimens (per test and seed), packed and bonded with `genesis` and then given the
/// candidate's micro-parameters keeping their strains: otherwise each candidate would get a
/// different random microstructure, and the strengths would jump between candidates by as
/// much as between seeds.
#[allow(clippy::too_many_arguments)]
pub fn measure(
    material: &Material,
    genesis: &Material,
    tests: &BTreeSet<LabTest>,
    seeds: &[u64],
    scale: &Table1Scale,
    file: &TargetsFile,
    cache: &Path,
    opts: &StudyOptions,
) -> Result<BTreeMap<MacroProperty, f64>, crate::StudyError> {
    let set =
        MaterialSet { name: "candidate".into(), note: String::new(), material: *material, genesis: None };
    let mut jobs: Vec<Job<Table1Run>> = Vec::new();
    for &test in tests {
        let name = TestKind::from(test);
        for &seed in seeds {
            let fp = fingerprint(&(material, genesis, name, seed, scale.resolution, file.ucs, file.bending));
            let (set, f, ucs, bending, g) = (set.clone(), scale.resolution, file.ucs, file.bending, *genesis);
            jobs.push(Job {
                id: format!("{name}-s{seed}-{fp}{}", setup_tag(name)),
                cost: test_cost(name, f),
                work: Box::new(move || one(&set, seed, name, f, ucs, bending, Some(g))),
            });
        }
    }
    let results = run_jobs(cache, jobs, opts)?;
    let mut values: BTreeMap<MacroProperty, Vec<f64>> = BTreeMap::new();
    for (id, r) in results {
        let run = r.map_err(|e| crate::StudyError::Failed(format!("{id}: {e}")))?;
        for (key, v) in run.values {
            if let Ok(p) = serde_json::from_value::<MacroProperty>(serde_json::Value::String(key)) {
                values.entry(p).or_default().push(v * p.unit_to_si());
            }
        }
    }
    Ok(values.into_iter().map(|(p, v)| (p, mean_sd(&v).0)).collect())
}

/// One progress line per evaluation.
pub fn describe(e: &Evaluation) -> String {
    let vars: Vec<String> = e.variables.iter().map(|(k, v)| format!("{k}={v:.4e}")).collect();
    match &e.error {
        Some(err) => format!("  eval {:>2} {:?}: {}  FAILED: {err}", e.index, e.kind, vars.join(" ")),
        None => {
            let res: Vec<String> = e.residuals.iter().map(|(k, r)| format!("{k}:{r:+.2}")).collect();
            format!("  eval {:>2} {:?}: {}  residuals {}", e.index, e.kind, vars.join(" "), res.join(" "))
        }
    }
}

/// `material.json` (loadable with `--material FILE`), `set.json` (the material with the
/// genesis material its specimens were packed with, the form of
/// `studies/materials/calibrated-f2.json`, named `calibrated-<targets name>`), `report.json` and
/// the convergence plot.
#[allow(clippy::too_many_arguments)]
pub fn write_outputs(
    report: &CalibrationReport,
    file: &TargetsFile,
    scale: &str,
    seeds: &[u64],
    seconds: f64,
    genesis: &Material,
    dir: &Path,
    observer: &crate::events::ObserverHandle,
) -> Result<(), crate::StudyError> {
    let material = serde_json::to_string_pretty(&report.material)
        .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    write_text(&dir.join("material.json"), &material)?;
    let set = MaterialSet {
        name: format!("calibrated-{}", file.name),
        note: format!(
            "cargo xtask calibrate --targets {} --scale {scale} (seeds {seeds:?}): {:?} after {} evaluations, {:.0} s",
            file.name,
            report.status,
            report.evaluations.len(),
            seconds
        ),
        material: report.material,
        genesis: (*genesis != report.material).then_some(*genesis),
    };
    write_text(
        &dir.join("set.json"),
        &serde_json::to_string_pretty(&set).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
    )?;
    let full = serde_json::json!({
        "targets_file": file, "scale": scale, "seeds": seeds, "seconds": seconds, "report": report,
    });
    write_text(
        &dir.join("report.json"),
        &serde_json::to_string_pretty(&full).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
    )?;
    let keys: Vec<String> = file.targets.keys().map(|p| p.key().to_string()).collect();
    let mut series: Vec<Series> = keys
        .iter()
        .enumerate()
        .map(|(c, key)| Series {
            label: key.clone(),
            points: report
                .evaluations
                .iter()
                .filter_map(|e| e.residuals.get(key).map(|r| (e.index as f64, r.abs().min(20.0), 0.0)))
                .collect(),
            kind: Kind::Line,
            colour: c,
        })
        .collect();
    let n = report.evaluations.len().max(2) as f64;
    series.push(Series {
        label: "tolerance".into(),
        points: vec![(0.0, 1.0, 0.0), (n - 1.0, 1.0, 0.0)],
        kind: Kind::ThinLine,
        colour: keys.len(),
    });
    let ymax = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(2.0, f64::max);
    let fig = Figure {
        title: format!("calibration '{}' ({scale} scale): |residual| per evaluation", file.name),
        x_label: "evaluation".into(),
        y_label: "|residual| (tolerance units, capped at 20)".into(),
        x_range: (0.0, n - 1.0),
        y_range: (0.0, ymax * 1.05),
        series,
    };
    for f in plot::write(&fig, &dir.join("convergence"))? {
        observer.wrote(f);
    }
    observer.wrote(dir.join("material.json"));
    Ok(())
}

/// What [`run`] returns: the search's report and where its outputs are.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// The targets file's name.
    pub name: String,
    /// The search: status, best evaluation, the material, every evaluation.
    pub report: CalibrationReport,
    /// The folder of `material.json`, `set.json`, `report.json`, the convergence plot and
    /// the cached lab runs (`<out>/calibrate-<name>/<scale>/`).
    pub dir: std::path::PathBuf,
    /// The seeds every candidate was tested on.
    pub seeds: Vec<u64>,
    /// Wall-clock seconds of the search (s).
    pub seconds: f64,
}

/// Runs the calibration of the targets file `targets` at `scale` (a scale of the file):
/// seeds 1..=K for `seeds = Some(K)` (else the scale's), at most `budget` evaluations (else
/// the file's), lab runs cached under `<out>/calibrate-<name>/<scale>/cache` so that a killed
/// calibration rerun replays its finished runs. `on_evaluation` sees each evaluation as it
/// ends; `opts` gives the parallel jobs and the observer. Writes the outputs of
/// [`write_outputs`] and returns the report. The driver of `cargo xtask calibrate` and of
/// `ceramdem.calibrate` in Python.
pub fn run(
    targets: &Path,
    scale: &str,
    seeds: Option<usize>,
    budget: Option<usize>,
    out: &Path,
    opts: &StudyOptions,
    on_evaluation: &mut dyn FnMut(&Evaluation),
) -> Result<Calibrated, crate::StudyError> {
    let file = TargetsFile::load(targets)?;
    if opts.jobs == 0 {
        return Err(crate::StudyError::option("jobs", 0, ">= 1"));
    }
    let chosen = file.scales.get(scale).ok_or_else(|| {
        crate::StudyError::option(
            "scale",
            scale,
            format!(
                "a scale of {} ({})",
                targets.display(),
                file.scales.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        )
    })?;
    let seeds: Vec<u64> = match seeds {
        Some(0) => return Err(crate::StudyError::option("seeds", 0, ">= 1 (seeds 1..=K)")),
        Some(k) => (1..=k as u64).collect(),
        None => chosen.seeds.clone(),
    };
    let dir = out.join(format!("calibrate-{}", file.name)).join(scale);
    std::fs::create_dir_all(&dir)
        .map_err(|e| crate::StudyError::Failed(format!("{}: {e}", dir.display())))?;
    let (start, genesis) = file.start_material()?;
    let problem = Problem {
        start,
        variables: file.free.clone(),
        targets: targets_from_specs(&file.targets).map_err(|e| crate::StudyError::Failed(e.to_string()))?,
        budget: budget.unwrap_or(file.budget),
    };
    let tests: BTreeSet<LabTest> = problem.targets.iter().map(|t| t.property.test()).collect();
    opts.observer.note(format!(
        "calibrate '{}' at scale '{scale}' (resolution {}, seeds {seeds:?}): {} target(s), {} free variable(s), budget {}",
        file.name,
        chosen.resolution,
        problem.targets.len(),
        problem.variables.len(),
        problem.budget
    ));
    let t0 = std::time::Instant::now();
    let cache = dir.join("cache");
    let report = calibrate(
        &problem,
        &mut |m| measure(m, &genesis, &tests, &seeds, chosen, &file, &cache, opts).map_err(Into::into),
        &mut |e| {
            opts.observer.note(describe(e));
            on_evaluation(e)
        },
    )
    .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let seconds = t0.elapsed().as_secs_f64();
    write_outputs(&report, &file, scale, &seeds, seconds, &genesis, &dir, &opts.observer)?;
    Ok(Calibrated { name: file.name.clone(), report, dir, seeds, seconds })
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_tests::calibrate::{CalibrationStatus, MicroParam};

    fn file(targets: BTreeMap<MacroProperty, TargetSpec>, free: Vec<FreeVariable>) -> TargetsFile {
        TargetsFile {
            name: "recover".into(),
            note: String::new(),
            start: Start::Named("table2".into()),
            targets,
            free,
            budget: 15,
            scales: BTreeMap::from([(
                "tiny".to_string(),
                Table1Scale { resolution: 8.0, seeds: vec![1], records: false, sets: None },
            )]),
            ucs: UcsSpeed { platen_speed: 0.5, elastic_factor: None },
            bending: BendSpeed { pin_speed: 0.1, elastic_factor: None },
        }
    }

    /// A named start is read as `--material` reads it: `table2` is its own genesis, the
    /// `calibrated` set starts from its parameters on specimens packed with its genesis
    /// material, a material-set file likewise, and an unknown name or a bad file is an error
    /// naming it.
    #[test]
    fn start_materials_carry_their_genesis() {
        let mut f = file(BTreeMap::new(), vec![]);
        assert_eq!(f.start_material().unwrap(), (Material::table2(), Material::table2()));
        f.start = Start::Named("calibrated".into());
        let (start, genesis) = f.start_material().unwrap();
        let text =
            std::fs::read_to_string(crate::project_root().join(crate::specimen_material::CALIBRATED_F2))
                .unwrap();
        let set: MaterialSet = serde_json::from_str(&text).unwrap();
        assert_eq!(start, set.material);
        assert_eq!(Some(genesis), set.genesis);
        assert_ne!(start, genesis);
        let dir = std::env::temp_dir().join(format!("xtask-start-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("set.json");
        std::fs::write(&path, &text).unwrap();
        f.start = Start::Named(path.display().to_string());
        assert_eq!(f.start_material().unwrap(), (start, genesis));
        std::fs::write(&path, "{\"name\": 1}").unwrap();
        f.start = Start::Named(path.display().to_string());
        let err = f.start_material().unwrap_err().to_string();
        assert!(err.contains("set.json") && err.contains("neither a Material nor a material set"), "{err}");
        // A workspace-relative path is found from any directory (tests run in xtask/).
        f.start = Start::Named(crate::specimen_material::CALIBRATED_F2.into());
        assert_eq!(f.start_material().unwrap(), (start, genesis));
        f.start = Start::Named("no-such-material.json".into());
        assert!(f.start_material().unwrap_err().to_string().contains("no-such-material.json"));
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Targets measured on a known material are found again from Table 2, through the real
    /// lab tests on a coarse specimen (about 1,000 disks), and so are the parameters.
    #[test]
    fn recovers_known_parameters_through_the_lab_tests() {
        let dir = std::env::temp_dir().join(format!("xtask-calibrate-{}", std::process::id()));
        let cache = dir.join("cache");
        let opts = StudyOptions::local("tiny", None, 2);
        let mut truth = Material::table2();
        truth.contact.emod *= 1.3;
        truth.bond.emod *= 1.3;
        truth.contact.kratio = 1.8;
        truth.bond.kratio = 1.8;
        truth.bond.tensile_strength *= 1.25;
        let free = vec![
            FreeVariable {
                name: "moduli".into(),
                params: vec![MicroParam::ContactModulus, MicroParam::BondModulus],
                min: 5e10,
                max: 2e12,
            },
            FreeVariable {
                name: "kratio".into(),
                params: vec![MicroParam::ContactStiffnessRatio, MicroParam::BondStiffnessRatio],
                min: 1.0,
                max: 4.0,
            },
            FreeVariable {
                name: "sigma_c".into(),
                params: vec![MicroParam::TensileStrength],
                min: 1e8,
                max: 1e10,
            },
        ];
        let probe = file(BTreeMap::new(), free.clone());
        let scale = probe.scales["tiny"].clone();
        let tests = BTreeSet::from([LabTest::Ucs]);
        let genesis = Material::table2();
        let y = measure(&truth, &genesis, &tests, &[1], &scale, &probe, &cache, &opts).unwrap();
        // The tolerances: +-5 %, nu +-0.02.
        let spec = |p: MacroProperty| {
            let v = y[&p] / p.unit_to_si();
            let rel = 0.05;
            if p.logarithmic() {
                TargetSpec { value: v, rel_tol: Some(rel), abs_tol: None }
            } else {
                TargetSpec { value: v, rel_tol: None, abs_tol: Some(0.02) }
            }
        };
        let props =
            [MacroProperty::YoungsModulus, MacroProperty::PoissonRatio, MacroProperty::CompressiveStrength];
        let f = file(props.iter().map(|&p| (p, spec(p))).collect(), free);
        let problem = Problem {
            start: f.start_material().unwrap().0,
            variables: f.free.clone(),
            targets: targets_from_specs(&f.targets).unwrap(),
            budget: f.budget,
        };
        let mut log = Vec::new();
        let report = calibrate(
            &problem,
            &mut |m| measure(m, &genesis, &tests, &[1], &scale, &f, &cache, &opts).map_err(Into::into),
            &mut |e| log.push(describe(e)),
        )
        .unwrap();
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(report.status, CalibrationStatus::Converged, "{}", log.join("\n"));
        let best = &report.evaluations[report.best];
        let e = best.variables["moduli"] / truth.contact.emod;
        let k = best.variables["kratio"] - truth.contact.kratio;
        let s = best.variables["sigma_c"] / truth.bond.tensile_strength;
        let found = format!("moduli x{e}, kratio {k:+}, sigma_c x{s} of the truth\n{}", log.join("\n"));
        assert!((e - 1.0).abs() < 0.03 && k.abs() < 0.1 && (s - 1.0).abs() < 0.08, "{found}");
        opts.observer.note(log.join("\n").to_string());
    }
}
