//! The Markdown tables of the Table 1 study: every material set beside the paper's DEM
//! column with a verdict by Table 1's tolerances (`table1.md`), and every seed of every set
//! (`table1-seeds.md`), so that `docs/validation.md` shows them as generated blocks
//! ([`crate::docs`]).
//!
//! Tolerances (the calibration's, `docs/calibration.md`): E, UCS and the bending strength
//! within 5 % of the paper, nu within 0.02; K_IC is reported, not a target (its verdict cell
//! says so).

use super::{Table1Run, Table1Study};
use crate::records::RecordsProvenance;
use crate::stats::mean_sd;
use std::collections::BTreeMap;

/// A property of the table: its key in a run's values, its name with unit, decimals and
/// tolerance against the paper (relative, or absolute for nu; `None`: reported).
struct Property {
    key: &'static str,
    name: &'static str,
    digits: usize,
    tolerance: Option<Tolerance>,
}

#[derive(Clone, Copy)]
enum Tolerance {
    Relative(f64),
    Absolute(f64),
}

const PROPERTIES: [Property; 6] = [
    Property { key: "E_GPa", name: "E (GPa)", digits: 1, tolerance: Some(Tolerance::Relative(0.05)) },
    Property { key: "nu", name: "nu", digits: 3, tolerance: Some(Tolerance::Absolute(0.02)) },
    Property { key: "UCS_MPa", name: "UCS (MPa)", digits: 0, tolerance: Some(Tolerance::Relative(0.05)) },
    Property {
        key: "bending_MPa",
        name: "bending strength (MPa)",
        digits: 1,
        tolerance: Some(Tolerance::Relative(0.05)),
    },
    Property { key: "KIC_MPa_sqrt_m", name: "K_IC, slot notch (MPa m^0.5)", digits: 2, tolerance: None },
    Property {
        key: "KIC_sharp_MPa_sqrt_m",
        name: "K_IC, sharp crack (MPa m^0.5)",
        digits: 2,
        tolerance: None,
    },
];

fn values<'a>(runs: &'a [Table1Run], set: &'a str, key: &'a str) -> impl Iterator<Item = (u64, f64)> + 'a {
    runs.iter()
        .filter(move |r| r.material == set)
        .filter_map(move |r| r.values.get(key).map(|v| (r.seed, *v)))
}

/// The cell of one set and property: mean +- s.d. over the seeds, the departure from the
/// paper and the verdict.
fn cell(p: &Property, v: &[f64], paper: Option<f64>) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let d = p.digits;
    let (m, sd) = mean_sd(v);
    let mut s = if v.len() > 1 { format!("{m:.d$} +- {sd:.d$}") } else { format!("{m:.d$}") };
    if let Some(paper) = paper {
        match p.tolerance {
            Some(Tolerance::Absolute(t)) => {
                let off = m - paper;
                let ok = off.abs() <= t;
                s.push_str(&format!(" ({off:+.3}): {}", if ok { "met" } else { "**not met**" }));
            }
            Some(Tolerance::Relative(t)) => {
                let off = m / paper - 1.0;
                let ok = off.abs() <= t;
                s.push_str(&format!(" ({:+.1} %): {}", 100.0 * off, if ok { "met" } else { "**not met**" }));
            }
            None => s.push_str(&format!(" ({:+.0} %): reported", 100.0 * (m / paper - 1.0))),
        }
    }
    s
}

/// `table1.md`: the properties by set beside the paper, with the seeds and the intact UCS
/// failure modes (the macrocrack rule of `docs/modes.md`).
pub fn markdown(study: &Table1Study, runs: &[Table1Run], provenance: Option<&RecordsProvenance>) -> String {
    let mut out = format!(
        "{} runs; {}. Mean +- s.d. over the seeds (departure from the paper): verdict; tolerances 5 % \
         (nu 0.02), K_IC reported.\n\n| property | paper DEM |",
        runs.len(),
        RecordsProvenance::line_of(provenance)
    );
    let sets: Vec<&str> = study.materials.iter().map(|m| m.name.as_str()).collect();
    for s in &sets {
        let seeds: std::collections::BTreeSet<u64> =
            runs.iter().filter(|r| r.material == *s).map(|r| r.seed).collect();
        out.push_str(&format!(" `{s}` ({} seeds) |", seeds.len()));
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(sets.len()));
    out.push('\n');
    for p in &PROPERTIES {
        let paper = study.paper.get(p.key.replace("_sharp", "").as_str()).copied();
        out.push_str(&format!("| {} | {} |", p.name, paper.map_or("-".into(), |v| v.to_string())));
        for s in &sets {
            let v: Vec<f64> = values(runs, s, p.key).map(|x| x.1).collect();
            out.push_str(&format!(" {} |", cell(p, &v, paper)));
        }
        out.push('\n');
    }
    out.push_str("| UCS failure mode (rule) | brittle fracture |");
    for s in &sets {
        let mut modes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in runs.iter().filter(|r| r.material == *s) {
            if let Some(m) = r.mode {
                *modes.entry(m.letter()).or_default() += 1;
            }
        }
        let c: Vec<String> = modes.iter().map(|(k, n)| format!("{n} {k}")).collect();
        out.push_str(&format!(" {} |", if c.is_empty() { "-".into() } else { c.join(", ") }));
    }
    out.push('\n');
    out
}

/// `table1-seeds.md`: one row per set and seed.
pub fn by_seed(study: &Table1Study, runs: &[Table1Run]) -> String {
    let mut out = String::from(
        "| set | seed | E (GPa) | nu | UCS (MPa) | sigma_ci (MPa) | mode (axial fraction) | bending (MPa) | \
         K_IC slot | K_IC crack |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for m in &study.materials {
        let seeds: std::collections::BTreeSet<u64> =
            runs.iter().filter(|r| r.material == m.name).map(|r| r.seed).collect();
        for seed in seeds {
            let of: Vec<&Table1Run> =
                runs.iter().filter(|r| r.material == m.name && r.seed == seed).collect();
            let get = |k: &str, d: usize| {
                of.iter().find_map(|r| r.values.get(k)).map_or("-".into(), |v| format!("{v:.d$}"))
            };
            let mode = of.iter().find_map(|r| r.mode.map(|md| (md, r.values.get("axial_fraction")))).map_or(
                "-".into(),
                |(md, f)| match f {
                    Some(f) => format!("{} ({f:.2})", md.letter()),
                    None => md.letter().to_string(),
                },
            );
            out.push_str(&format!(
                "| `{}` | {seed} | {} | {} | {} | {} | {mode} | {} | {} | {} |\n",
                m.name,
                get("E_GPa", 1),
                get("nu", 3),
                get("UCS_MPa", 0),
                get("sigma_ci_MPa", 0),
                get("bending_MPa", 1),
                get("KIC_MPa_sqrt_m", 2),
                get("KIC_sharp_MPa_sqrt_m", 2),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_apply_the_tolerances() {
        let e = &PROPERTIES[0];
        assert_eq!(cell(e, &[420.0, 422.0], Some(419.0)), "421.0 +- 1.4 (+0.5 %): met");
        assert!(cell(e, &[390.0], Some(419.0)).ends_with("(-6.9 %): **not met**"));
        let nu = &PROPERTIES[1];
        assert_eq!(cell(nu, &[0.13], Some(0.14)), "0.130 (-0.010): met");
        assert!(cell(nu, &[0.11], Some(0.14)).ends_with("**not met**"));
        let kic = &PROPERTIES[4];
        assert_eq!(cell(kic, &[4.6, 4.8], Some(3.7)), "4.70 +- 0.14 (+27 %): reported");
        assert_eq!(cell(kic, &[], Some(3.7)), "-");
    }
}
