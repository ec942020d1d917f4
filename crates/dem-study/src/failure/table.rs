//! The Markdown tables of a failure-mode study (Figs 5, 7, 8): the modes of both readings per
//! setting (`modes-settings.md`) and per range of Table 5's pore-content boundaries
//! (`modes-ranges.md`, with the rank correlation of p and the axial fraction), so that
//! `docs/validation.md` shows them as generated blocks ([`crate::docs`]). Counts only: no
//! verdict is computed here; the docs give it beside the table.

use super::{ModeRow, TABLE5_BOUNDARIES};
use crate::records::RecordsProvenance;
use crate::stats::mean_sd;
use crate::trends::spearman;
use std::collections::BTreeMap;

fn heading(rows: &[ModeRow], provenance: Option<&RecordsProvenance>) -> String {
    format!(
        "{} runs; {}. Modes: A brittle fracture, B tensile-shear mix, C axial splitting, - undetermined; \
         rule: the macrocrack rule, bands: the band reading (`docs/modes.md`).\n\n",
        rows.len(),
        RecordsProvenance::line_of(provenance)
    )
}

/// `A / B / C` counts of `letters`, with the undetermined ones after them.
fn counts<'a>(letters: impl Iterator<Item = &'a str>) -> String {
    let mut n: BTreeMap<&str, usize> = BTreeMap::new();
    for l in letters {
        *n.entry(l).or_default() += 1;
    }
    let get = |k: &str| n.get(k).copied().unwrap_or(0);
    let mut s = format!("{} / {} / {}", get("A"), get("B"), get("C"));
    if get("-") > 0 {
        s.push_str(&format!(" (+{} -)", get("-")));
    }
    s
}

fn band_letter(r: &ModeRow) -> &str {
    r.band_mode.as_deref().unwrap_or("-")
}

fn mean_cell(v: &[f64], digits: usize) -> String {
    match v.len() {
        0 => "-".into(),
        1 => format!("{:.digits$}", v[0]),
        _ => {
            let (m, s) = mean_sd(v);
            format!("{m:.digits$} +- {s:.digits$}")
        }
    }
}

fn ar_cell(r: &ModeRow) -> String {
    if r.paper_count == 0 {
        "intact".into()
    } else {
        format!("{}", r.aspect_ratio)
    }
}

/// Per setting (intact first, then by aspect ratio, largest first, and p): the UCS, each
/// reading's letter by seed (in seed order) and counts, and the mean axial fractions.
pub fn by_setting(rows: &[ModeRow], provenance: Option<&RecordsProvenance>) -> String {
    let mut groups: BTreeMap<(bool, i64, u64, u64), Vec<&ModeRow>> = BTreeMap::new();
    for r in rows {
        // Intact first; larger Ar first; then p and b (positive floats order as their bits).
        let key =
            (r.paper_count != 0, -(r.aspect_ratio * 1e6).round() as i64, r.p.to_bits(), r.b_um.to_bits());
        groups.entry(key).or_default().push(r);
    }
    let mut out = heading(rows, provenance);
    out.push_str(
        "| Ar | N | b (um) | p | UCS (MPa) | rule by seed | bands by seed | rule A / B / C | bands A / B / C | \
         axial fraction: rule | bands |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for g in groups.values_mut() {
        g.sort_by_key(|r| r.seed);
        let r0 = g[0];
        let ucs: Vec<f64> = g.iter().map(|r| r.ucs_mpa).collect();
        let rule_f: Vec<f64> = g.iter().filter_map(|r| r.axial_fraction).collect();
        let band_f: Vec<f64> = g.iter().filter_map(|r| r.band_axial_fraction).collect();
        out.push_str(&format!(
            "| {} | {} | {} | {:.4} | {} | {} | {} | {} | {} | {} | {} |\n",
            ar_cell(r0),
            r0.paper_count,
            if r0.paper_count == 0 { "-".into() } else { format!("{:.1}", r0.b_um) },
            r0.p,
            mean_cell(&ucs, 0),
            g.iter().map(|r| r.mode.as_str()).collect::<Vec<_>>().join(" "),
            g.iter().map(|r| band_letter(r)).collect::<Vec<_>>().join(" "),
            counts(g.iter().map(|r| r.mode.as_str())),
            counts(g.iter().map(|r| band_letter(r))),
            mean_cell(&rule_f, 2),
            mean_cell(&band_f, 2),
        ));
    }
    out
}

/// The range of Table 5's boundaries a pore content falls in, with the paper's mode there.
fn range_of(p: f64) -> (usize, &'static str) {
    let (lo, hi) = TABLE5_BOUNDARIES;
    if p < lo {
        (0, "intact and p < 0.0157 (A)")
    } else if p < hi {
        (1, "0.0157-0.0393 (B)")
    } else {
        (2, "p >= 0.0393 (C)")
    }
}

/// Per aspect ratio (largest first) and range of Table 5's boundaries (the intact runs join
/// the first range of every aspect ratio): the runs and each reading's counts; then per
/// aspect ratio Spearman's rho of p against each reading's axial fraction over its runs.
pub fn by_range(rows: &[ModeRow], provenance: Option<&RecordsProvenance>) -> String {
    let mut ars: Vec<f64> = rows.iter().filter(|r| r.paper_count > 0).map(|r| r.aspect_ratio).collect();
    ars.sort_by(|a, b| b.total_cmp(a));
    ars.dedup();
    let intact: Vec<&ModeRow> = rows.iter().filter(|r| r.paper_count == 0).collect();
    let mut out = heading(rows, provenance);
    out.push_str(
        "| Ar | paper range (mode) | runs | rule A / B / C | bands A / B / C |\n|---|---|---|---|---|\n",
    );
    let mut rho = String::from("\n| Ar | runs | rho(p, axial fraction): rule | bands |\n|---|---|---|---|\n");
    for &ar in &ars {
        let of: Vec<&ModeRow> = rows
            .iter()
            .filter(|r| r.paper_count > 0 && r.aspect_ratio == ar)
            .chain(intact.iter().copied())
            .collect();
        for k in 0..3 {
            let here: Vec<&ModeRow> = of.iter().copied().filter(|r| range_of(r.p).0 == k).collect();
            if here.is_empty() {
                continue;
            }
            out.push_str(&format!(
                "| {ar} | {} | {} | {} | {} |\n",
                range_of(here[0].p).1,
                here.len(),
                counts(here.iter().map(|r| r.mode.as_str())),
                counts(here.iter().map(|r| band_letter(r))),
            ));
        }
        let corr = |f: fn(&ModeRow) -> Option<f64>| -> String {
            let (p, v): (Vec<f64>, Vec<f64>) = of.iter().filter_map(|r| f(r).map(|x| (r.p, x))).unzip();
            spearman(&p, &v).map_or("-".into(), |x| format!("{x:+.2} ({} runs)", p.len()))
        };
        rho.push_str(&format!(
            "| {ar} | {} | {} | {} |\n",
            of.len(),
            corr(|r| r.axial_fraction),
            corr(|r| r.band_axial_fraction)
        ));
    }
    out.push_str(&rho);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(seed: u64, ar: f64, n: usize, p: f64, rule: &str, bands: Option<&str>, f: f64) -> ModeRow {
        ModeRow {
            seed,
            aspect_ratio: ar,
            paper_count: n,
            count: n,
            b_um: if n == 0 { 0.0 } else { 40.0 },
            p,
            ucs_mpa: 2000.0 - 10_000.0 * p,
            microcracks: 100,
            tensile_fraction: 1.0,
            macrocracks: 1,
            in_macrocracks: 0.5,
            spanning_deg: vec![],
            shear_band_share: 1.0 - f,
            axial_share: f,
            axial_fraction: Some(f),
            macro_tensile_length_share: 1.0,
            mode: rule.into(),
            mode_label: String::new(),
            band_mode: bands.map(str::to_string),
            band_axial_fraction: bands.map(|_| f),
            bands: None,
            in_bands: None,
            band_kinematic: None,
        }
    }

    /// Counts, seed order, the intact runs joining the first range and a perfect rank
    /// correlation, on runs built by hand.
    #[test]
    fn the_tables_count_what_the_runs_say() {
        let rows = vec![
            row(2, 0.0, 0, 0.0, "A", Some("A"), 0.1),
            row(1, 0.0, 0, 0.0, "B", None, 0.2),
            row(1, 0.5, 10, 0.0126, "B", Some("A"), 0.3),
            row(1, 0.5, 20, 0.0251, "C", Some("B"), 0.5),
            row(1, 0.5, 40, 0.0503, "C", Some("C"), 0.9),
        ];
        let s = by_setting(&rows, None);
        assert!(
            s.contains("| intact | 0 | - | 0.0000 | 2000 +- 0 | B A | - A | 1 / 1 / 0 | 1 / 0 / 0 (+1 -) |"),
            "{s}"
        );
        let r = by_range(&rows, None);
        assert!(r.contains("| 0.5 | intact and p < 0.0157 (A) | 3 | 1 / 2 / 0 | 2 / 0 / 0 (+1 -) |"), "{r}");
        assert!(r.contains("| 0.5 | p >= 0.0393 (C) | 1 | 0 / 0 / 1 | 0 / 0 / 1 |"), "{r}");
        assert!(r.contains("| 0.5 | 5 | +0.97 (5 runs) | +1.00 (4 runs) |"), "{r}");
    }
}
