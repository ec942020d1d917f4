//! Modulus studies (paper Fig 13): for each seed one packed specimen; the intact specimen
//! and every pore setting (N, b2 over the Table 4 grid, each aspect ratio by eq 10) carved
//! from it and loaded elastically; E/E0 against the pore density 3p + q beside the
//! homogenisation schemes.

use crate::material;
use crate::pores::{placed, pore_settings, setting_cost, PoreRunKey};
use crate::recipe::carve_pores;
use crate::records::Records;
use crate::run_file::write_text;
use crate::runner::shard_outcome;
use crate::runner::{run_jobs_recorded, Job};
use crate::spec::{ModulusMethod, ModulusStudy, PoreScale};
use crate::specimens::LazySpecimen;
use crate::stats::mean_sd;
use crate::StudyOptions;
use dem_pack::Assembly;
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::elastic::{run_static_ucs, StaticUcsConfig};
use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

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
    /// Steps of the test (0 for a static solve).
    pub steps: u64,
    /// Wall-clock seconds of the test.
    pub seconds: f64,
}

/// Runs the study (read from `source`, named in errors) at the chosen scale into `dir`.
pub fn run(
    study: &ModulusStudy,
    opts: &StudyOptions,
    source: &Path,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let scale = study.scales.get(&opts.scale).ok_or_else(|| {
        format!("study {} has no scale '{}' (has: {:?})", study.name, opts.scale, study.scales.keys())
    })?;
    let seeds: Vec<u64> = match opts.seeds {
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    // Every run is a UCS run: the UCS set-up revision is part of the cache's fingerprint.
    let test = study.test.at(scale);
    let material = material::resolve(scale.material_or(study.material.as_deref()), source)?;
    // Whether a scale keeps records does not change its runs, so not their fingerprint.
    let fingerprinted = PoreScale { records: false, ..scale.clone() };
    let settings =
        (&fingerprinted, &study.aspect_ratios, &study.pores, &test, dem_tests::ucs::SETUP_REVISION);
    let method = study.method;
    // The dynamic runs keep the fingerprint they had before the static method existed.
    let fingerprint_at = |revision: u32| match method {
        ModulusMethod::Dynamic => material::cache_fingerprint_at(material.as_ref(), &settings, revision),
        ModulusMethod::Static => {
            let solver = dem_tests::elastic::SOLVER_REVISION;
            let steps = ("first step to window_from", STATIC_LOAD_STEPS);
            let static_settings = (settings, "static", steps, solver);
            material::cache_fingerprint_at(material.as_ref(), &static_settings, revision)
        }
    };
    let fp = fingerprint_at(crate::fingerprint::RESULTS_REVISION);
    let cache = dir.join(format!("cache-{}-{fp}", opts.scale));
    std::fs::create_dir_all(cache.join("specimens")).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    // Committed records, named as the strength studies' are (a modulus run is compact already).
    let records = scale.records.then(|| {
        let name = format!("{}-{}", study.name, opts.scale);
        Records::new(&opts.records, &name, fingerprint_at, &opts.accept_revisions, ModulusRun::clone)
    });
    if let Some(r) = &records {
        opts.observer.note(format!("records of finished runs: {}", r.dir.display()));
    }
    // A run already in the cache or the records needs no specimen and no placement check.
    let finished = |id: &str| {
        cache.join("runs").join(format!("{id}.json")).is_file() || records.as_ref().is_some_and(|r| r.has(id))
    };
    opts.observer.note(format!(
        "study {} at scale '{}': {} seed(s), specimen {:.1} x {:.1} mm at resolution {}",
        study.name,
        opts.scale,
        seeds.len(),
        scale.specimen.width * 1e3,
        scale.specimen.height * 1e3,
        scale.specimen.resolution
    ));
    // A local, unsharded run places every pore setting before the first job (packing each seed's
    // specimen once), so an unplaceable grid stops the study before any run; shards and cluster
    // planning pack nothing up front, and a setting that cannot be placed fails as its run.
    let validate = opts.plan.is_none() && !opts.merge && opts.shard.1 == 1;
    let mut jobs: Vec<Job<ModulusRun>> = Vec::new();
    for &seed in &seeds {
        let lazy =
            LazySpecimen::observed(scale, material, seed, &cache.join("specimens"), opts.observer.clone());
        let asm = lazy.clone();
        jobs.push(Job {
            id: format!("s{seed}-intact"),
            cost: setting_cost(scale, test.strain, None),
            work: Box::new(move || measure(&*asm.get()?, &[], test, method, seed, (0.0, 0, 0, 0.0))),
        });
        for setting in pore_settings(&study.aspect_ratios, scale, seed)? {
            if validate && !finished(&setting.id) {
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
                    let setting = (s.aspect_ratio, s.count, s.paper_count, s.semi_minor);
                    measure(&asm, &pores, test, method, seed, setting)
                }),
            });
        }
    }
    let total = jobs.len();
    opts.observer.send(crate::events::StudyEvent::RunsPlanned {
        kind: "elastic".into(),
        total,
        jobs: opts.jobs,
    });
    let results = run_jobs_recorded(&cache, jobs, opts, records.as_ref())?;
    let failed: Vec<String> = results.iter().filter(|r| r.1.is_err()).map(|r| r.0.clone()).collect();
    let provenance = records.as_ref().map(|r| r.provenance(results.iter().map(|x| x.0.as_str())));
    let runs: Vec<ModulusRun> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    if !opts.summarises() {
        if opts.plan.is_none() {
            opts.observer.note(format!(
                "shard {}/{} done; `cargo xtask study merge {}` when every shard has finished",
                opts.shard.0, opts.shard.1, study.name
            ));
        }
        return shard_outcome(&failed, failed.len() + runs.len());
    }
    summarise(study, opts, scale, &runs, provenance.as_ref(), dir)?;
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} of {total} runs failed: {failed:?} (see runs/*.failed.txt)", failed.len()).into())
    }
}

/// Load steps of a static run: the first to the fit window's lower end `window_from`, the
/// others evenly from there to the test's strain, so that every step lies in the window.
/// (Six even steps from zero fit the same four strains, at 34 factorisations of a 67k-disk
/// specimen against 20, and E within 5e-4 of these.)
pub const STATIC_LOAD_STEPS: usize = 4;

/// Carves `pores` from a copy of the specimen and measures its modulus by `method`;
/// `setting` is (aspect ratio, count, paper count, semi-minor axis).
fn measure(
    asm: &Assembly,
    pores: &[dem_defects::Ellipse],
    test: crate::spec::ElasticTest,
    method: ModulusMethod,
    seed: u64,
    setting: (f64, usize, usize, f64),
) -> Result<ModulusRun, crate::StudyError> {
    let mut a = asm.clone();
    let report = carve_pores(&mut a, pores).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let (e, eg, particles, steps, seconds) = match method {
        ModulusMethod::Dynamic => {
            let cfg = UcsConfig {
                platen_speed: test.platen_speed,
                ramp_steps: test.ramp_steps,
                sample_every: test.sample_every,
                stop: StopRule::Strain(test.strain),
                modulus_window: ModulusWindow::Strain(test.window_from, test.strain),
                ..UcsConfig::default()
            };
            let r = run_ucs(&a, &cfg).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            let e = r.properties.youngs_modulus.ok_or("too few samples in the modulus window")?;
            let eg = r.properties.youngs_modulus_gauge.ok_or("too few samples in the modulus window")?;
            (e, eg, r.particles, r.steps, r.seconds)
        }
        ModulusMethod::Static => {
            let cfg = StaticUcsConfig {
                strain: test.strain,
                load_steps: STATIC_LOAD_STEPS,
                first_strain: (test.window_from > 0.0).then_some(test.window_from),
                // Every step: the seating strain may lift the last one above `strain`.
                window: (test.window_from, 1.0),
                ..StaticUcsConfig::default()
            };
            let r = run_static_ucs(&a, &cfg).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            (r.youngs_modulus, r.youngs_modulus_gauge, r.particles, 0, r.solve_seconds)
        }
    };
    Ok(ModulusRun {
        key: PoreRunKey::new(seed, setting, &report),
        removed_fraction: report.removed_solid_fraction,
        youngs_modulus: e,
        youngs_modulus_gauge: eg,
        particles,
        steps,
        seconds,
    })
}

/// Mean and sample standard deviation.
fn summarise(
    study: &ModulusStudy,
    opts: &StudyOptions,
    scale: &PoreScale,
    runs: &[ModulusRun],
    provenance: Option<&crate::records::RecordsProvenance>,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let e0: BTreeMap<u64, f64> =
        runs.iter().filter(|r| r.key.count == 0).map(|r| (r.key.seed, r.youngs_modulus)).collect();
    // Group the pore runs by setting over seeds: the exact aspect ratio, count and semi-minor
    // axis (positive floats order as their bits do).
    let mut groups: BTreeMap<(u64, usize, u64), Vec<&ModulusRun>> = BTreeMap::new();
    for r in runs.iter().filter(|r| r.key.count > 0 && e0.contains_key(&r.key.seed)) {
        groups
            .entry((r.key.aspect_ratio.to_bits(), r.key.paper_count, r.key.semi_minor.to_bits()))
            .or_default()
            .push(r);
    }
    let mut csv = String::from(
        "aspect_ratio,paper_N,N,b_um,p,q,density,E_over_E0_mean,E_over_E0_sd,seeds,mori_tanaka,self_consistent,non_interaction,differential\n",
    );
    let mut rows: Vec<ModulusRow> = Vec::new();
    for ((_, n, _), g) in &groups {
        let (ar, b) = (g[0].key.aspect_ratio, format!("{:.1}", g[0].key.semi_minor * 1e6));
        let ratio: Vec<f64> = g.iter().map(|r| r.youngs_modulus / e0[&r.key.seed]).collect();
        let (m, sd) = mean_sd(&ratio);
        let (p, q) = (g[0].key.p, g[0].key.q);
        let density = 3.0 * p + q;
        let mt = homog::mori_tanaka(p, q).unwrap_or(f64::NAN);
        let sc = homog::self_consistent(p, q).unwrap_or(f64::NAN);
        let ni = homog::non_interaction(p, q).unwrap_or(f64::NAN);
        let df = homog::differential(p, q).unwrap_or(f64::NAN);
        csv.push_str(&format!(
            "{ar},{n},{},{b},{p:.6},{q:.6},{density:.6},{m:.5},{sd:.5},{},{mt:.5},{sc:.5},{ni:.5},{df:.5}\n",
            g[0].key.count,
            g.len()
        ));
        rows.push(ModulusRow {
            e_over_e0: SeedStats { mean: m, sd, seeds: g.len() },
            count: g[0].key.count,
            aspect_ratio: ar,
            b_um: g[0].key.semi_minor * 1e6,
            density,
            differential: df,
            mori_tanaka: mt,
            non_interaction: ni,
            p,
            paper_count: *n,
            q,
            self_consistent: sc,
        });
    }
    let e0s: Vec<f64> = e0.values().copied().collect();
    let (e0m, e0sd) = mean_sd(&e0s);
    let claims = scheme_claims(&rows);
    let head = format!(
        "{} runs; {}. E0 = {:.1} +- {:.1} GPa ({} seeds).",
        runs.len(),
        crate::records::RecordsProvenance::line_of(provenance),
        e0m / 1e9,
        e0sd / 1e9,
        e0s.len()
    );
    write_text(&dir.join("claims.md"), &claims_markdown(&claims, &head))?;
    let summary = serde_json::json!({
        "study": study.name,
        "scale": opts.scale,
        "material": study.material.as_deref().unwrap_or("table2"),
        "specimen": scale.specimen,
        "seeds": e0.keys().collect::<Vec<_>>(),
        "E0_GPa": {"mean": e0m / 1e9, "sd": e0sd / 1e9, "seeds": e0s.len()},
        "modulus": "platen-strain secant-free fit over the strain window of the elastic test",
        "claims": claims, "records": provenance,
        "rows": serde_json::to_value(&rows)?,
    });
    crate::provenance::write_summary(dir, summary)?;
    write_text(&dir.join(format!("{}.csv", study.name)), &csv)?;

    let dmax = rows.iter().map(|r| r.density).filter(|d| d.is_finite()).fold(0.05, f64::max) * 1.1;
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
        // The differential scheme depends on the shape (q/p), so it has a curve per Ar.
        let r = ray(ar);
        let label = format!("Differential, Ar = {ar}");
        series.push(curve(
            &label,
            &|d| homog::differential(d / (3.0 + r), r * d / (3.0 + r)).ok(),
            k,
            Kind::Line,
        ));
    }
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
            .filter(|row| row.aspect_ratio == ar)
            .map(|row| (row.density, row.e_over_e0.mean, row.e_over_e0.sd))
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
                opts.observer.wrote(f);
            }
        }
        Err(e) => opts.observer.note(format!("figure skipped: {e}")),
    }
    opts.observer.wrote(dir.join("summary.json"));
    opts.observer.send(crate::events::StudyEvent::Table(format!(
        "{}",
        serde_json::json!({"study": study.name, "scale": opts.scale, "runs": runs.len(), "E0_GPa": e0m / 1e9})
    )));
    Ok(())
}

/// The seed mean, standard deviation and number of seeds of a measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeedStats {
    /// Mean over the seeds.
    pub mean: f64,
    /// Standard deviation over the seeds.
    pub sd: f64,
    /// Seeds.
    pub seeds: usize,
}

/// One setting of a modulus study (Fig 13): a row of its CSV and of `summary.json`'s `rows`,
/// the fields in the order the JSON lists them (sorted by name).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModulusRow {
    /// E / E0 over the seeds, each pore run against the intact run of its seed.
    #[serde(rename = "E_over_E0")]
    pub e_over_e0: SeedStats,
    /// Pores placed.
    #[serde(rename = "N")]
    pub count: usize,
    /// Aspect ratio.
    pub aspect_ratio: f64,
    /// Semi-minor axis (um).
    pub b_um: f64,
    /// Pore density 3p + q.
    pub density: f64,
    /// The differential scheme's E/E0 (NaN, written null, where it has none).
    pub differential: f64,
    /// Mori-Tanaka's E/E0 (eq 14).
    pub mori_tanaka: f64,
    /// The non-interaction approximation's E/E0.
    pub non_interaction: f64,
    /// Pore content p (eq 9).
    pub p: f64,
    /// Table 4's count.
    #[serde(rename = "paper_N")]
    pub paper_count: usize,
    /// Eccentricity q (eq 13).
    pub q: f64,
    /// The self-consistent scheme's E/E0 (eq 15).
    pub self_consistent: f64,
}

/// Pore density below which the paper calls DEM "close to" Mori-Tanaka and self-consistent,
/// and above which "somewhat below" Mori-Tanaka (Fig 13's discussion).
const CLAIM_DENSITIES: (f64, f64) = (0.1, 0.2);

/// The paper's Fig 13 claims in numbers, per aspect ratio: at densities below 0.1 the mean
/// and largest |E/E0 - scheme| for Mori-Tanaka and self-consistent; at densities of 0.2 and
/// more the mean E/E0 - Mori-Tanaka and how many settings lie below it.
fn scheme_claims(rows: &[ModulusRow]) -> serde_json::Value {
    // Keyed by the aspect ratio as the JSON names it.
    let mut by_ar: BTreeMap<String, Vec<&ModulusRow>> = BTreeMap::new();
    for r in rows {
        by_ar.entry(format!("{}", r.aspect_ratio)).or_default().push(r);
    }
    let deviation = |set: &[&ModulusRow], scheme: fn(&ModulusRow) -> f64| {
        let d: Vec<f64> =
            set.iter().map(|r| r.e_over_e0.mean - scheme(r)).filter(|x| x.is_finite()).collect();
        if d.is_empty() {
            return serde_json::Value::Null;
        }
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let largest = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        serde_json::json!({"mean": mean, "largest_abs": largest, "below": d.iter().filter(|x| **x < 0.0).count(), "settings": d.len()})
    };
    let out: serde_json::Map<String, serde_json::Value> = by_ar
        .into_iter()
        .map(|(ar, set)| {
            let low: Vec<&ModulusRow> = set.iter().copied().filter(|r| r.density < CLAIM_DENSITIES.0).collect();
            let high: Vec<&ModulusRow> = set.iter().copied().filter(|r| r.density >= CLAIM_DENSITIES.1).collect();
            let scheme = |f: fn(&ModulusRow) -> f64| f;
            let (mt, sc, df) = (scheme(|r| r.mori_tanaka), scheme(|r| r.self_consistent), scheme(|r| r.differential));
            let claims = serde_json::json!({
                "low_density": {"below": CLAIM_DENSITIES.0, "mori_tanaka": deviation(&low, mt), "self_consistent": deviation(&low, sc)},
                "high_density": {"from": CLAIM_DENSITIES.1, "mori_tanaka": deviation(&high, mt), "self_consistent": deviation(&high, sc), "differential": deviation(&high, df)},
            });
            (ar, claims)
        })
        .collect();
    serde_json::Value::Object(out)
}

/// How near a scheme counts as "following" it at low density: the largest s.d. over five
/// seeds of a setting's E/E0 in the paper and full scales is about 0.05.
const NEAR: f64 = 0.05;

/// `claims.md`: per aspect ratio (largest first), the mean (largest |.|) of E/E0 minus each
/// scheme below density 0.1 and from 0.2, and the verdict: **met** if below 0.1 E/E0 lies
/// within [`NEAR`] of Mori-Tanaka and self-consistent at every setting and from 0.2 below
/// Mori-Tanaka at every setting (the paper's two claims), **partly met** if one holds.
fn claims_markdown(claims: &serde_json::Value, head: &str) -> String {
    let mut out = format!(
        "{head} Mean (largest |.|) of E/E0 - scheme over the settings; MT Mori-Tanaka, SC self-consistent.\n\n\
         | Ar | density < {}: - MT, settings | - SC | density >= {}: - MT, settings below MT | - SC | - differential | verdict |\n\
         |---|---|---|---|---|---|---|\n",
        CLAIM_DENSITIES.0, CLAIM_DENSITIES.1
    );
    let Some(by_ar) = claims.as_object() else { return out };
    let mut ars: Vec<(&String, &serde_json::Value)> = by_ar.iter().collect();
    ars.sort_by(|a, b| {
        let f = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
        f(b.0).total_cmp(&f(a.0))
    });
    let get = |v: &serde_json::Value, k: &str| v.get(k).and_then(|x| x.as_f64()).unwrap_or(f64::NAN);
    let count = |v: &serde_json::Value, k: &str| v.get(k).and_then(|x| x.as_u64()).unwrap_or(0);
    let cell = |v: &serde_json::Value| -> String {
        if v.is_null() {
            return "-".into();
        }
        format!("{:+.3} ({:.3})", get(v, "mean"), get(v, "largest_abs"))
    };
    for (ar, c) in ars {
        let (low, high) = (&c["low_density"], &c["high_density"]);
        let (mt_low, sc_low, mt_high) = (&low["mori_tanaka"], &low["self_consistent"], &high["mori_tanaka"]);
        let near =
            !mt_low.is_null() && get(mt_low, "largest_abs") <= NEAR && get(sc_low, "largest_abs") <= NEAR;
        let below = !mt_high.is_null() && count(mt_high, "below") == count(mt_high, "settings");
        let verdict = match (near, below) {
            (true, true) => "**met**",
            (false, false) => "**not met**",
            _ => "**partly met**",
        };
        out.push_str(&format!(
            "| {ar} | {}, {} | {} | {}, {} of {} | {} | {} | {verdict} |\n",
            cell(mt_low),
            count(mt_low, "settings"),
            cell(sc_low),
            cell(mt_high),
            count(mt_high, "below"),
            count(mt_high, "settings"),
            cell(&high["self_consistent"]),
            cell(&high["differential"]),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::scheme_claims;

    #[test]
    fn the_claims_split_the_settings_at_the_paper_densities() {
        let row = |density: f64, e: f64, mt: f64| super::ModulusRow {
            e_over_e0: super::SeedStats { mean: e, sd: 0.0, seeds: 1 },
            count: 1,
            aspect_ratio: 0.5,
            b_um: 30.0,
            density,
            differential: mt - 0.01,
            mori_tanaka: mt,
            non_interaction: f64::NAN,
            p: 0.0,
            paper_count: 1,
            q: 0.0,
            self_consistent: 1.0 - density,
        };
        // Two low settings (0.02 above and 0.01 below MT), one between, two high below MT.
        let rows = [
            row(0.05, 0.97, 0.95),
            row(0.08, 0.91, 0.92),
            row(0.15, 0.5, 0.87),
            row(0.2, 0.8, 0.83),
            row(0.3, 0.7, 0.76),
        ];
        let c = &scheme_claims(&rows)["0.5"];
        let low = &c["low_density"]["mori_tanaka"];
        assert_eq!(low["settings"], 2);
        assert!(
            (low["mean"].as_f64().unwrap() - 0.005).abs() < 1e-12
                && (low["largest_abs"].as_f64().unwrap() - 0.02).abs() < 1e-12
        );
        let high = &c["high_density"]["mori_tanaka"];
        assert_eq!((high["settings"].as_u64(), high["below"].as_u64()), (Some(2), Some(2)));
        assert!((high["mean"].as_f64().unwrap() + 0.045).abs() < 1e-12);
        // Self-consistent at 0.05 is 0.95 and at 0.08 0.92: deviations +0.02 and -0.01.
        assert!((c["low_density"]["self_consistent"]["mean"].as_f64().unwrap() - 0.005).abs() < 1e-12);
    }
}
