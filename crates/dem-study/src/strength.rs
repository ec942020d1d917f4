//! Strength studies (paper Figs 9, 11, 12): UCS tests to 80 % post-peak on the intact
//! specimen and on every pore setting carved from it; compressive strength (Fig 11) and
//! crack-initiation stress (Fig 12) against the pore content p for each aspect ratio, mean
//! and s.d. over seeds; stress-strain and crack-count curves (Fig 9). The three share their
//! runs (`runs` in the study file).

use crate::material;
use crate::pores::{placed, pore_settings, setting_cost, PoreRunKey};
use crate::recipe::carve_pores;
use crate::run_file::write_text;
use crate::runner::{run_jobs_recorded, shard_outcome, Job};
use crate::specimens::LazySpecimen;
use crate::stats::mean_sd;
use crate::strength_run::{opts_material, ConfinedMeasures, StrengthRun, StrengthStudy, UcsTest};
use crate::StudyOptions;
use dem_pack::Assembly;
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::displacement::{PeakTracker, RECORD_CELL_RADII};
use dem_tests::modes::Microcrack;
use dem_tests::session::{Session, SessionOptions};
use dem_tests::ucs::UcsRun;
use dem_tests::Tick;
use std::collections::BTreeMap;
use std::path::Path;

/// Axial strain a UCS run is expected to reach (past the peak), for the cost estimate only.
const EXPECTED_STRAIN: f64 = 3e-3;

/// Runs the UCS test of one setting; with `vtk`, through a lab session that writes ParaView
/// snapshots (the same results: the session steps the same run state); with `static_check`,
/// also the static solve of the same specimen over the strain range of the fit of E and nu.
fn measure(
    asm: &Assembly,
    pores: &[dem_defects::Ellipse],
    test: UcsTest,
    setting: (u64, f64, usize, usize, f64),
    vtk: Option<SessionOptions>,
    static_check: bool,
    observer: &crate::events::ObserverHandle,
) -> Result<StrengthRun, crate::StudyError> {
    let (seed, aspect_ratio, count, paper_count, semi_minor) = setting;
    let mut a = asm.clone();
    let report = carve_pores(&mut a, pores).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let cfg = test.config();
    let mean_radius = a.world.particles().mean_radius();
    // The positions at the latest new peak, for the displacement fields the record keeps.
    let mut peak = PeakTracker::default();
    let mut track = |run: &UcsRun, tick: &Tick| {
        if tick.new_peak {
            peak.capture(run.steps, run.world.particles().pos());
        }
    };
    let run = UcsRun::new(&a, &cfg).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let reference = run.reference.clone();
    let (r, world) = match vtk {
        None => {
            let start = std::time::Instant::now();
            let mut run = run;
            let mut stepper = dem_core::Stepper::new();
            while !run.is_done() {
                let tick = run.step(&mut stepper).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
                track(&run, &tick);
            }
            run.finish(start.elapsed().as_secs_f64())
        }
        Some(opts) => {
            let session = Session::new(run, (), &opts);
            let (run, (), seconds) =
                session.run_to_end(&opts, track).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
            run.finish(seconds)
        }
    };
    // The first sample of the highest stress: the one a new-peak tick marked.
    let peak_step = r
        .samples
        .iter()
        .fold(None::<&dem_tests::ucs::UcsSample>, |best, s| match best {
            Some(b) if b.axial_stress >= s.axial_stress => Some(b),
            _ => Some(s),
        })
        .map_or(0, |s| s.step);
    let cell = RECORD_CELL_RADII * mean_radius;
    let displacement =
        peak.fields(peak_step, r.steps, &a.specimen, cell, &reference, world.particles().pos());
    if displacement.is_none() {
        observer.note(format!(
            "  seed {seed}: the peak's positions were not kept; the run has no displacement fields"
        ));
    }
    // A static check that fails (a fit without a window, an unsolvable specimen) is reported
    // and left out; it does not cost the dynamic run.
    let checked = match static_check.then(|| dem_tests::elastic::static_check(&a, &r)) {
        Some(Ok(check)) => Some(check),
        Some(Err(e)) => {
            observer.note(format!("  static check of seed {seed} skipped: {e}"));
            None
        }
        None => None,
    };
    let p = r.properties;
    let every = (r.samples.len() / 300).max(1);
    Ok(StrengthRun {
        key: PoreRunKey::new(seed, (aspect_ratio, count, paper_count, semi_minor), &report),
        youngs_modulus: p.youngs_modulus,
        poisson_ratio: p.poisson_ratio,
        static_check: checked,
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
        crack_list: None,
        displacement,
        confined: cfg.confinement.map(|c| {
            let sides = r.samples.iter().map(|s| s.axial_stress).zip(r.lateral_stress.iter().copied());
            ConfinedMeasures::of(c.stress, r.confining_steps, sides, p.peak_stress)
        }),
    })
}

/// The runs of a study at one scale: the finished ones, the ids of those that failed, and
/// which came from an older results revision's records.
pub(crate) struct Collected {
    pub(crate) runs: Vec<StrengthRun>,
    pub(crate) failed: Vec<String>,
    older: Option<String>,
    /// The committed records' folder of these runs, relative to the records root.
    pub(crate) records_dir: Option<String>,
    /// What computed the records of these runs (scales with records).
    pub(crate) provenance: Option<crate::records::RecordsProvenance>,
}

/// Runs the study (read from `source`, named in errors) at the chosen scale; runs live in `<out>/<runs>-<scale>-<fingerprint>/`, the
/// figure in `dir`. The fingerprint covers what every run of the directory shares (specimen,
/// count scale, placement policy, test); a run's id names its seed and setting and the seed of
/// its pore draw, so studies over different grids share the runs they have in common. A study
/// with a `reference_scale` also sets the result beside that scale's
/// ([`crate::resolution`]), from its runs (computed or read as this scale's are).
pub fn run(
    study: &StrengthStudy,
    opts: &StudyOptions,
    source: &Path,
    out: &Path,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let here = collect(study, opts, source, out)?;
    let total = here.failed.len() + here.runs.len();
    if !opts.summarises() {
        return shard_outcome(&here.failed, total);
    }
    summarise(study, opts, &here, dir)?;
    if let Some(reference) = study.reference_scale.as_deref().filter(|r| *r != opts.scale) {
        opts.observer.note(format!("== reference scale '{reference}'"));
        let ref_opts = StudyOptions { scale: reference.to_string(), seeds: opts.seeds, ..opts.clone() };
        let there = collect(study, &ref_opts, source, out)?;
        crate::resolution::compare(
            study,
            (&opts.scale, &here.runs),
            (reference, &there.runs),
            dir,
            &opts.observer,
        )?;
        if !there.failed.is_empty() {
            return Err(format!(
                "{} runs of scale '{reference}' failed: {:?}",
                there.failed.len(),
                there.failed
            )
            .into());
        }
    }
    if here.failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} of {total} runs failed: {:?}", here.failed.len(), here.failed).into())
    }
}

/// Computes (or reads from the cache and the records) every run of the study at `opts.scale`.
pub(crate) fn collect(
    study: &StrengthStudy,
    opts: &StudyOptions,
    source: &Path,
    out: &Path,
) -> Result<Collected, crate::StudyError> {
    let scale = study.scales.get(&opts.scale).ok_or_else(|| {
        crate::StudyError::Failed(format!("study {} has no scale '{}'", study.name, opts.scale))
    })?;
    let seeds: Vec<u64> = match opts.seeds {
        Some(k) => (1..=k as u64).collect(),
        None => scale.seeds.clone(),
    };
    // Every run is a UCS run: the UCS set-up revision and the revision of the crack-stress
    // readout are part of the cache's fingerprint, and so are the test settings at this scale.
    let test = study.test.at(scale);
    let material = material::resolve(scale.material_or(study.material.as_deref()), source)?;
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
        crate::records::Records::new(
            &opts.records,
            &format!("{}-{}", study.runs, opts.scale),
            |rev| material::cache_fingerprint_at(material.as_ref(), &settings, rev),
            &opts.accept_revisions,
            StrengthRun::compact,
        )
    });
    let records = records.map(|r| match opts.upgrade_records {
        true => r.upgrading(StrengthRun::is_complete, |old, new| old.same_results_as(new)),
        false => r,
    });
    if let Some(r) = &records {
        opts.observer.note(format!("records of finished runs: {}", r.dir.display()));
    }
    // A run already in the cache or the records needs no specimen and no placement check.
    let finished = |id: &str| {
        runs_dir.join("runs").join(format!("{id}.json")).is_file()
            || records.as_ref().is_some_and(|r| r.has(id))
    };
    std::fs::create_dir_all(runs_dir.join("specimens"))
        .map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    opts.observer.note(format!(
        "study {} at scale '{}': {} seed(s), specimen {:.1} x {:.1} mm at resolution {}; runs in {}",
        study.name,
        opts.scale,
        seeds.len(),
        scale.specimen.width * 1e3,
        scale.specimen.height * 1e3,
        scale.specimen.resolution,
        runs_dir.display()
    ));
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
    let check_intact = scale.static_check;
    for &seed in &seeds {
        let lazy =
            LazySpecimen::observed(scale, material, seed, &runs_dir.join("specimens"), opts.observer.clone());
        let a0 = lazy.clone();
        let id = format!("s{seed}-intact");
        let vtk = vtk_for(&id);
        let observer = opts.observer.clone();
        jobs.push(Job {
            id,
            cost: setting_cost(scale, EXPECTED_STRAIN, None),
            work: Box::new(move || {
                measure(&*a0.get()?, &[], test, (seed, 0.0, 0, 0, 0.0), vtk.clone(), check_intact, &observer)
            }),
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
            let observer = opts.observer.clone();
            jobs.push(Job {
                id,
                cost: setting_cost(scale, EXPECTED_STRAIN, Some(&setting)),
                work: Box::new(move || {
                    let asm = lazy.get()?;
                    let pores = placed(&asm, &s, &policy, &source)?;
                    let key = (seed, s.aspect_ratio, s.count, s.paper_count, s.semi_minor);
                    measure(&asm, &pores, test, key, vtk.clone(), false, &observer)
                }),
            });
        }
    }
    let total = jobs.len();
    opts.observer.send(crate::events::StudyEvent::RunsPlanned { kind: "UCS".into(), total, jobs: opts.jobs });
    let results = run_jobs_recorded(&runs_dir, jobs, opts, records.as_ref())?;
    let older = records.as_ref().map_or(0, |r| r.older_used.load(std::sync::atomic::Ordering::SeqCst));
    let older = match opts.accept_revisions.first() {
        Some(rev) if older > 0 => Some(format!("{older} runs from records of results revision {rev}")),
        _ => None,
    };
    let failed: Vec<String> = results.iter().filter(|r| r.1.is_err()).map(|r| r.0.clone()).collect();
    let provenance = records.as_ref().map(|r| r.provenance(results.iter().map(|x| x.0.as_str())));
    let runs: Vec<StrengthRun> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    let records_dir =
        records.as_ref().map(|r| r.dir.strip_prefix(&opts.records).unwrap_or(&r.dir).display().to_string());
    Ok(Collected { runs, failed, older, records_dir, provenance })
}

/// Writes the study's outputs; `older` says which runs came from an older results
/// revision's records (`--accept-revision`), for the title and the summary.
/// `cost.md`: what the runs cost when they were computed, from their own wall times (one
/// core each: a job runs on its share of the cores) and step counts.
fn cost_markdown(runs: &[StrengthRun], provenance: Option<&crate::records::RecordsProvenance>) -> String {
    let secs: Vec<f64> = runs.iter().map(|r| r.seconds).collect();
    let steps: Vec<u64> = runs.iter().map(|r| r.steps).collect();
    let q = |x| crate::stats::quantile(&secs, x);
    format!(
        "{} runs; {}.\n\n| runs | wall time, summed (h) | per run: median (s) | 10 % under (s) | 10 % over (s) | steps |\n\
         |---|---|---|---|---|---|\n| {} | {:.1} | {:.0} | {:.0} | {:.0} | {}-{} |\n",
        runs.len(),
        crate::records::RecordsProvenance::line_of(provenance),
        runs.len(),
        secs.iter().sum::<f64>() / 3600.0,
        q(0.5),
        q(0.1),
        q(0.9),
        steps.iter().min().copied().unwrap_or(0),
        steps.iter().max().copied().unwrap_or(0),
    )
}

fn summarise(
    study: &StrengthStudy,
    opts: &StudyOptions,
    here: &Collected,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let (runs, older) = (&here.runs[..], here.older.as_deref());
    write_text(&dir.join("cost.md"), &cost_markdown(runs, here.provenance.as_ref()))?;
    crate::growth::animate_named(&study.name, opts, runs, dir)?;
    match study.plot.as_str() {
        "curves" => return crate::curves::write_recorded(study, opts, runs, here.provenance.as_ref(), dir),
        "crack_maps" => {
            return crate::failure::crack_maps_recorded(study, opts, runs, here.provenance.as_ref(), dir)
        }
        "mode_map" => {
            return crate::failure::mode_map_recorded(study, opts, runs, here.provenance.as_ref(), dir)
        }
        _ => {}
    }
    let value = |r: &StrengthRun| -> Option<f64> {
        match study.plot.as_str() {
            "crack_initiation" => r.crack_initiation.map(|v| v / 1e6),
            _ => Some(r.ucs / 1e6),
        }
    };
    // The key of the per-setting value in the summary rows.
    let quantity = if study.plot == "crack_initiation" { "crack_initiation_MPa" } else { "ucs_MPa" };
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
            let q = g.iter().map(|r| r.key.q).sum::<f64>() / g.len() as f64;
            pmax = pmax.max(p);
            pts.push((p, m, sd));
            csv.push_str(&format!(
                "{ar},{n},{},{b},{p:.5},{q:.5},{m:.2},{sd:.2},{}\n",
                g[0].key.count,
                v.len()
            ));
            // The per-setting row of every study (docs/studies.md, "Summary rows").
            rows.push(serde_json::json!({
                "aspect_ratio": ar, "paper_N": n, "N": g[0].key.count, "b_um": g[0].key.semi_minor * 1e6,
                "p": p, "q": q, quantity: {"mean": m, "sd": sd, "seeds": v.len()},
            }));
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
    let trends = crate::trends::strength_trends(runs, &value);
    // Fig 12's second claim: the initiation stress as a fraction of the strength over p.
    let ratio_trends = (study.plot == "crack_initiation")
        .then(|| crate::trends::strength_trends(runs, &|r| r.crack_initiation.map(|c| c / r.ucs)));
    for t in &trends.per_aspect_ratio {
        opts.observer.note(format!(
            "Ar {}: Spearman rho {} over {} settings ({} over {} distinct p); exp(-b p): b = {}",
            t.aspect_ratio,
            t.spearman_settings.map_or("-".into(), |r| format!("{r:+.3}")),
            t.settings,
            t.spearman_equal_p.map_or("-".into(), |r| format!("{r:+.3}")),
            t.distinct_p,
            t.fit.map_or("-".into(), |f| format!("{:.2} [{:.2}, {:.2}]", f.b, f.b_ci95.0, f.b_ci95.1)),
        ));
    }
    let summary = serde_json::json!({
        "study": study.name, "scale": opts.scale, "property": study.plot,
        "material": opts_material(study, opts),
        "intact_MPa": {"mean": i_mean, "sd": i_sd, "seeds": intact.len()}, "rows": rows,
        "trends": trends, "initiation_over_strength_trends": ratio_trends,
        "older_records": older, "records": here.provenance,
    });
    crate::provenance::write_summary(dir, summary)?;
    let table = crate::trend_table::markdown(
        study.plot == "crack_initiation",
        (i_mean, i_sd, intact.len()),
        &trends,
        ratio_trends.as_ref(),
        runs.len(),
        here.provenance.as_ref(),
    );
    write_text(&dir.join("trends.md"), &table)?;
    write_text(&dir.join(format!("{}.csv", study.name)), &csv)?;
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
    opts.observer.figure(plot::write(&fig, &dir.join(&study.name)));
    opts.observer.send(crate::events::StudyEvent::Table(csv.to_string()));
    Ok(())
}
