//! Modulus studies (paper Fig 13): for each seed one packed specimen; the intact specimen
//! and every pore setting (N, b2 over the Table 4 grid, each aspect ratio by eq 10) carved
//! from it and loaded elastically; E/E0 against the pore density 3p + q beside the
//! homogenisation schemes.

use super::cost::{pore_area, run_cost};
use super::material;
use super::runner::{run_jobs, write_atomic, Job};
use super::spec::{ModulusStudy, PoreScale};
use super::specimens::LazySpecimen;
use super::StudyOptions;
use crate::plot::{self, Figure, Kind, Series};
use dem_defects::{
    carve, equal_content_semi_minor, place, BoundaryPolicy, OverlapPolicy, Placement, PoreSpec,
};
use dem_pack::Assembly;
use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// What identifies a run of a pore study: the specimen seed and the pore setting carved into
/// it, with the nominal pore measures. Shared by the modulus and the strength runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoreRunKey {
    /// Seed of the specimen (and of the pore draw with the setting).
    pub seed: u64,
    /// Aspect ratio, 0 for the intact specimen.
    pub aspect_ratio: f64,
    /// Pore count actually placed.
    pub count: usize,
    /// Paper's Table 4 count this setting stands for.
    pub paper_count: usize,
    /// Semi-minor axis (m).
    pub semi_minor: f64,
    /// Nominal pore content p (eq 9).
    pub p: f64,
    /// Eccentricity q (eq 13).
    pub q: f64,
}

impl PoreRunKey {
    /// The key of seed `seed` and setting `(aspect ratio, count, paper count, semi-minor axis)`
    /// with the pore measures of its carve report.
    pub(super) fn new(
        seed: u64,
        setting: (f64, usize, usize, f64),
        report: &dem_defects::CarveReport,
    ) -> Self {
        let (aspect_ratio, count, paper_count, semi_minor) = setting;
        PoreRunKey {
            seed,
            aspect_ratio,
            count,
            paper_count,
            semi_minor,
            p: report.content,
            q: report.eccentricity,
        }
    }
}

/// One elastic run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModulusRun {
    /// Seed and pore setting.
    #[serde(flatten)]
    pub key: PoreRunKey,
    /// Removed solid area over specimen area.
    pub removed_fraction: f64,
    /// Young's modulus from the platen strain (Pa).
    pub youngs_modulus: f64,
    /// Young's modulus from the gauge strain (Pa).
    pub youngs_modulus_gauge: f64,
    /// Particles in the test.
    pub particles: usize,
    /// Steps of the test.
    pub steps: u64,
    /// Wall-clock seconds of the test.
    pub seconds: f64,
}

/// Runs the study (read from `source`, named in errors) at the chosen scale into `dir`.
pub fn run(study: &ModulusStudy, opts: &StudyOptions, source: &Path, dir: &Path) -> Result<(), String> {
    let scale = study.scales.get(&opts.scale).ok_or_else(|| {
        format!("study {} has no scale '{}' (has: {:?})", study.name, opts.scale, study.scales.keys())
    })?;
    let seeds: Vec<u64> = match opts.seeds {
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    // Every run is a UCS run: the UCS set-up revision is part of the cache's fingerprint.
    let test = study.test.at(scale);
    let material = material::resolve(material::of_scale(study.material.as_deref(), scale), source)?;
    let settings = (scale, &study.aspect_ratios, &study.pores, &test, dem_tests::ucs::SETUP_REVISION);
    let fp = material::cache_fingerprint(material.as_ref(), &settings);
    let cache = dir.join(format!("cache-{}-{fp}", opts.scale));
    std::fs::create_dir_all(cache.join("specimens")).map_err(|e| e.to_string())?;
    eprintln!(
        "study {} at scale '{}': {} seed(s), specimen {:.1} x {:.1} mm at resolution {}",
        study.name,
        opts.scale,
        seeds.len(),
        scale.specimen.width * 1e3,
        scale.specimen.height * 1e3,
        scale.specimen.resolution
    );
    // A local, unsharded run places every pore setting before the first job (packing each seed's
    // specimen once), so an unplaceable grid stops the study before any run; shards and cluster
    // planning pack nothing up front, and a setting that cannot be placed fails as its run.
    let validate = opts.plan.is_none() && !opts.merge && opts.shard.1 == 1;
    let mut jobs: Vec<Job<ModulusRun>> = Vec::new();
    for &seed in &seeds {
        let lazy = LazySpecimen::new(scale, material, seed, &cache.join("specimens"));
        let asm = lazy.clone();
        jobs.push(Job {
            id: format!("s{seed}-intact"),
            cost: setting_cost(scale, test.strain, None),
            work: Box::new(move || measure(&*asm.get()?, &[], test, seed, 0.0, 0, 0, 0.0)),
        });
        for setting in pore_settings(&study.aspect_ratios, scale, seed)? {
            if validate {
                placed(&*lazy.get()?, &setting, &study.pores, source)?;
            }
            let lazy = lazy.clone();
            let policy = study.pores.clone();
            let source = source.to_path_buf();
            let s = setting.clone();
            jobs.push(Job {
                cost: setting_cost(scale, test.strain, Some(&setting)),
                id: setting.id,
                work: Box::new(move || {
                    let asm = lazy.get()?;
                    let pores = placed(&asm, &s, &policy, &source)?;
                    measure(&asm, &pores, test, seed, s.aspect_ratio, s.count, s.paper_count, s.semi_minor)
                }),
            });
        }
    }
    let total = jobs.len();
    eprintln!("{total} elastic runs on {} job thread(s); finished runs are reused", opts.jobs);
    let results = run_jobs(&cache, jobs, opts)?;
    let failed: Vec<String> = results.iter().filter(|r| r.1.is_err()).map(|r| r.0.clone()).collect();
    let runs: Vec<ModulusRun> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    if !opts.summarises() {
        if opts.plan.is_none() {
            eprintln!(
                "shard {}/{} done; `cargo xtask study merge {}` when every shard has finished",
                opts.shard.0, opts.shard.1, study.name
            );
        }
        return shard_outcome(&failed, failed.len() + runs.len());
    }
    summarise(study, opts, scale, &runs, dir)?;
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} of {total} runs failed: {failed:?} (see runs/*.failed.txt)", failed.len()))
    }
}

/// Expected cost of a run of a pore study at `scale` loaded to `strain` (relative; the
/// strength runs use the same estimate): solid area without the setting's pores, loaded over
/// the specimen height times the strain.
pub(super) fn setting_cost(scale: &PoreScale, strain: f64, setting: Option<&PoreSetting>) -> f64 {
    let sp = scale.specimen;
    let pores = setting.map_or(0.0, |s| pore_area(s.count, s.aspect_ratio, s.semi_minor));
    run_cost(sp.width * sp.height - pores, sp.height * strain, sp.resolution)
}

/// What a shard reports: success, or the failed runs (the shard is then not complete, and
/// `--resubmit-missing` reruns it).
pub(super) fn shard_outcome(failed: &[String], total: usize) -> Result<(), String> {
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} of {total} runs of this shard failed: {failed:?} (see runs/*.failed.txt)",
            failed.len()
        ))
    }
}

/// One pore setting of a study: Table 4's (N, b2) mapped to an aspect ratio by eq 10 and to
/// the scale's pore count.
#[derive(Debug, Clone)]
pub(super) struct PoreSetting {
    /// Job id.
    pub id: String,
    /// Aspect ratio b/a.
    pub aspect_ratio: f64,
    /// Table 4 count N.
    pub paper_count: usize,
    /// Count placed at this scale (`N * count_scale`, at least 1).
    pub count: usize,
    /// Semi-minor axis at this aspect ratio (m), equal content with b2 at Ar = 0.5.
    pub semi_minor: f64,
    /// Seed of the pore draw.
    pub pore_seed: u64,
}

/// The pore settings of a scale for one specimen seed, in a fixed order.
pub(super) fn pore_settings(
    aspect_ratios: &[f64],
    scale: &PoreScale,
    seed: u64,
) -> Result<Vec<PoreSetting>, String> {
    let mut out = Vec::new();
    for (ai, &ar) in aspect_ratios.iter().enumerate() {
        for &n in &scale.counts {
            for &b2 in &scale.b2_um {
                out.push(PoreSetting {
                    id: format!("s{seed}-ar{ar}-n{n}-b{b2}"),
                    aspect_ratio: ar,
                    paper_count: n,
                    count: ((n as f64 * scale.count_scale).round() as usize).max(1),
                    semi_minor: equal_content_semi_minor(b2 * 1e-6, 0.5, ar).map_err(|e| e.to_string())?,
                    pore_seed: seed * 1_000_003 + ai as u64 * 10_007 + n as u64 * 101 + b2 as u64,
                });
            }
        }
    }
    Ok(out)
}

/// Places `count` pores of aspect ratio `ar` and semi-minor axis `b` in the specimen, by the
/// study's overlap and boundary policy.
pub(super) fn place_for(
    asm: &Assembly,
    count: usize,
    ar: f64,
    b: f64,
    pore_seed: u64,
    policy: &super::spec::PorePolicy,
    r_min: f64,
) -> Result<Vec<dem_defects::Ellipse>, String> {
    let spec = PoreSpec::new(count, ar, b).map_err(|e| e.to_string())?;
    let region = dem_defects::Rect::try_new(asm.specimen.min, asm.specimen.max).map_err(|e| e.to_string())?;
    let overlap = match policy.overlap.as_str() {
        "allow" => OverlapPolicy::Allow,
        _ => OverlapPolicy::Reject { min_gap: policy.min_gap_radii * r_min },
    };
    let boundary = match policy.boundary.as_str() {
        "fully_inside" => BoundaryPolicy::FullyInside,
        _ => BoundaryPolicy::CentreInside,
    };
    let placement = Placement::new(region).with_overlap(overlap).with_boundary(boundary);
    place(&spec, &placement, pore_seed).map_err(|e| e.to_string())
}

/// The pores of `setting` placed in the packed specimen, before any run starts: a grid that
/// cannot be placed stops the study with an error naming the study file and the setting.
pub(super) fn placed(
    asm: &Assembly,
    setting: &PoreSetting,
    policy: &super::spec::PorePolicy,
    source: &Path,
) -> Result<Vec<dem_defects::Ellipse>, String> {
    let r_min = asm.world.particles().min_radius();
    let s = setting;
    place_for(asm, s.count, s.aspect_ratio, s.semi_minor, s.pore_seed, policy, r_min).map_err(|e| {
        format!(
            "{}: the pore grid cannot be placed: setting {} ({} pores of Ar = {}, b = {:.1} um, policy \
             overlap {:?} with gap {} radii, boundary {:?}) in the packed specimen: {e}",
            source.display(),
            s.id,
            s.count,
            s.aspect_ratio,
            s.semi_minor * 1e6,
            policy.overlap,
            policy.min_gap_radii,
            policy.boundary
        )
    })
}

/// Carves `pores` from a copy of the specimen and measures its modulus.
#[allow(clippy::too_many_arguments)]
fn measure(
    asm: &Assembly,
    pores: &[dem_defects::Ellipse],
    test: super::spec::ElasticTest,
    seed: u64,
    aspect_ratio: f64,
    count: usize,
    paper_count: usize,
    semi_minor: f64,
) -> Result<ModulusRun, String> {
    let mut a = asm.clone();
    let area = a.specimen.area();
    let report = carve(&mut a.world, pores, area).map_err(|e| e.to_string())?;
    let cfg = UcsConfig {
        platen_speed: test.platen_speed,
        ramp_steps: test.ramp_steps,
        sample_every: test.sample_every,
        stop: StopRule::Strain(test.strain),
        modulus_window: ModulusWindow::Strain(test.window_from, test.strain),
        ..UcsConfig::default()
    };
    let r = run_ucs(&a, &cfg).map_err(|e| e.to_string())?;
    let e = r.properties.youngs_modulus.ok_or("too few samples in the modulus window")?;
    let eg = r.properties.youngs_modulus_gauge.ok_or("too few samples in the modulus window")?;
    Ok(ModulusRun {
        key: PoreRunKey::new(seed, (aspect_ratio, count, paper_count, semi_minor), &report),
        removed_fraction: report.removed_solid_fraction,
        youngs_modulus: e,
        youngs_modulus_gauge: eg,
        particles: r.particles,
        steps: r.steps,
        seconds: r.seconds,
    })
}

/// Mean and sample standard deviation.
pub(crate) fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd =
        if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, sd)
}

fn summarise(
    study: &ModulusStudy,
    opts: &StudyOptions,
    scale: &PoreScale,
    runs: &[ModulusRun],
    dir: &Path,
) -> Result<(), String> {
    let e0: BTreeMap<u64, f64> =
        runs.iter().filter(|r| r.key.count == 0).map(|r| (r.key.seed, r.youngs_modulus)).collect();
    // Group the pore runs by setting over seeds.
    let mut groups: BTreeMap<(String, usize, String), Vec<&ModulusRun>> = BTreeMap::new();
    for r in runs.iter().filter(|r| r.key.count > 0 && e0.contains_key(&r.key.seed)) {
        groups
            .entry((
                format!("{}", r.key.aspect_ratio),
                r.key.paper_count,
                format!("{:.1}", r.key.semi_minor * 1e6),
            ))
            .or_default()
            .push(r);
    }
    let mut csv = String::from("aspect_ratio,paper_N,N,b_um,p,q,density,E_over_E0_mean,E_over_E0_sd,seeds,mori_tanaka,self_consistent\n");
    let mut rows = Vec::new();
    for ((ar, n, b), g) in &groups {
        let ratio: Vec<f64> = g.iter().map(|r| r.youngs_modulus / e0[&r.key.seed]).collect();
        let (m, sd) = mean_sd(&ratio);
        let (p, q) = (g[0].key.p, g[0].key.q);
        let density = 3.0 * p + q;
        let mt = homog::mori_tanaka(p, q).unwrap_or(f64::NAN);
        let sc = homog::self_consistent(p, q).unwrap_or(f64::NAN);
        csv.push_str(&format!(
            "{ar},{n},{},{b},{p:.6},{q:.6},{density:.6},{m:.5},{sd:.5},{},{mt:.5},{sc:.5}\n",
            g[0].key.count,
            g.len()
        ));
        rows.push(serde_json::json!({
            "aspect_ratio": g[0].key.aspect_ratio, "paper_N": n, "N": g[0].key.count, "b_um": g[0].key.semi_minor * 1e6,
            "p": p, "q": q, "density": density,
            "E_over_E0": {"mean": m, "sd": sd, "seeds": g.len()},
            "mori_tanaka": mt, "self_consistent": sc,
        }));
    }
    let e0s: Vec<f64> = e0.values().copied().collect();
    let (e0m, e0sd) = mean_sd(&e0s);
    let summary = serde_json::json!({
        "study": study.name,
        "scale": opts.scale,
        "material": study.material.as_deref().unwrap_or("table2"),
        "specimen": scale.specimen,
        "seeds": e0.keys().collect::<Vec<_>>(),
        "E0_GPa": {"mean": e0m / 1e9, "sd": e0sd / 1e9, "seeds": e0s.len()},
        "modulus": "platen-strain secant-free fit over the strain window of the elastic test",
        "rows": rows,
    });
    super::write_summary(dir, summary)?;
    write_atomic(&dir.join(format!("{}.csv", study.name)), &csv)?;

    let dmax = rows.iter().filter_map(|r| r["density"].as_f64()).fold(0.05, f64::max) * 1.1;
    let mut series = Vec::new();
    let curve = |label: &str, f: &dyn Fn(f64) -> Option<f64>, colour, kind| Series {
        label: label.into(),
        points: (0..=100)
            .filter_map(|k| {
                let x = dmax * k as f64 / 100.0;
                f(x).map(|y| (x, y, 0.0))
            })
            .collect(),
        kind,
        colour,
    };
    // Theory along the ray of each aspect ratio: q/p = (1 - Ar)^2 / Ar, so p = d / (3 + q/p).
    let ray = |ar: f64| (1.0 - ar).powi(2) / ar;
    let y_min = 0.5;
    let sc = |d: f64| homog::self_consistent(d / 3.0, 0.0).ok().filter(|&y| y >= y_min);
    series.push(curve("Self-consistent (eq 15)", &sc, 5, Kind::Line));
    series.push(curve("Non-interaction", &|d| homog::non_interaction(d / 3.0, 0.0).ok(), 4, Kind::ThinLine));
    for (k, &ar) in study.aspect_ratios.iter().enumerate() {
        let r = ray(ar);
        series.push(curve(
            &format!("Mori-Tanaka (eq 14), Ar = {ar}"),
            &|d| {
                let p = d / (3.0 + r);
                homog::mori_tanaka(p, r * p).ok()
            },
            k,
            Kind::ThinLine,
        ));
        let pts: Vec<(f64, f64, f64)> = rows
            .iter()
            .filter(|row| row["aspect_ratio"].as_f64() == Some(ar))
            .map(|row| {
                (
                    row["density"].as_f64().unwrap(),
                    row["E_over_E0"]["mean"].as_f64().unwrap(),
                    row["E_over_E0"]["sd"].as_f64().unwrap(),
                )
            })
            .collect();
        series.push(Series { label: format!("DEM, Ar = {ar}"), points: pts, kind: Kind::Points, colour: k });
    }
    let fig = Figure {
        title: format!("E/E0 vs pore density ({} scale, E0 = {:.0} GPa)", opts.scale, e0m / 1e9),
        x_label: "pore density 3p + q".into(),
        y_label: "E / E0".into(),
        x_range: (0.0, dmax),
        y_range: (y_min, 1.02),
        series,
    };
    match plot::write(&fig, &dir.join(&study.name)) {
        Ok(files) => {
            for f in files {
                eprintln!("wrote {}", f.display());
            }
        }
        Err(e) => eprintln!("figure skipped: {e}"),
    }
    eprintln!("wrote {}", dir.join("summary.json").display());
    println!(
        "{}",
        serde_json::json!({"study": study.name, "scale": opts.scale, "runs": runs.len(), "E0_GPa": e0m / 1e9})
    );
    Ok(())
}
