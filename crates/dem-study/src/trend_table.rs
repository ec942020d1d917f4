//! The Markdown table of a strength study's trends (Figs 11 and 12): the paper's claims, the
//! measure of each per aspect ratio and a verdict by fixed rules, written as `trends.md` so
//! that `docs/validation.md` shows it as a generated block ([`crate::docs`]).
//!
//! Verdict rules, fixed before the table met the paper's figures:
//! - *falls with p*: Spearman's rho of the setting means against p below minus the 5 %
//!   two-sided critical value ([`critical_rho`]) at an aspect ratio; **met** at every aspect
//!   ratio, **partly met** at some, **not met** at none;
//! - *nonlinear*: the exponential `exp(-b p)` fits with a smaller rms residual than the line
//!   `1 - c p`, counted the same way;
//! - *smaller Ar weaker*: paired if more than half the seed pairs (same seed and setting,
//!   neighbouring Ar) have the smaller Ar lower and the sign test gives p < 0.05; in the
//!   mean if more than half the settings have their means ordered by Ar.

use crate::records::RecordsProvenance;
use crate::trends::{critical_rho, sign_test_p, AspectTrend, StrengthTrends};

/// A verdict over aspect ratios from how many of `n` meet a claim.
fn count_verdict(met: usize, n: usize) -> &'static str {
    match met {
        0 => "**not met**",
        m if m == n => "**met**",
        _ => "**partly met**",
    }
}

/// The aspect ratios, largest first (the paper's order: round pores first).
fn descending(t: &StrengthTrends) -> Vec<&AspectTrend> {
    let mut v: Vec<&AspectTrend> = t.per_aspect_ratio.iter().collect();
    v.sort_by(|a, b| b.aspect_ratio.total_cmp(&a.aspect_ratio));
    v
}

fn rho(v: Option<f64>) -> String {
    v.map_or("-".into(), |r| format!("{r:+.2}"))
}

fn p_value(p: f64) -> String {
    match p {
        p if p < 1e-10 => "p < 1e-10".into(),
        p if p < 0.01 => format!("p = {p:.0e}"),
        p => format!("p = {p:.2}"),
    }
}

/// The ordering row's measure and verdict.
fn ordering(t: &StrengthTrends) -> (String, &'static str) {
    let o = &t.ordering;
    let ordered = (o.ordered_fraction * o.settings as f64).round() as usize;
    let weaker = (o.smaller_weaker_fraction * o.pairs as f64).round() as usize;
    let p = sign_test_p(weaker, o.pairs);
    let paired = 2 * weaker > o.pairs && p < 0.05;
    let in_mean = 2 * ordered > o.settings;
    let measure = format!(
        "{ordered} of {} settings; {weaker} of {} pairs ({:.0} %, sign test {})",
        o.settings,
        o.pairs,
        100.0 * o.smaller_weaker_fraction,
        p_value(p)
    );
    let verdict = match (in_mean, paired, ordered == o.settings) {
        (true, true, true) => "**met** in every setting and paired",
        (true, true, false) => "**met** in the mean and paired, not in every setting",
        (false, true, _) => "**met** paired, not in the mean",
        (true, false, _) => "**partly met**: in the mean, not paired",
        (false, false, _) => "**not met**",
    };
    (measure, verdict)
}

/// The table: `initiation` for Fig 12 (the crack-initiation stress), else Fig 11 (the UCS);
/// `intact` is the intact runs' (mean, s.d., seeds) in MPa; `ratio` the trends of the
/// initiation stress over the strength (Fig 12 only); `runs` the runs read.
pub fn markdown(
    initiation: bool,
    intact: (f64, f64, usize),
    trends: &StrengthTrends,
    ratio: Option<&StrengthTrends>,
    runs: usize,
    provenance: Option<&RecordsProvenance>,
) -> String {
    let (name, norm) = if initiation { ("sigma_ci", "sigma_ci / sigma_ci0") } else { ("UCS", "UCS / UCS0") };
    let ars = descending(trends);
    let mut out = String::new();
    out.push_str(&format!(
        "{runs} runs; {}. Intact {name} {:.0} +- {:.0} MPa ({} seeds).\n\n",
        RecordsProvenance::line_of(provenance),
        intact.0,
        intact.1,
        intact.2
    ));
    out.push_str("| claim (paper) | measure |");
    for a in &ars {
        out.push_str(&format!(" Ar = {} |", a.aspect_ratio));
    }
    out.push_str(" verdict |\n|---|---|");
    out.push_str(&"---|".repeat(ars.len()));
    out.push_str("---|\n");
    let row = |out: &mut String, claim: &str, measure: &str, cells: Vec<String>, verdict: &str| {
        out.push_str(&format!("| {claim} | {measure} |"));
        for c in cells {
            out.push_str(&format!(" {c} |"));
        }
        out.push_str(&format!(" {verdict} |\n"));
    };
    let falls =
        ars.iter().filter(|a| a.spearman_settings.is_some_and(|r| r < -critical_rho(a.settings))).count();
    row(
        &mut out,
        &format!("{name} falls with p"),
        "Spearman rho over the settings / over the distinct p",
        ars.iter().map(|a| format!("{} / {}", rho(a.spearman_settings), rho(a.spearman_equal_p))).collect(),
        count_verdict(falls, ars.len()),
    );
    let curved = ars.iter().filter(|a| a.fit.is_some_and(|f| f.rms_exponential < f.rms_linear)).count();
    row(
        &mut out,
        "nonlinear fall",
        &format!("{norm} = exp(-b p): b, 95 % (rms: exp / line)"),
        ars.iter()
            .map(|a| {
                a.fit.map_or("-".into(), |f| {
                    format!(
                        "{:.1} [{:.1}, {:.1}] ({:.3} / {:.3})",
                        f.b, f.b_ci95.0, f.b_ci95.1, f.rms_exponential, f.rms_linear
                    )
                })
            })
            .collect(),
        count_verdict(curved, ars.len()),
    );
    let (measure, verdict) = ordering(trends);
    let mut cells = vec![measure];
    cells.extend(std::iter::repeat_n(String::new(), ars.len().saturating_sub(1)));
    let order: Vec<String> = trends.ordering.aspect_ratios.iter().map(|a| a.to_string()).collect();
    row(
        &mut out,
        "smaller Ar weaker",
        &format!(
            "settings with the means ordered {}; seed pairs with the smaller Ar lower",
            order.join(" < ")
        ),
        cells,
        verdict,
    );
    if let Some(r) = ratio {
        row(
            &mut out,
            "sigma_ci / UCS against p (no claim)",
            "Spearman rho over the settings",
            descending(r).iter().map(|a| rho(a.spearman_settings)).collect(),
            "reported",
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trends::{AspectOrdering, ExpFit};

    fn trend(ar: f64, rho: f64, exp_better: bool) -> AspectTrend {
        let (e, l) = if exp_better { (0.05, 0.1) } else { (0.1, 0.05) };
        AspectTrend {
            aspect_ratio: ar,
            settings: 20,
            spearman_settings: Some(rho),
            spearman_equal_p: Some(rho),
            distinct_p: 19,
            fit: Some(ExpFit {
                b: 10.0,
                b_ci95: (9.0, 11.0),
                points: 20,
                rms_exponential: e,
                c: 8.0,
                rms_linear: l,
            }),
        }
    }

    fn trends(rhos: [f64; 3], exp_better: [bool; 3], ordered: f64, weaker: f64) -> StrengthTrends {
        StrengthTrends {
            per_aspect_ratio: vec![
                trend(0.2, rhos[0], exp_better[0]),
                trend(0.5, rhos[1], exp_better[1]),
                trend(1.0, rhos[2], exp_better[2]),
            ],
            ordering: AspectOrdering {
                aspect_ratios: vec![0.2, 0.5, 1.0],
                settings: 20,
                ordered_fraction: ordered,
                pairs: 200,
                smaller_weaker_fraction: weaker,
            },
        }
    }

    /// Each rule on synthetic trends: a weak rho (above the critical 0.444 in size) and a
    /// line that fits better fail their rows; the ordering verdicts follow the two tests.
    #[test]
    fn the_verdicts_follow_their_rules() {
        let all =
            markdown(false, (2000.0, 60.0, 5), &trends([-0.9; 3], [true; 3], 0.75, 0.79), None, 305, None);
        assert!(all.contains("| UCS falls with p |") && all.contains("| **met** |\n| nonlinear"), "{all}");
        assert!(all.contains("**met** in the mean and paired, not in every setting"), "{all}");
        assert!(all.contains("| Ar = 1 | Ar = 0.5 | Ar = 0.2 |"), "largest Ar first: {all}");
        let weak = markdown(
            false,
            (2000.0, 60.0, 5),
            &trends([-0.9, -0.3, -0.9], [true, false, false], 0.4, 0.52),
            None,
            305,
            None,
        );
        let lines: Vec<&str> = weak.lines().collect();
        assert!(
            lines.iter().any(|l| l.starts_with("| UCS falls") && l.ends_with("**partly met** |")),
            "{weak}"
        );
        assert!(
            lines.iter().any(|l| l.starts_with("| nonlinear") && l.ends_with("**partly met** |")),
            "{weak}"
        );
        // 104 of 200 pairs is no evidence, and 8 of 20 settings is not a majority.
        assert!(
            lines.iter().any(|l| l.starts_with("| smaller Ar") && l.ends_with("**not met** |")),
            "{weak}"
        );
        let none = markdown(true, (1200.0, 90.0, 5), &trends([0.1; 3], [false; 3], 1.0, 0.5), None, 10, None);
        assert!(
            none.contains("| sigma_ci falls with p |") && none.contains("**not met** |\n| nonlinear"),
            "{none}"
        );
        assert!(none.contains("**partly met**: in the mean, not paired"), "{none}");
    }
}
