//! The "current numbers" page (`docs/current.md`): one row per result of the paper with
//! our headline figure and its verdict, drawn from the tables and summaries the studies
//! write from the committed records. It is the generated block `study=current scale=all
//! file=current.md` ([`crate::docs`]), so it cannot drift from the validation tables it
//! condenses.

use std::path::Path;

/// The studies the page reads, with their scales.
pub const SOURCES: [(&str, &str); 11] = [
    ("table1", "paper"),
    ("fig11", "full"),
    ("fig12", "full"),
    ("fig9", "full"),
    ("fig13", "paper"),
    ("fig13", "full"),
    ("fig7", "full"),
    ("fig5", "full"),
    ("fig8", "full"),
    ("envelope", "full"),
    ("modes-sensitivity", "full"),
];

/// The cells of the body rows of the Markdown tables in `md` (header and separator left out).
fn table_rows(md: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut header = true;
    for line in md.lines().map(str::trim) {
        if !line.starts_with('|') {
            header = true;
            continue;
        }
        if line.starts_with("|---") {
            header = false;
            continue;
        }
        if header {
            continue;
        }
        out.push(line.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect());
    }
    out
}

/// The verdict cells (the last column) of a table, counted as `3 met, 1 partly met`.
fn verdict_counts(md: &str) -> String {
    let mut met = [0usize; 3];
    for row in table_rows(md) {
        let v = row.last().map(String::as_str).unwrap_or("");
        if v.contains("not met") {
            met[2] += 1;
        } else if v.contains("partly met") {
            met[1] += 1;
        } else if v.contains("met") {
            met[0] += 1;
        }
    }
    let names = ["met", "partly met", "not met"];
    let parts: Vec<String> =
        met.iter().zip(names).filter(|(n, _)| **n > 0).map(|(n, name)| format!("{n} {name}")).collect();
    if parts.is_empty() {
        "no verdicts".into()
    } else {
        parts.join(", ")
    }
}

/// The letter with strictly more runs than every other in `counts` (`-` for a tie or none).
fn modal(counts: &serde_json::Value) -> String {
    let Some(m) = counts.as_object() else { return "-".into() };
    let mut v: Vec<(&String, u64)> = m.iter().map(|(k, n)| (k, n.as_u64().unwrap_or(0))).collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.1));
    match v.as_slice() {
        [(k, a), rest @ ..] if rest.first().is_none_or(|r| r.1 < *a) => k.to_string(),
        _ => "-".into(),
    }
}

/// What the page needs of one study: the folder it wrote its outputs to, and whether it
/// drew every run from the records (the error says what is missing; the outputs it wrote
/// from the runs it has may still be there).
pub type Source<'a> = &'a dyn Fn(&str, &str) -> (std::path::PathBuf, Result<(), crate::StudyError>);

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap_or_default()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir, "summary.json")).unwrap_or(serde_json::Value::Null)
}

/// How many runs a study's error says have no record: it reads "N runs failed: ..." or
/// "N of M runs failed: ..." when runs are missing.
fn runs_missing(error: &str) -> Option<usize> {
    let (head, _) = error.split_once(" runs failed")?;
    head.split_whitespace().next()?.parse().ok()
}

/// The page; `source(study, scale)` gives the folder a study wrote at a scale (rendering it
/// from the records if need be). A study that cannot be drawn from the records gives a row
/// that says so.
pub fn render(source: Source<'_>) -> String {
    let whole = |study: &str, scale: &str| {
        let (dir, done) = source(study, scale);
        done.map(|()| dir)
    };
    let mut rows: Vec<[String; 4]> = Vec::new();
    let mut add = |item: &str, scale: &str, ours: String, verdict: String| {
        rows.push([item.to_string(), scale.to_string(), ours, verdict]);
    };
    // A study the records cannot draw (runs missing): say so, with the command that computes it.
    let missing = |e: crate::StudyError| {
        let e = e.to_string();
        match runs_missing(&e) {
            Some(n) => format!("{n} runs not in the committed records yet"),
            None => format!("not drawn from the records: {}", e.chars().take(120).collect::<String>()),
        }
    };
    // Table 1 row by row, also while some of its runs are not recorded yet.
    let (dir, done) = source("table1", "paper");
    for row in table_rows(&read(&dir, "table1.md")) {
        if let [name, paper, cells @ ..] = row.as_slice() {
            if let Some(cell) = cells.first() {
                let (ours, verdict) = match cell.split_once(": ") {
                    Some(split) => split,
                    None if cell == "-" => ("-", "not in the records yet"),
                    None => (cell.as_str(), "reported"),
                };
                add(&format!("Table 1: {name} (paper {paper})"), "paper", ours.into(), verdict.into());
            }
        }
    }
    if let Err(e) = done {
        add("Table 1", "paper", missing(e), "-".into());
    }
    for (study, item) in [
        ("fig11", "Fig 11: UCS against p (falls, nonlinear, smaller Ar weaker)"),
        ("fig12", "Fig 12: crack initiation against p (same claims)"),
    ] {
        match whole(study, "full") {
            Ok(dir) => {
                let md = read(&dir, "trends.md");
                let b: Vec<String> = table_rows(&md)
                    .iter()
                    .find(|r| r.first().is_some_and(|c| c == "nonlinear fall"))
                    .map(|r| {
                        r[2..r.len() - 1]
                            .iter()
                            .map(|c| c.split(' ').next().unwrap_or("").to_string())
                            .collect()
                    })
                    .unwrap_or_default();
                add(
                    item,
                    "full",
                    format!("exp(-b p) with b = {} (Ar = 1, 0.5, 0.2)", b.join(", ")),
                    verdict_counts(&md),
                );
            }
            Err(e) => add(item, "full", missing(e), "-".into()),
        }
    }
    match whole("fig9", "full") {
        Ok(dir) => {
            let md = read(&dir, "claims.md");
            add(
                "Figs 9, 10: the curves and their stages",
                "full",
                format!("{} claims", table_rows(&md).len()),
                verdict_counts(&md),
            );
        }
        Err(e) => add("Figs 9, 10", "full", missing(e), "-".into()),
    }
    for scale in ["paper", "full"] {
        match whole("fig13", scale) {
            Ok(dir) => {
                let md = read(&dir, "claims.md");
                let e0 = summary(&dir)["E0_GPa"]["mean"].as_f64().unwrap_or(f64::NAN);
                add(
                    "Fig 13: E/E0 against MT and SC (per Ar)",
                    scale,
                    format!("E0 {e0:.0} GPa"),
                    verdict_counts(&md),
                );
            }
            Err(e) => add("Fig 13", scale, missing(e), "-".into()),
        }
    }
    // Modes: the commonest letter of each reading against the paper's.
    match whole("fig7", "full") {
        Ok(dir) => {
            let s = summary(&dir);
            let points = s["points"].as_array().cloned().unwrap_or_default();
            let mut rule = Vec::new();
            let mut bands = Vec::new();
            let mut hits = (0, 0);
            for (ar, paper) in [(1.0, "A"), (0.5, "B"), (0.2, "C")] {
                let of: Vec<&serde_json::Value> = points
                    .iter()
                    .filter(|p| p["paper_count"].as_u64() > Some(0) && p["aspect_ratio"].as_f64() == Some(ar))
                    .collect();
                let count = |key: &str| {
                    let mut m = serde_json::Map::new();
                    for p in &of {
                        let l = p[key].as_str().unwrap_or("-").to_string();
                        let n = m.get(&l).and_then(|v| v.as_u64()).unwrap_or(0) + 1;
                        m.insert(l, n.into());
                    }
                    modal(&serde_json::Value::Object(m))
                };
                let (r, b) = (count("mode"), count("band_mode"));
                hits.0 += usize::from(r == paper);
                hits.1 += usize::from(b == paper);
                rule.push(r);
                bands.push(b);
            }
            add(
                "Fig 7: mode at p = 0.0212, Ar = 1, 0.5, 0.2 (paper A, B, C)",
                "full",
                format!("rule {}; bands {}", rule.join(" "), bands.join(" ")),
                format!("rule {} of 3, bands {} of 3", hits.0, hits.1),
            );
        }
        Err(e) => add("Fig 7", "full", missing(e), "-".into()),
    }
    match whole("fig5", "full") {
        Ok(dir) => {
            let s = summary(&dir);
            let ranges = &s["paper_ranges"]["0.5"];
            let mut rule = Vec::new();
            let mut bands = Vec::new();
            let mut hits = (0, 0);
            for (range, paper) in [("1: p < 0.0157", "A"), ("2: 0.0157-0.0393", "B"), ("3: p > 0.0393", "C")]
            {
                let (r, b) = (modal(&ranges[range]["rule"]), modal(&ranges[range]["bands"]));
                hits.0 += usize::from(r == paper);
                hits.1 += usize::from(b == paper);
                rule.push(r);
                bands.push(b);
            }
            add(
                "Table 5, Ar = 0.5: commonest mode below 0.0157, to 0.0393, above (paper A, B, C)",
                "full",
                format!("rule {}; bands {}", rule.join(" "), bands.join(" ")),
                format!("rule {} of 3, bands {} of 3", hits.0, hits.1),
            );
        }
        Err(e) => add("Table 5", "full", missing(e), "-".into()),
    }
    const FIG8: &str = "Fig 8: mode map over 1/Ar and p (A at low p, C at high p, critical p falling as pores flatten, region D)";
    match whole("fig8", "full") {
        Ok(dir) => {
            let md = read(&dir, "fig8-claims.md");
            let of = |reading: &str| {
                let rows: Vec<&str> = md.lines().filter(|l| l.contains(&format!("| {reading} |"))).collect();
                verdict_counts(&format!("| claim |\n|---|\n{}", rows.join("\n")))
            };
            let ars = summary(&dir)["points"]
                .as_array()
                .map(|p| {
                    let ar = p.iter().filter(|x| x["paper_count"].as_u64() > Some(0));
                    ar.filter_map(|x| x["aspect_ratio"].as_f64().map(f64::to_bits))
                        .collect::<std::collections::BTreeSet<_>>()
                        .len()
                })
                .unwrap_or(0);
            add(
                FIG8,
                "full",
                format!("{ars} aspect ratios, 5 claims per reading"),
                format!("rule {}; bands {}", of("rule"), of("bands")),
            );
        }
        Err(e) => add(FIG8, "full", missing(e), "-".into()),
    }
    match whole("modes-sensitivity", "full") {
        Ok(dir) => {
            let s = summary(&dir);
            let sel = &s["selection"];
            // Confirmation levels (seeds not used to choose) with all their runs, as scored.
            let confirmed: Vec<String> = s["levels"]
                .as_array()
                .into_iter()
                .flatten()
                .filter(|l| l["role"] == "confirmation" && l["runs_found"] == l["runs_expected"])
                .map(|l| {
                    format!(
                        "; {} scores {} / {} of {} (bands / rule)",
                        l["name"].as_str().unwrap_or("-"),
                        l["score_bands"],
                        l["score_rule"],
                        l["settings"].as_array().map_or(0, Vec::len)
                    )
                })
                .collect();
            add(
                "What moves the mode (sensitivity study)",
                "full",
                format!(
                    "configuration: {}{}",
                    sel["chosen"].as_str().unwrap_or("undecided"),
                    confirmed.concat()
                ),
                sel["reason"].as_str().unwrap_or("-").to_string(),
            );
        }
        Err(e) => add("What moves the mode", "full", missing(e), "-".into()),
    }
    match whole("envelope", "full") {
        Ok(dir) => {
            let s = &summary(&dir)["summary"];
            let mc = &s["mohr_coulomb"];
            add(
                "Beyond the paper: strength envelope",
                "full",
                format!(
                    "Mohr-Coulomb c = {:.0} MPa, phi = {:.1} deg; direct tension {:.0} MPa",
                    mc["cohesion"].as_f64().unwrap_or(f64::NAN) / 1e6,
                    mc["friction_angle_deg"].as_f64().unwrap_or(f64::NAN),
                    s["tension"]["strength_mpa"][0].as_f64().unwrap_or(f64::NAN)
                ),
                "reported".into(),
            );
        }
        Err(e) => add("Strength envelope", "full", missing(e), "-".into()),
    }
    let mut out = String::from("| result | scale | ours | verdict |\n|---|---|---|---|\n");
    for r in rows {
        out.push_str(&format!("| {} | {} | {} | {} |\n", r[0], r[1], r[2], r[3]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_runs_are_counted_from_either_error_form() {
        assert_eq!(runs_missing("200 of 505 runs failed: [\"s1\"]"), Some(200));
        assert_eq!(runs_missing("3 runs failed: [\"a\"]"), Some(3));
        assert_eq!(runs_missing("study fig8 has no scale 'x'"), None);
    }

    #[test]
    fn tables_and_verdicts_are_read_back() {
        let md = "head line\n\n| a | verdict |\n|---|---|\n| x | **met** |\n| y | **not met** |\n| z | **partly met** |\n| w | **met** in the mean |\n";
        assert_eq!(table_rows(md).len(), 4);
        assert_eq!(verdict_counts(md), "2 met, 1 partly met, 1 not met");
        assert_eq!(modal(&serde_json::json!({"A": 3, "B": 2})), "A");
        assert_eq!(modal(&serde_json::json!({"A": 2, "B": 2})), "-");
        assert_eq!(modal(&serde_json::json!({})), "-");
    }
}
