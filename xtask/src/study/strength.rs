//! Strength studies (paper Figs 9, 11, 12): UCS tests to 80 % post-peak on the intact
//! specimen and on every pore setting carved from it; compressive strength (Fig 11) and
//! crack-initiation stress (Fig 12) against the pore content p for each aspect ratio, mean
//! and s.d. over seeds; stress-strain and crack-count curves (Fig 9). The three share their
//! runs (`runs` in the study file).

use super::material;
use super::modulus::{mean_sd, placed, pore_settings, setting_cost, shard_outcome, PoreRunKey};
use super::runner::{run_jobs_recorded, write_atomic, Job};
use super::spec::{validate_aspect_ratios, validate_scales, PorePolicy, PoreScale, Problems};
use super::specimens::LazySpecimen;
use super::StudyOptions;
use crate::plot::{self, Figure, Kind, Series};
use dem_core::Rect;
use dem_defects::carve;
use dem_pack::Assembly;
use dem_tests::loading::AdaptiveLoading;
use dem_tests::modes::Microcrack;
use dem_tests::session::{Session, SessionOptions};
use dem_tests::ucs::{run_ucs, UcsConfig, UcsRun};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// UCS settings of a strength study.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UcsTest {
    /// Platen speed (m/s each).
    pub platen_speed: f64,
    /// Ramp-up steps.
    pub ramp_steps: u64,
    /// Steps between samples.
    pub sample_every: u64,
    /// Platen speed multiplier until the first bond break (`dem_tests::loading`); absent:
    /// that of `AdaptiveLoading::RECOMMENDED_POROUS` (x4), validated on pore specimens.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_factor: Option<f64>,
    /// Friction coefficient of the platens; absent: frictionless (`UcsConfig::default`).
    /// The paper does not give it; `docs/validation.md` shows what it does to the failure
    /// mode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub platen_friction: Option<f64>,
    /// Share of the initial bonds that may break at the elastic speed before the slowdown
    /// (`AdaptiveLoading::damage_allowance`); absent: 0, slow down at the first break. It
    /// saves steps but moves the crack-initiation stress of single runs (`docs/validation.md`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damage_allowance: Option<f64>,
}

impl UcsTest {
    /// These settings at `scale`: its platen speed, if it sets one, replaces `platen_speed`.
    pub fn at(self, scale: &PoreScale) -> UcsTest {
        UcsTest { platen_speed: scale.platen_speed.unwrap_or(self.platen_speed), ..self }
    }

    /// The UCS settings of these test settings (defaults for the rest).
    pub fn config(&self) -> UcsConfig {
        let defaults = UcsConfig::default();
        UcsConfig {
            platen_speed: self.platen_speed,
            ramp_steps: self.ramp_steps,
            sample_every: self.sample_every,
            adaptive: AdaptiveLoading {
                damage_allowance: self.damage_allowance.unwrap_or(0.0),
                ..AdaptiveLoading::RECOMMENDED_POROUS.with_elastic_factor(self.elastic_factor)
            },
            platen_friction: self.platen_friction.unwrap_or(defaults.platen_friction),
            ..defaults
        }
    }
}

/// Axial strain a UCS run is expected to reach (past the peak), for the cost estimate only.
const EXPECTED_STRAIN: f64 = 3e-3;

/// A strength study file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrengthStudy {
    /// Study name (the figure).
    pub name: String,
    /// Figure title.
    pub title: String,
    /// What to plot: `"ucs"` (Fig 11), `"crack_initiation"` (Fig 12), `"curves"` (Fig 9),
    /// `"crack_maps"` (Figs 5, 7) or `"mode_map"` (Fig 8).
    pub plot: String,
    /// Name of the shared run directory (studies with the same runs reuse each other's).
    pub runs: String,
    /// Scales by name.
    pub scales: BTreeMap<String, PoreScale>,
    /// Aspect ratios.
    pub aspect_ratios: Vec<f64>,
    /// Placement policy.
    pub pores: PorePolicy,
    /// UCS settings.
    pub test: UcsTest,
    /// Run only the settings of these aspect ratios (pore draws stay those of the full
    /// `aspect_ratios` list, so the runs are shared with studies over the full list).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub only_aspect_ratios: Option<Vec<f64>>,
    /// The material (`table2`, `calibrated` or a file, see [`super::material::resolve`]);
    /// absent: Table 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

impl StrengthStudy {
    /// Checks the whole file; the error names the file and every bad field.
    pub fn validate(&self, file: &Path) -> Result<(), String> {
        let mut p = Problems::default();
        p.check(
            matches!(self.plot.as_str(), "ucs" | "crack_initiation" | "curves" | "crack_maps" | "mode_map"),
            "plot",
            format!("{:?}", self.plot),
            "\"ucs\", \"crack_initiation\", \"curves\", \"crack_maps\" or \"mode_map\"",
        );
        p.check(
            !self.runs.is_empty()
                && self.runs.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)),
            "runs",
            format!("{:?}", self.runs),
            "a non-empty file-name-safe name (letters, digits, - _ .)",
        );
        validate_aspect_ratios(&self.aspect_ratios, &mut p);
        validate_scales(&self.scales, &self.aspect_ratios, &self.pores, &mut p);
        self.pores.validate(&mut p);
        let t = &self.test;
        p.check(
            t.platen_speed.is_finite() && t.platen_speed > 0.0,
            "test.platen_speed",
            t.platen_speed,
            "> 0 m/s",
        );
        p.check(t.sample_every >= 1, "test.sample_every", t.sample_every, ">= 1");
        if let Some(f) = t.elastic_factor {
            p.check((1.0..=100.0).contains(&f), "test.elastic_factor", f, "in [1, 100]");
        }
        if let Some(mu) = t.platen_friction {
            p.check(mu.is_finite() && mu >= 0.0, "test.platen_friction", mu, ">= 0");
        }
        if let Some(d) = t.damage_allowance {
            p.check((0.0..=0.05).contains(&d), "test.damage_allowance", d, "in [0, 0.05]");
        }
        if let Err(e) = material::resolve(self.material.as_deref(), file) {
            p.0.push(e);
        }
        for (name, scale) in &self.scales {
            if let Err(e) = material::resolve(scale.material.as_deref(), file) {
                p.0.push(format!("scales.{name}: {e}"));
            }
        }
        p.into_result(file)
    }
}

/// One UCS run of a strength study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StrengthRun {
    /// Seed and pore setting.
    #[serde(flatten)]
    pub key: PoreRunKey,
    /// Young's modulus (Pa), 10-50 % of peak.
    pub youngs_modulus: Option<f64>,
    /// Compressive strength (Pa).
    pub ucs: f64,
    /// Crack-initiation stress, 1 % of cracks at peak (Pa).
    pub crack_initiation: Option<f64>,
    /// First-break stress (Pa).
    pub first_break: Option<f64>,
    /// Tensile and shear microcracks at the end.
    pub cracks: (u64, u64),
    /// Thinned curve: (axial strain, stress MPa, cracks).
    pub curve: Vec<(f64, f64, u64)>,
    /// Steps and seconds.
    pub steps: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Specimen rectangle before loading (m).
    pub specimen: Rect,
    /// Mean particle radius of the tested specimen (m), the length scale of the crack analysis.
    pub mean_radius: f64,
    /// The pores carved (empty for the intact specimen).
    pub pores: Vec<dem_defects::Ellipse>,
    /// Every microcrack at the end of the test, in the order they formed (empty in a
    /// committed record, which keeps `failure` instead).
    pub microcracks: Vec<Microcrack>,
    /// The failure-mode measures and mode of the crack list, kept in a committed record in
    /// place of the list; absent in a full run (computed from `microcracks`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<RecordedFailure>,
}

/// The failure-mode analysis of a run as a committed record keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedFailure {
    /// Specimen-level measures.
    pub features: dem_tests::modes::SpecimenFeatures,
    /// The classified mode.
    pub mode: dem_tests::modes::FailureMode,
}

/// Points of the stress-strain curve a committed record keeps.
const RECORD_CURVE_POINTS: usize = 120;

impl StrengthRun {
    /// The compact form committed as a record: the crack list replaced by its failure-mode
    /// analysis, the curve thinned to [`RECORD_CURVE_POINTS`] (peak kept).
    pub fn compact(&self) -> StrengthRun {
        let failure = self.failure.clone().or_else(|| {
            super::failure::analyse(self).ok().map(|a| RecordedFailure { features: a.features, mode: a.mode })
        });
        StrengthRun {
            curve: super::records::decimate(&self.curve, RECORD_CURVE_POINTS, |p| p.1),
            microcracks: Vec::new(),
            failure,
            ..self.clone()
        }
    }
}

/// Runs the UCS test of one setting; with `vtk`, through a lab session that writes ParaView
/// snapshots (the same results: the session steps the same run state).
fn measure(
    asm: &Assembly,
    pores: &[dem_defects::Ellipse],
    test: UcsTest,
    setting: (u64, f64, usize, usize, f64),
    vtk: Option<SessionOptions>,
) -> Result<StrengthRun, String> {
    let (seed, aspect_ratio, count, paper_count, semi_minor) = setting;
    let mut a = asm.clone();
    let area = a.specimen.area();
    let report = carve(&mut a.world, pores, area).map_err(|e| e.to_string())?;
    let cfg = test.config();
    let mean_radius = a.world.particles().mean_radius();
    let r = match vtk {
        None => run_ucs(&a, &cfg).map_err(|e| e.to_string())?,
        Some(opts) => {
            let run = UcsRun::new(&a, &cfg).map_err(|e| e.to_string())?;
            let session = Session::new(run, (), &opts);
            let (run, (), seconds) = session.run_to_end(&opts, |_, _| {}).map_err(|e| e.to_string())?;
            run.finish(seconds).0
        }
    };
    let p = r.properties;
    let every = (r.samples.len() / 300).max(1);
    Ok(StrengthRun {
        key: PoreRunKey::new(seed, (aspect_ratio, count, paper_count, semi_minor), &report),
        youngs_modulus: p.youngs_modulus,
        ucs: p.peak_stress,
        crack_initiation: p.crack_initiation_stress,
        first_break: p.first_break_stress,
        cracks: r.samples.last().map(|s| (s.cracks_tensile, s.cracks_shear)).unwrap_or((0, 0)),
        curve: r
            .samples
            .iter()
            .step_by(every)
            .map(|s| (s.axial_strain, s.axial_stress / 1e6, s.cracks()))
            .collect(),
        steps: r.steps,
        seconds: r.seconds,
        specimen: a.specimen,
        mean_radius,
        pores: pores.to_vec(),
        microcracks: r.cracks.iter().map(Microcrack::from).collect(),
        failure: None,
    })
}

/// Runs the study (read from `source`, named in errors) at the chosen scale; runs live in `<out>/<runs>-<scale>-<fingerprint>/`, the
/// figure in `dir`. The fingerprint covers what every run of the directory shares (specimen,
/// count scale, placement policy, test); a run's id names its seed and setting and the seed of
/// its pore draw, so studies over different grids share the runs they have in common.
pub fn run(
    study: &StrengthStudy,
    opts: &StudyOptions,
    source: &Path,
    out: &Path,
    dir: &Path,
) -> Result<(), String> {
    let scale = study
        .scales
        .get(&opts.scale)
        .ok_or_else(|| format!("study {} has no scale '{}'", study.name, opts.scale))?;
    let seeds: Vec<u64> = match opts.seeds {
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    // Every run is a UCS run: the UCS set-up revision and the revision of the crack-stress
    // readout are part of the cache's fingerprint, and so are the test settings at this scale.
    let test = study.test.at(scale);
    let material = material::resolve(material::of_scale(study.material.as_deref(), scale), source)?;
    let settings = (
        scale.specimen,
        scale.count_scale,
        &study.pores,
        &test,
        dem_tests::ucs::SETUP_REVISION,
        dem_tests::ucs::PROPERTIES_REVISION,
    );
    let fp = material::cache_fingerprint(material.as_ref(), &settings);
    let runs_dir = out.join(format!("{}-{}-{fp}", study.runs, opts.scale));
    let records = scale.records.then(|| {
        super::records::Records::new(
            &opts.records,
            &format!("{}-{}", study.runs, opts.scale),
            |rev| material::cache_fingerprint_at(material.as_ref(), &settings, rev),
            &opts.accept_revisions,
            StrengthRun::compact,
        )
    });
    if let Some(r) = &records {
        eprintln!("records of finished runs: {}", r.dir.display());
    }
    // A run already in the cache or the records needs no specimen and no placement check.
    let finished = |id: &str| {
        runs_dir.join("runs").join(format!("{id}.json")).is_file()
            || records.as_ref().is_some_and(|r| r.has(id))
    };
    std::fs::create_dir_all(runs_dir.join("specimens")).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    eprintln!(
        "study {} at scale '{}': {} seed(s), specimen {:.1} x {:.1} mm at resolution {}; runs in {}",
        study.name,
        opts.scale,
        seeds.len(),
        scale.specimen.width * 1e3,
        scale.specimen.height * 1e3,
        scale.specimen.resolution,
        runs_dir.display()
    );
    // As in `modulus::run`: a local, unsharded run places every setting before the first job.
    let validate = opts.plan.is_none() && !opts.merge && opts.shard.1 == 1;
    // Snapshots of a run go with the run: `<runs dir>/snapshots/<run id>/vtk/`.
    let (request, vtk_dir) = (opts.vtk, runs_dir.join("snapshots"));
    let vtk_for = |id: &str| -> Option<SessionOptions> {
        request.any().then(|| SessionOptions {
            vtk_every: request.every,
            vtk_events: request.events,
            ..SessionOptions::none(&vtk_dir.join(id))
        })
    };
    let mut jobs: Vec<Job<StrengthRun>> = Vec::new();
    for &seed in &seeds {
        let lazy = LazySpecimen::new(scale, material, seed, &runs_dir.join("specimens"));
        let a0 = lazy.clone();
        let id = format!("s{seed}-intact");
        let vtk = vtk_for(&id);
        jobs.push(Job {
            id,
            cost: setting_cost(scale, EXPECTED_STRAIN, None),
            work: Box::new(move || measure(&*a0.get()?, &[], test, (seed, 0.0, 0, 0, 0.0), vtk.clone())),
        });
        for setting in pore_settings(&study.aspect_ratios, scale, seed)? {
            if let Some(only) = &study.only_aspect_ratios {
                if !only.contains(&setting.aspect_ratio) {
                    continue;
                }
            }
            let id = format!("{}-d{}", setting.id, setting.pore_seed);
            if validate && !finished(&id) {
                placed(&*lazy.get()?, &setting, &study.pores, source)?;
            }
            let lazy = lazy.clone();
            let policy = study.pores.clone();
            let source = source.to_path_buf();
            let s = setting.clone();
            let vtk = vtk_for(&id);
            jobs.push(Job {
                id,
                cost: setting_cost(scale, EXPECTED_STRAIN, Some(&setting)),
                work: Box::new(move || {
                    let asm = lazy.get()?;
                    let pores = placed(&asm, &s, &policy, &source)?;
                    let key = (seed, s.aspect_ratio, s.count, s.paper_count, s.semi_minor);
                    measure(&asm, &pores, test, key, vtk.clone())
                }),
            });
        }
    }
    let total = jobs.len();
    eprintln!("{total} UCS runs on {} job thread(s); finished runs are reused", opts.jobs);
    let results = run_jobs_recorded(&runs_dir, jobs, opts, records.as_ref())?;
    let older = records.as_ref().map_or(0, |r| r.older_used.load(std::sync::atomic::Ordering::SeqCst));
    let provenance = match opts.accept_revisions.first() {
        Some(rev) if older > 0 => Some(format!("{older} runs from records of results revision {rev}")),
        _ => None,
    };
    let failed: Vec<String> = results.iter().filter(|r| r.1.is_err()).map(|r| r.0.clone()).collect();
    let runs: Vec<StrengthRun> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    if !opts.summarises() {
        return shard_outcome(&failed, failed.len() + runs.len());
    }
    summarise(study, opts, &runs, provenance.as_deref(), dir)?;
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} of {total} runs failed: {failed:?}", failed.len()))
    }
}

/// Fig 9: per aspect ratio, the stress-strain curves and the crack-count curves of the first
/// seed at every pore setting beside the intact specimen.
fn curves(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    dir: &Path,
) -> Result<(), String> {
    let seed = runs.iter().map(|r| r.key.seed).min().ok_or("no finished runs")?;
    let intact = runs.iter().find(|r| r.key.count == 0 && r.key.seed == seed);
    for &ar in &study.aspect_ratios {
        let mut chosen: Vec<&StrengthRun> = runs
            .iter()
            .filter(|r| r.key.seed == seed && r.key.count > 0 && r.key.aspect_ratio == ar)
            .collect();
        chosen.sort_by(|a, b| a.key.p.total_cmp(&b.key.p));
        let all: Vec<&StrengthRun> = intact.into_iter().chain(chosen).collect();
        let (mut smax, mut emax, mut cmax) = (1.0f64, 1e-4f64, 1.0f64);
        let (mut stress, mut cracks) = (Vec::new(), Vec::new());
        for (k, r) in all.iter().enumerate() {
            let label = if r.key.count == 0 { "intact".to_string() } else { format!("p = {:.4}", r.key.p) };
            for &(e, s, c) in &r.curve {
                smax = smax.max(s);
                emax = emax.max(e);
                cmax = cmax.max(c as f64);
            }
            stress.push(Series {
                label: label.clone(),
                points: r.curve.iter().map(|&(e, s, _)| (e * 100.0, s, 0.0)).collect(),
                kind: Kind::Line,
                colour: k,
            });
            cracks.push(Series {
                label,
                points: r.curve.iter().map(|&(e, _, c)| (e * 100.0, c as f64, 0.0)).collect(),
                kind: Kind::Line,
                colour: k,
            });
        }
        for (what, series, ylabel, ymax) in [
            ("stress", stress, "axial stress (MPa)", smax),
            ("cracks", cracks, "microcracks (broken bonds)", cmax),
        ] {
            let fig = Figure {
                title: format!("Ar = {ar}: {what} vs axial strain ({} scale, seed {seed})", opts.scale),
                x_label: "axial strain (%)".into(),
                y_label: ylabel.into(),
                x_range: (0.0, emax * 100.0 * 1.05),
                y_range: (0.0, ymax * 1.1),
                series,
            };
            match plot::write(&fig, &dir.join(format!("{}_{what}_ar{ar}", study.name))) {
                Ok(files) => files.iter().for_each(|f| eprintln!("wrote {}", f.display())),
                Err(e) => eprintln!("figure skipped: {e}"),
            }
        }
    }
    Ok(())
}

/// The material name that applies at the study's scale (`table2` when none is given).
pub(super) fn opts_material<'a>(study: &'a StrengthStudy, opts: &StudyOptions) -> &'a str {
    let scale_material = study.scales.get(&opts.scale).and_then(|s| s.material.as_deref());
    scale_material.or(study.material.as_deref()).unwrap_or("table2")
}

/// Writes the study's outputs; `older` says which runs came from an older results
/// revision's records (`--accept-revision`), for the title and the summary.
fn summarise(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    older: Option<&str>,
    dir: &Path,
) -> Result<(), String> {
    match study.plot.as_str() {
        "curves" => return curves(study, opts, runs, dir),
        "crack_maps" => return super::failure::crack_maps(study, opts, runs, dir),
        "mode_map" => return super::failure::mode_map(study, opts, runs, dir),
        _ => {}
    }
    let value = |r: &StrengthRun| -> Option<f64> {
        match study.plot.as_str() {
            "crack_initiation" => r.crack_initiation.map(|v| v / 1e6),
            _ => Some(r.ucs / 1e6),
        }
    };
    let label = if study.plot == "crack_initiation" {
        "crack-initiation stress (MPa)"
    } else {
        "compressive strength (MPa)"
    };
    let intact: Vec<f64> = runs.iter().filter(|r| r.key.count == 0).filter_map(value).collect();
    let (i_mean, i_sd) = if intact.is_empty() { (f64::NAN, 0.0) } else { mean_sd(&intact) };
    let mut csv = String::from("aspect_ratio,paper_N,N,b_um,p,q,mean_MPa,sd_MPa,seeds\n");
    csv.push_str(&format!("0,0,0,0,0,0,{i_mean:.2},{i_sd:.2},{}\n", intact.len()));
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let mut pmax: f64 = 0.01;
    for (k, &ar) in study.aspect_ratios.iter().enumerate() {
        let mut groups: BTreeMap<(usize, String), Vec<&StrengthRun>> = BTreeMap::new();
        for r in runs.iter().filter(|r| r.key.count > 0 && r.key.aspect_ratio == ar) {
            groups.entry((r.key.paper_count, format!("{:.2}", r.key.semi_minor * 1e6))).or_default().push(r);
        }
        let mut pts = vec![(0.0, i_mean, i_sd)];
        for ((n, b), g) in &groups {
            let v: Vec<f64> = g.iter().filter_map(|r| value(r)).collect();
            if v.is_empty() {
                continue;
            }
            let (m, sd) = mean_sd(&v);
            let p = g.iter().map(|r| r.key.p).sum::<f64>() / g.len() as f64;
            pmax = pmax.max(p);
            pts.push((p, m, sd));
            csv.push_str(&format!(
                "{ar},{n},{},{b},{p:.5},{:.5},{m:.2},{sd:.2},{}\n",
                g[0].key.count,
                g[0].key.q,
                v.len()
            ));
            rows.push(
                serde_json::json!({"aspect_ratio": ar, "paper_N": n, "N": g[0].key.count, "b_um": b, "p": p,
                "value_MPa": {"mean": m, "sd": sd, "seeds": v.len()}}),
            );
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series {
            label: format!("Ar = {ar}"),
            points: pts.clone(),
            kind: Kind::Points,
            colour: k,
        });
        series.push(Series { label: String::new(), points: pts, kind: Kind::ThinLine, colour: k });
    }
    let summary = serde_json::json!({
        "study": study.name, "scale": opts.scale, "property": study.plot,
        "material": opts_material(study, opts),
        "intact_MPa": {"mean": i_mean, "sd": i_sd, "seeds": intact.len()}, "rows": rows,
        "older_records": older,
    });
    super::write_summary(dir, summary)?;
    write_atomic(&dir.join(format!("{}.csv", study.name)), &csv)?;
    let fig = Figure {
        title: match older {
            None => format!("{} ({} scale)", study.title, opts.scale),
            Some(o) => format!("{} ({} scale; {o})", study.title, opts.scale),
        },
        x_label: "pore content p".into(),
        y_label: label.into(),
        x_range: (0.0, pmax * 1.1),
        // The intact specimen's point is usually the highest.
        y_range: (0.0, plot::y_top(&series, 1.0) * 1.1),
        series,
    };
    match plot::write(&fig, &dir.join(&study.name)) {
        Ok(files) => files.iter().for_each(|f| eprintln!("wrote {}", f.display())),
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    print!("{csv}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig8() -> (StrengthStudy, std::path::PathBuf) {
        let path = crate::project_root().join("studies/fig8.json");
        (super::super::spec::load(&path).expect("studies/fig8.json loads"), path)
    }

    #[test]
    fn platen_friction_is_optional_checked_and_reaches_the_ucs_config() {
        let (mut study, path) = fig8();
        assert_eq!(study.test.platen_friction, None);
        assert_eq!(study.test.config().platen_friction, UcsConfig::default().platen_friction);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        let json = serde_json::to_string(&study.test).unwrap();
        assert!(!json.contains("platen_friction"), "{json}");
        study.test.platen_friction = Some(0.7);
        assert!(study.validate(&path).is_ok());
        assert_eq!(study.test.config().platen_friction, 0.7);
        for bad in [-0.1, f64::NAN] {
            study.test.platen_friction = Some(bad);
            let e = study.validate(&path).unwrap_err();
            assert!(e.contains("test.platen_friction"), "{e}");
        }
    }

    #[test]
    fn a_scale_may_set_its_own_platen_speed() {
        let (mut study, path) = fig8();
        let nominal = study.test.platen_speed;
        let paper = study.scales["paper"].clone();
        assert_eq!(paper.platen_speed, None);
        assert_eq!(study.test.at(&paper).config().platen_speed, nominal);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        let json = serde_json::to_string(&paper).unwrap();
        assert!(!json.contains("platen_speed"), "{json}");
        let quick = study.scales.get_mut("quick").unwrap();
        quick.platen_speed = Some(0.1);
        let at_quick = study.test.at(&study.scales["quick"]);
        assert_eq!(at_quick.config().platen_speed, 0.1);
        assert_eq!(
            (at_quick.ramp_steps, at_quick.elastic_factor),
            (study.test.ramp_steps, study.test.elastic_factor)
        );
        assert!(study.validate(&path).is_ok());
        for bad in [0.0, -0.1, f64::NAN] {
            study.scales.get_mut("quick").unwrap().platen_speed = Some(bad);
            let e = study.validate(&path).unwrap_err();
            assert!(e.contains("scales.quick.platen_speed"), "{e}");
        }
    }

    #[test]
    fn the_material_is_optional_and_checked() {
        let (mut study, path) = fig8();
        assert_eq!(study.material, None);
        // Absent, it is not serialised: the fingerprints of existing caches stay as they were.
        assert!(!serde_json::to_string(&study).unwrap().contains("material"));
        study.material = Some("calibrated".into());
        assert!(study.validate(&path).is_ok());
        study.material = Some("studies/materials/nothing-here.json".into());
        let e = study.validate(&path).unwrap_err();
        assert!(e.contains("field `material`") && e.contains("nothing-here.json"), "{e}");
    }

    #[test]
    fn damage_allowance_is_optional_checked_and_reaches_the_ucs_config() {
        let (mut study, path) = fig8();
        assert_eq!(study.test.config().adaptive, AdaptiveLoading::RECOMMENDED_POROUS);
        let json = serde_json::to_string(&study.test).unwrap();
        assert!(!json.contains("damage_allowance"), "{json}");
        study.test.damage_allowance = Some(0.0025);
        assert!(study.validate(&path).is_ok());
        assert_eq!(study.test.config().adaptive.damage_allowance, 0.0025);
        assert_eq!(
            study.test.config().adaptive.elastic_factor,
            AdaptiveLoading::RECOMMENDED_POROUS.elastic_factor
        );
        for bad in [-0.1, 0.2, f64::NAN] {
            study.test.damage_allowance = Some(bad);
            let e = study.validate(&path).unwrap_err();
            assert!(e.contains("test.damage_allowance"), "{e}");
        }
    }
}
