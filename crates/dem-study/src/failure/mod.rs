//! Failure-mode studies (paper Figs 5, 7, 8 and Table 5) on the pore-UCS runs: every run's
//! crack list is analysed by `dem_tests::modes` (rules in `docs/modes.md`); Figs 5 and 7 draw
//! the crack maps and rose diagrams annotated with the mode, Fig 8 maps the modes over 1/Ar and p.

pub mod fig8;
pub mod table;

use crate::records::RecordsProvenance;
use crate::run_file::write_text;
use crate::strength_run::{RecordedFailure, StrengthRun, StrengthStudy};
use crate::StudyOptions;
use dem_plot::crackmap::{CrackMap, RoseDiagram};
use dem_plot::gallery::{Gallery, MapPanel};
use dem_plot::plot::{self, Figure, Kind, Series};
use dem_tests::modes::{BandConfig, BandKind, BandReading, FailureAnalysis, FailureMode, ModeConfig};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The failure measures of one run, as written to the CSV and summary.
#[derive(Debug, Clone, Serialize)]
pub struct ModeRow {
    /// Specimen seed.
    pub seed: u64,
    /// Aspect ratio (0: intact).
    pub aspect_ratio: f64,
    /// Table 4 pore count N.
    pub paper_count: usize,
    /// Pores placed.
    pub count: usize,
    /// Semi-minor axis (um).
    pub b_um: f64,
    /// Pore content p (eq 9).
    pub p: f64,
    /// Compressive strength (MPa).
    pub ucs_mpa: f64,
    /// Microcracks at the end.
    pub microcracks: usize,
    /// Tensile share of the microcracks (count).
    pub tensile_fraction: f64,
    /// Macrocracks.
    pub macrocracks: usize,
    /// Share of the microcracks in macrocracks.
    pub in_macrocracks: f64,
    /// Inclinations (deg from horizontal) of the spanning macrocracks.
    pub spanning_deg: Vec<f64>,
    /// Shear-band measure S.
    pub shear_band_share: f64,
    /// Axial-splitting measure V.
    pub axial_share: f64,
    /// V / (S + V).
    pub axial_fraction: Option<f64>,
    /// Tensile share of the macrocrack microcrack length.
    pub macro_tensile_length_share: f64,
    /// Region letter A, B, C or `-`.
    pub mode: String,
    /// Mode name.
    pub mode_label: String,
    /// The band reading's region letter (`docs/modes.md`); absent for a run without cracks.
    pub band_mode: Option<String>,
    /// The band reading's axial fraction `V / (S + V)` of the band lengths.
    pub band_axial_fraction: Option<f64>,
    /// Bands found: shear, axial, other.
    pub bands: Option<[usize; 3]>,
    /// Share of the microcracks inside the bands.
    pub in_bands: Option<f64>,
    /// Whether every band's kind was read from its motion.
    pub band_kinematic: Option<bool>,
}

/// A run's failure measures and mode, with the whole analysis when the run has its crack
/// list (a committed record keeps only the measures and the mode).
struct Analysed {
    failure: RecordedFailure,
    full: Option<FailureAnalysis>,
    bands: Option<BandReading>,
}

fn analysed_one(r: &StrengthRun) -> Result<Analysed, crate::StudyError> {
    let bands = r.kept_microcracks().map(|_| r.band_reading()).transpose()?;
    if let (true, Some(f)) = (r.microcracks.is_empty(), &r.failure) {
        return Ok(Analysed { failure: f.clone(), full: None, bands });
    }
    let a = r.failure_analysis()?;
    Ok(Analysed {
        failure: RecordedFailure { features: a.features.clone(), mode: a.mode },
        full: Some(a),
        bands,
    })
}

fn row(r: &StrengthRun, an: &Analysed) -> ModeRow {
    let a = &an.failure;
    let f = &a.features;
    let b = an.bands.as_ref();
    let count = |k: BandKind| b.map_or(0, |b| b.bands.iter().filter(|x| x.kind == k).count());
    ModeRow {
        seed: r.key.seed,
        aspect_ratio: r.key.aspect_ratio,
        paper_count: r.key.paper_count,
        count: r.key.count,
        b_um: r.key.semi_minor * 1e6,
        p: r.key.p + 0.0, // the intact specimen's empty sum is -0.0
        ucs_mpa: r.ucs / 1e6,
        microcracks: f.microcracks,
        tensile_fraction: f.tensile_fraction,
        macrocracks: f.macrocracks,
        in_macrocracks: f.in_macrocracks,
        spanning_deg: f.spanning.iter().map(|s| s.angle_deg).collect(),
        shear_band_share: f.shear_band_share,
        axial_share: f.axial_share,
        axial_fraction: f.axial_fraction,
        macro_tensile_length_share: f.macro_tensile_length_share,
        mode: a.mode.letter().into(),
        mode_label: a.mode.label().into(),
        band_mode: b.map(|b| b.mode.letter().into()),
        band_axial_fraction: b.and_then(|b| b.axial_fraction),
        bands: b.map(|_| [count(BandKind::Shear), count(BandKind::Axial), count(BandKind::Other)]),
        in_bands: b.map(|b| b.in_bands),
        band_kinematic: b.map(|b| b.kinematic),
    }
}

/// A run's failure measures read by both readings (the rule from its crack list or its
/// recorded measures, the band reading where it keeps its cracks).
pub fn mode_row(r: &StrengthRun) -> Result<ModeRow, crate::StudyError> {
    Ok(row(r, &analysed_one(r)?))
}

/// Runs sorted by aspect ratio (intact first), pore content and seed, with their analyses.
fn analysed(runs: &[StrengthRun]) -> Result<Vec<(&StrengthRun, Analysed)>, crate::StudyError> {
    let mut out: Vec<(&StrengthRun, Analysed)> =
        runs.iter().map(|r| analysed_one(r).map(|a| (r, a))).collect::<Result<_, _>>()?;
    out.sort_by(|a, b| {
        (a.0.key.aspect_ratio, a.0.key.p, a.0.key.seed)
            .partial_cmp(&(b.0.key.aspect_ratio, b.0.key.p, b.0.key.seed))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(out)
}

const CSV_HEADER: &str = "seed,aspect_ratio,paper_N,N,b_um,p,ucs_MPa,microcracks,tensile_fraction,macrocracks,in_macrocracks,spanning_deg,shear_band_S,axial_V,axial_fraction,macro_tensile_length_share,mode,mode_label,band_mode,band_axial_fraction,bands_shear_axial_other,in_bands\n";

fn csv_line(r: &ModeRow) -> String {
    format!(
        "{},{},{},{},{:.2},{:.5},{:.1},{},{:.3},{},{:.3},{},{:.3},{:.3},{},{:.3},{},{},{},{},{},{}\n",
        r.seed,
        r.aspect_ratio,
        r.paper_count,
        r.count,
        r.b_um,
        r.p,
        r.ucs_mpa,
        r.microcracks,
        r.tensile_fraction,
        r.macrocracks,
        r.in_macrocracks,
        r.spanning_deg.iter().map(|a| format!("{a:.0}")).collect::<Vec<_>>().join(";"),
        r.shear_band_share,
        r.axial_share,
        r.axial_fraction.map(|v| format!("{v:.3}")).unwrap_or_default(),
        r.macro_tensile_length_share,
        r.mode,
        r.mode_label,
        r.band_mode.as_deref().unwrap_or(""),
        r.band_axial_fraction.map(|v| format!("{v:.3}")).unwrap_or_default(),
        r.bands.map(|b| format!("{};{};{}", b[0], b[1], b[2])).unwrap_or_default(),
        r.in_bands.map(|v| format!("{v:.3}")).unwrap_or_default(),
    )
}

/// Runs by (macrocrack rule, band reading) mode letters, over the runs with both.
fn confusion(rows: &[ModeRow]) -> serde_json::Value {
    let mut m: BTreeMap<String, BTreeMap<String, usize>> = BTreeMap::new();
    for r in rows {
        if let Some(b) = &r.band_mode {
            *m.entry(r.mode.clone()).or_default().entry(b.clone()).or_default() += 1;
        }
    }
    serde_json::json!({"rows": "macrocrack rule", "columns": "band reading", "counts": m})
}

/// Table 5 in our terms: per aspect ratio and mode, the range of p over the runs with that
/// mode (all seeds), and the run count.
fn table5(rows: &[ModeRow], mode_of: impl Fn(&ModeRow) -> Option<String>) -> serde_json::Value {
    let mut t: BTreeMap<String, BTreeMap<String, (f64, f64, usize)>> = BTreeMap::new();
    for r in rows {
        let Some(mode) = mode_of(r) else { continue };
        let ar = if r.paper_count == 0 { "intact".to_string() } else { format!("{}", r.aspect_ratio) };
        let e = t.entry(ar).or_default().entry(mode).or_insert((f64::INFINITY, 0.0, 0));
        e.0 = e.0.min(r.p);
        e.1 = e.1.max(r.p);
        e.2 += 1;
    }
    serde_json::to_value(
        t.into_iter()
            .map(|(ar, m)| {
                let modes: BTreeMap<String, serde_json::Value> = m
                    .into_iter()
                    .map(|(k, (lo, hi, n))| (k, serde_json::json!({"p_min": lo, "p_max": hi, "runs": n})))
                    .collect();
                (ar, modes)
            })
            .collect::<BTreeMap<_, _>>(),
    )
    .unwrap_or_default()
}

/// Table 5's boundaries of p at Ar = 0.5 (brittle fracture below the first, axial splitting
/// above the second).
pub const TABLE5_BOUNDARIES: (f64, f64) = (0.0157, 0.0393);

/// Per aspect ratio (and `intact`) and per range of Table 5's p boundaries, how many runs
/// each reading gives each letter: `{ar: {range: {"runs", "rule": {A, B, C, -}, "bands": ..}}}`.
fn counts_in_paper_ranges(rows: &[ModeRow]) -> serde_json::Value {
    type Counts = BTreeMap<String, usize>;
    let mut t: BTreeMap<String, BTreeMap<&str, (usize, Counts, Counts)>> = BTreeMap::new();
    let (lo, hi) = TABLE5_BOUNDARIES;
    for r in rows {
        let (ar, range) = match r.paper_count {
            0 => ("intact".to_string(), "intact"),
            _ if r.p < lo => (format!("{}", r.aspect_ratio), "1: p < 0.0157"),
            _ if r.p < hi => (format!("{}", r.aspect_ratio), "2: 0.0157-0.0393"),
            _ => (format!("{}", r.aspect_ratio), "3: p > 0.0393"),
        };
        let e = t.entry(ar).or_default().entry(range).or_default();
        e.0 += 1;
        *e.1.entry(r.mode.clone()).or_default() += 1;
        *e.2.entry(r.band_mode.clone().unwrap_or_else(|| "-".into())).or_default() += 1;
    }
    let out: BTreeMap<String, BTreeMap<&str, serde_json::Value>> = t
        .into_iter()
        .map(|(ar, m)| {
            let m = m
                .into_iter()
                .map(|(k, (n, rule, bands))| {
                    (k, serde_json::json!({"runs": n, "rule": rule, "bands": bands}))
                })
                .collect();
            (ar, m)
        })
        .collect();
    serde_json::to_value(out).unwrap_or_default()
}

/// The mode name of a region letter.
fn letter_label(letter: &str) -> &'static str {
    fig8::from_letter(letter).label()
}

fn write_outputs(
    study: &StrengthStudy,
    opts: &StudyOptions,
    rows: &[ModeRow],
    extra: serde_json::Value,
    provenance: Option<&RecordsProvenance>,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    write_text(&dir.join("modes-settings.md"), &table::by_setting(rows, provenance))?;
    write_text(&dir.join("modes-ranges.md"), &table::by_range(rows, provenance))?;
    let mut csv = String::from(CSV_HEADER);
    rows.iter().for_each(|r| csv.push_str(&csv_line(r)));
    write_text(&dir.join(format!("{}.csv", study.name)), &csv)?;
    let summary = serde_json::json!({
        "study": study.name, "scale": opts.scale, "version": env!("CARGO_PKG_VERSION"),
        "material": crate::strength_run::opts_material(study, opts),
        "seeds": rows.iter().map(|r| r.seed).collect::<std::collections::BTreeSet<_>>(),
        "rule": "docs/modes.md", "settings": ModeConfig::default(), "band_settings": BandConfig::default(),
        "points": rows, "table5": table5(rows, |r| Some(r.mode_label.clone())),
        "table5_bands": table5(rows, |r| r.band_mode.as_deref().map(|m| letter_label(m).to_string())),
        "paper_ranges": counts_in_paper_ranges(rows), "confusion": confusion(rows), "extra": extra,
        "records": provenance,
    });
    crate::provenance::write_summary(dir, summary)?;
    opts.observer.send(crate::events::StudyEvent::Table(csv.to_string()));
    Ok(())
}

/// Figs 5 and 7: a crack map and a rose diagram per run, titled with the setting and the mode.
pub fn crack_maps(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    dir: &Path,
) -> Result<(), crate::StudyError> {
    crack_maps_recorded(study, opts, runs, None, dir)
}

/// As [`crack_maps`], with the provenance of the runs' records for the headings of the
/// mode tables ([`table`]).
pub fn crack_maps_recorded(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    provenance: Option<&RecordsProvenance>,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let maps = dir.join("maps");
    std::fs::create_dir_all(&maps).map_err(|e| crate::StudyError::Failed(e.to_string()))?;
    let all = analysed(runs)?;
    let mut rows = Vec::new();
    let mut without_cracks = 0;
    for (r, an) in &all {
        rows.push(row(r, an));
        let Some(a) = &an.full else {
            without_cracks += 1;
            continue;
        };
        let k = &r.key;
        let (stem, title) = if k.count == 0 {
            (format!("{}_s{}_intact", study.name, k.seed), format!("intact, seed {}", k.seed))
        } else {
            (
                format!(
                    "{}_s{}_ar{}_n{}_b{:.1}",
                    study.name,
                    k.seed,
                    k.aspect_ratio,
                    k.paper_count,
                    k.semi_minor * 1e6
                ),
                format!(
                    "Ar = {}, N = {} ({} placed), p = {:.4}, seed {}",
                    k.aspect_ratio, k.paper_count, k.count, k.p, k.seed
                ),
            )
        };
        let map = CrackMap {
            title: format!("{title} [{}]", opts.scale),
            specimen: r.specimen,
            pores: &r.pores,
            cracks: &r.microcracks,
            analysis: a,
        };
        opts.observer.figure(plot::write_render(&map, &maps.join(&stem)));
        let rose = RoseDiagram {
            title: format!("{title}: {}", a.mode.label()),
            cracks: &r.microcracks,
            bins: a.config.rose_bins,
        };
        opts.observer.figure(plot::write_render(&rose, &maps.join(format!("{stem}_rose"))));
    }
    if without_cracks > 0 {
        opts.observer
            .note(format!("{without_cracks} runs come from committed records: drawn in the galleries only"));
    }
    galleries(study, opts, &all, dir)?;
    write_outputs(study, opts, &rows, serde_json::Value::Null, provenance, dir)
}

/// The galleries of Figs 5 and 7 (`<dir>/<name>-gallery*.png`): rows the settings (intact
/// first, then by aspect ratio and pore content), columns the seeds; one gallery per
/// semi-minor axis when a study varies it at one aspect ratio (Fig 5). Unlabelled unless
/// `opts.label_modes`. Every run must keep its cracks.
fn galleries(
    study: &StrengthStudy,
    opts: &StudyOptions,
    all: &[(&StrengthRun, Analysed)],
    dir: &Path,
) -> Result<(), crate::StudyError> {
    if let Some((r, _)) = all.iter().find(|(r, _)| r.kept_microcracks().is_none()) {
        return Err(crate::StudyError::NoCrackList {
            run: format!("{} ({})", r.key.id(), r.key.label()),
            study: study.name.clone(),
            scale: opts.scale.clone(),
        });
    }
    let pored = || all.iter().map(|(r, _)| r).filter(|r| r.key.count > 0);
    let distinct = |v: Vec<f64>| {
        let mut v = v;
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let ars = distinct(pored().map(|r| r.key.aspect_ratio).collect());
    let bs = distinct(pored().map(|r| r.key.semi_minor).collect());
    // One gallery per semi-minor axis at a single aspect ratio; else one over all settings.
    let families: Vec<(String, Option<f64>)> = if ars.len() == 1 && bs.len() > 1 {
        bs.iter().map(|&b| (format!("-b{:.0}", b * 1e6), Some(b))).collect()
    } else {
        vec![(String::new(), None)]
    };
    let seeds: Vec<u64> =
        all.iter().map(|(r, _)| r.key.seed).collect::<std::collections::BTreeSet<_>>().into_iter().collect();
    for (suffix, b2) in families {
        // Settings (aspect ratio, count, semi-minor) of this family, intact first.
        let mut settings: Vec<(f64, usize, f64, f64)> = Vec::new();
        for (r, _) in all {
            let k = &r.key;
            let in_family = k.count == 0 || b2.is_none_or(|b| k.semi_minor == b);
            let s = if k.count == 0 {
                (0.0, 0, 0.0, 0.0)
            } else {
                (k.aspect_ratio, k.paper_count, k.semi_minor, k.p)
            };
            if in_family && !settings.iter().any(|x| (x.0, x.1, x.2) == (s.0, s.1, s.2)) {
                settings.push(s);
            }
        }
        settings
            .sort_by(|a, b| (a.1 > 0).cmp(&(b.1 > 0)).then(b.0.total_cmp(&a.0)).then(a.3.total_cmp(&b.3)));
        let mut panels = Vec::new();
        for s in &settings {
            for &seed in &seeds {
                let found = all.iter().find(|(r, _)| {
                    let k = &r.key;
                    k.seed == seed
                        && if s.1 == 0 {
                            k.count == 0
                        } else {
                            (k.aspect_ratio, k.paper_count, k.semi_minor) == (s.0, s.1, s.2)
                        }
                });
                panels.push(found.map(|(r, an)| MapPanel {
                    specimen: r.specimen,
                    pores: &r.pores,
                    cracks: r.kept_microcracks().unwrap_or(&[]),
                    label: opts.label_modes.then(|| panel_label(r, an)),
                    bands: if opts.label_modes {
                        an.bands.as_ref().map(|b| b.bands.as_slice())
                    } else {
                        None
                    },
                }));
            }
        }
        let rows = settings
            .iter()
            .map(|s| match s.1 {
                0 => "intact".to_string(),
                n => format!("Ar = {}, N = {n}\nb2 = {:.0} um\np = {:.4}", s.0, s.2 * 1e6, s.3),
            })
            .collect();
        let gallery = Gallery {
            title: format!("{} ({} scale, at 80 % post-peak)", study.title, opts.scale),
            rows,
            columns: seeds.iter().map(|s| format!("seed {s}")).collect(),
            panels,
            panel_width: 150,
            footer: match opts.label_modes {
                true => "tensile cracks red, shear blue; bands: shear green, axial purple, other grey; \
                         under each map: macrocrack rule | band reading (docs/modes.md)"
                    .into(),
                false => "tensile cracks red, shear blue; pores outlined".into(),
            },
        };
        let stem = dir.join(format!(
            "{}-gallery{suffix}{}",
            study.name,
            if opts.label_modes { "-labelled" } else { "" }
        ));
        plot::write_render(&gallery, &stem)
            .map(|files| files.iter().for_each(|f| opts.observer.note(format!("wrote {}", f.display()))))?;
    }
    Ok(())
}

/// The two readings of a run, for a labelled gallery.
fn panel_label(r: &StrengthRun, an: &Analysed) -> String {
    let bands = an.bands.as_ref().map_or("-".to_string(), |b| {
        let f = b.axial_fraction.map_or("-".into(), |f| format!("{f:.2}"));
        format!("{} f {f}", b.mode.letter())
    });
    format!("rule {} | bands {bands}\n{:.0} MPa", an.failure.mode.letter(), r.ucs / 1e6)
}

/// Critical pore content of a transition for one seed and aspect ratio: with the runs in
/// ascending p (the intact specimen at p = 0), the midpoint between the first p whose mode is
/// at least `to` (A < B < C; undetermined runs skipped) and the p before it.
fn critical(seq: &[(f64, FailureMode)], to: FailureMode) -> Option<f64> {
    let seq: Vec<&(f64, FailureMode)> = seq.iter().filter(|s| s.1 != FailureMode::Undetermined).collect();
    let k = seq.iter().position(|s| s.1 >= to)?;
    Some(if k == 0 { seq[0].0 } else { 0.5 * (seq[k - 1].0 + seq[k].0) })
}

/// Fig 8: the mode of every run over (1/Ar, p), the seeds side by side, with the critical
/// pore contents of the A-B and B-C transitions (mean +- s.d. over the seeds that reach them):
/// `<name>.png` by the macrocrack rule, `<name>-bands.png` by the band reading, and the
/// paper's claims with their verdicts in `fig8-claims.md` ([`fig8`]).
pub fn mode_map(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    dir: &Path,
) -> Result<(), crate::StudyError> {
    mode_map_recorded(study, opts, runs, None, dir)
}

/// As [`mode_map`], with the provenance of the runs' records for the headings of the mode
/// tables ([`table`]).
pub fn mode_map_recorded(
    study: &StrengthStudy,
    opts: &StudyOptions,
    runs: &[StrengthRun],
    provenance: Option<&RecordsProvenance>,
    dir: &Path,
) -> Result<(), crate::StudyError> {
    let all = analysed(runs)?;
    let rows: Vec<ModeRow> = all.iter().map(|(r, a)| row(r, a)).collect();
    let mut boundaries = Vec::new();
    for reading in fig8::Reading::BOTH {
        let name = match reading {
            fig8::Reading::Rule => study.name.clone(),
            fig8::Reading::Bands => format!("{}-bands", study.name),
        };
        if reading == fig8::Reading::Bands && rows.iter().all(|r| r.band_mode.is_none()) {
            continue; // records without their cracks: no band reading to draw
        }
        let fig = mode_map_figure(study, opts, &rows, reading, &mut boundaries);
        opts.observer.figure(plot::write(&fig, &dir.join(name)));
    }
    write_text(&dir.join("fig8-claims.md"), &fig8::claims_markdown(&rows, provenance))?;
    write_outputs(study, opts, &rows, serde_json::json!({ "boundaries": boundaries }), provenance, dir)
}

/// One reading's map; its critical pore contents go to `boundaries` (the summary's).
fn mode_map_figure(
    study: &StrengthStudy,
    opts: &StudyOptions,
    rows: &[ModeRow],
    reading: fig8::Reading,
    boundaries: &mut Vec<serde_json::Value>,
) -> Figure {
    let seeds: Vec<u64> =
        rows.iter().map(|r| r.seed).collect::<std::collections::BTreeSet<_>>().into_iter().collect();
    let offset = |seed: u64| {
        let k = seeds.iter().position(|&s| s == seed).unwrap_or(0) as f64;
        0.08 * (k - 0.5 * (seeds.len() as f64 - 1.0))
    };
    let modes = [
        (FailureMode::BrittleFracture, 2),
        (FailureMode::TensileShearMix, 4),
        (FailureMode::AxialSplitting, 1),
        (FailureMode::Undetermined, 5),
    ];
    let mut points: BTreeMap<FailureMode, Vec<(f64, f64, f64)>> = BTreeMap::new();
    let (mut ab, mut bc) = (Vec::new(), Vec::new());
    let mut pmax: f64 = 0.01;
    let measured = fig8::measures(rows, reading);
    for &ar in &study.aspect_ratios {
        // An aspect ratio without pore runs (not computed yet) has no column.
        if !rows.iter().any(|r| r.paper_count > 0 && r.aspect_ratio == ar) {
            continue;
        }
        let x = 1.0 / ar;
        for r in rows.iter().filter(|r| r.paper_count == 0 || r.aspect_ratio == ar) {
            points.entry(reading.mode(r)).or_default().push((x + offset(r.seed), r.p, 0.0));
            pmax = pmax.max(r.p);
        }
        for (name, of, out) in [("A-B", &measured.ab, &mut ab), ("B-C", &measured.bc, &mut bc)] {
            let Some(t) = of.iter().find(|t| t.aspect_ratio == ar) else { continue };
            if let Some((m, sd)) = t.mean_sd() {
                out.push((x, m, sd));
            }
            let mut b = serde_json::json!({"aspect_ratio": ar, "inverse_aspect_ratio": x,
                "transition": name, "p_critical": t.p_critical, "seeds_reaching": t.p_critical.len(), "seeds": t.seeds});
            if reading == fig8::Reading::Bands {
                b["reading"] = "bands".into();
            }
            boundaries.push(b);
        }
    }
    let mut series = Vec::new();
    for (mode, colour) in modes {
        if let Some(p) = points.remove(&mode) {
            series.push(Series {
                label: format!("{} {}", mode.letter(), mode.label()),
                points: p,
                kind: Kind::Points,
                colour,
            });
        }
    }
    for (label, pts, colour) in
        [("A|B critical p (mean +- sd)", ab, 0), ("B|C critical p (mean +- sd)", bc, 3)]
    {
        if pts.is_empty() {
            continue;
        }
        let mut pts = pts;
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        series.push(Series { label: String::new(), points: pts.clone(), kind: Kind::ThinLine, colour });
        series.push(Series { label: label.into(), points: pts, kind: Kind::Points, colour });
    }
    let xmax = study.aspect_ratios.iter().map(|a| 1.0 / a).fold(1.0, f64::max);
    let by = match reading {
        fig8::Reading::Rule => "",
        fig8::Reading::Bands => ", band reading",
    };
    Figure {
        title: format!("{} ({} scale, {} seed(s){by})", study.title, opts.scale, seeds.len()),
        x_label: "1 / Ar".into(),
        y_label: "pore content p".into(),
        x_range: (0.5, xmax + 0.5),
        // Room below p = 0 for the intact markers (5 % of the range, 0.003 for fig8's grid)
        // and above the highest p for the legend.
        y_range: (-0.05 * pmax, pmax * 1.4),
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use FailureMode::*;

    #[test]
    fn critical_pore_content_is_the_midpoint_before_the_first_change() {
        let seq = [
            (0.0, BrittleFracture),
            (0.01, BrittleFracture),
            (0.02, TensileShearMix),
            (0.04, AxialSplitting),
        ];
        assert_eq!(critical(&seq, TensileShearMix), Some(0.015));
        assert_eq!(critical(&seq, AxialSplitting), Some(0.03));
        // Undetermined runs are skipped; a jump from A straight to C is also the A-B change.
        let seq = [(0.0, BrittleFracture), (0.01, Undetermined), (0.02, AxialSplitting)];
        assert_eq!(critical(&seq, TensileShearMix), Some(0.01));
        assert_eq!(critical(&[(0.0, BrittleFracture)], AxialSplitting), None);
    }

    /// The blind check of `docs/modes.md`: the two readers' labels of the shuffled maps
    /// (`docs/blind-check/`), the key, and both readings of the committed records.
    #[test]
    fn the_blind_check_agreement_is_the_one_documented() {
        let root = crate::project_root();
        let dir = root.join("docs/blind-check");
        let labels = |file: &str| -> BTreeMap<String, String> {
            std::fs::read_to_string(dir.join(file))
                .unwrap()
                .lines()
                .filter(|l| l.starts_with("map-"))
                .map(|l| {
                    let mut w = l.split_whitespace();
                    (w.next().unwrap().to_string(), w.next().unwrap().to_string())
                })
                .collect()
        };
        let (one, two) = (labels("reader-1.txt"), labels("reader-2.txt"));
        let key: BTreeMap<String, serde_json::Value> =
            serde_json::from_str(&std::fs::read_to_string(dir.join("key.json")).unwrap()).unwrap();
        let folder = root.join(crate::records::DEFAULT_DIR).join("pore-ucs-full-09cf480e5e6a3177");
        let (mut agreed, mut rule, mut bands) = (0, 0, 0);
        for (map, entry) in &key {
            let path = folder.join(entry["record"].as_str().unwrap());
            let run = crate::records::read_record::<StrengthRun>(&path).unwrap().run;
            assert!(run.key.seed >= 6, "{map}: a seed of the campaign");
            if one[map] != two[map] {
                continue;
            }
            agreed += 1;
            rule += usize::from(run.failure.as_ref().unwrap().mode.letter() == one[map]);
            bands += usize::from(run.band_reading().unwrap().mode.letter() == one[map]);
        }
        assert_eq!(key.len(), 16);
        assert_eq!((agreed, rule, bands), (16, 8, 6), "readers agree, macrocrack rule, band reading");
    }

    #[test]
    fn a_gallery_of_records_without_cracks_names_the_run_and_the_command_that_recomputes_it() {
        let path = crate::project_root().join("studies/fig7.json");
        let study: StrengthStudy = crate::spec::load(&path).unwrap();
        // A record of version 1: its failure measures, no crack list.
        let features = dem_tests::modes::analyse_microcracks(
            &[],
            &dem_core::Rect::from_size(2e-3, 4e-3).unwrap(),
            &[],
            1e-5,
            &ModeConfig::default(),
        )
        .unwrap();
        let key = crate::pores::PoreRunKey {
            seed: 3,
            aspect_ratio: 0.0,
            count: 0,
            paper_count: 0,
            semi_minor: 0.0,
            p: 0.0,
            q: 0.0,
        };
        let run = StrengthRun {
            failure: Some(RecordedFailure { features: features.features, mode: features.mode }),
            ..StrengthRun::bare(key, 2e9)
        };
        let dir = std::env::temp_dir().join(format!("dem-study-gallery-v1-{}", std::process::id()));
        let opts = StudyOptions::local("full", None, 1);
        let e = crack_maps(&study, &opts, &[run], &dir).unwrap_err();
        // The record, and the study and scale whose upgrade recomputes it (the command line
        // turns them into the command).
        assert!(
            matches!(&e, crate::StudyError::NoCrackList { run, study, scale }
                if run.contains("seed 3, intact") && study == "fig7" && scale == "full"),
            "{e}"
        );
        assert!(e.to_string().contains("keeps no crack list"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
