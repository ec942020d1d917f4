//! The Markdown table of Fig 9 and Fig 10's claims (`claims.md` of a curves study): per
//! claim the intact runs' measure, per aspect ratio the rank correlation with p and the mean
//! at low and high p, and the verdict of [`crate::curves`], so that `docs/validation.md`
//! shows it as a generated block ([`crate::docs`]).
//!
//! "Low p" is p < 0.016 and "high p" p > 0.039, about Table 5's boundaries for Ar = 0.5
//! (0.0157, 0.0393): the settings the paper calls brittle and the ones it calls split.
//! The three crack stages are **met** when at least 90 % of the runs show them in order; a
//! smaller Ar changes the curve more when the seed pairs favour it in both the slope and the
//! peak strain by the sign test at 5 %.

use super::{ClaimVerdict, CrackStageCount, CLAIMS};
use crate::records::RecordsProvenance;
use crate::stats::mean_sd;
use crate::strength_run::StrengthRun;
use crate::trends::sign_test_p;
use dem_tests::stages::CurveStages;

/// Upper end of "low p" (exclusive).
pub const LOW_P: f64 = 0.016;
/// Lower end of "high p" (exclusive).
pub const HIGH_P: f64 = 0.039;

/// Decimals for a measure of typical size `x`: none from 100, two from 1, else three.
fn digits(x: f64) -> usize {
    match x.abs() {
        a if a >= 100.0 => 0,
        a if a >= 1.0 => 2,
        _ => 3,
    }
}

/// The table from the claims' verdicts, the crack-stage counts and the staged runs.
pub fn markdown(
    claims: &[ClaimVerdict],
    crack_stages: &[CrackStageCount],
    staged: &[(&StrengthRun, CurveStages)],
    provenance: Option<&RecordsProvenance>,
) -> String {
    let mut ars: Vec<f64> =
        claims.first().map_or(Vec::new(), |c| c.per_aspect_ratio.iter().map(|a| a.aspect_ratio).collect());
    ars.sort_by(|a, b| b.total_cmp(a));
    let mut out = format!(
        "{} runs; {}. Low p: p < {LOW_P}, high p: p > {HIGH_P}; mean +- s.d. over runs, rho over the \
         setting means (critical value {:.3}).\n\n",
        staged.len(),
        RecordsProvenance::line_of(provenance),
        claims.first().map_or(f64::NAN, |c| c.critical_rho),
    );
    out.push_str("| claim | measure | intact |");
    for (k, ar) in ars.iter().enumerate() {
        out.push_str(&if k == 0 {
            format!(" Ar = {ar}: rho; low / high p |")
        } else {
            format!(" Ar = {ar} |")
        });
    }
    out.push_str(" verdict |\n|---|---|---|");
    out.push_str(&"---|".repeat(ars.len()));
    out.push_str("---|\n");
    for c in claims {
        let Some(spec) = CLAIMS.iter().find(|s| s.id == c.id) else { continue };
        let d = digits(c.intact.0);
        out.push_str(&format!("| {} | {} | {:.d$} +- {:.d$} |", c.claim, c.measure, c.intact.0, c.intact.1));
        for &ar in &ars {
            let of = |keep: &dyn Fn(f64) -> bool| -> String {
                let v: Vec<f64> = staged
                    .iter()
                    .filter(|(r, _)| r.key.count > 0 && r.key.aspect_ratio == ar && keep(r.key.p))
                    .filter_map(|(_, s)| (spec.value)(s))
                    .collect();
                if v.is_empty() {
                    "-".into()
                } else {
                    format!("{:.d$}", mean_sd(&v).0)
                }
            };
            let rho = c
                .per_aspect_ratio
                .iter()
                .find(|a| a.aspect_ratio == ar)
                .and_then(|a| a.spearman)
                .map_or("-".into(), |r| format!("{r:+.2}"));
            out.push_str(&format!(" {rho}; {} / {} |", of(&|p| p < LOW_P), of(&|p| p > HIGH_P)));
        }
        out.push_str(&format!(" **{}** |\n", c.verdict));
    }
    // The crack count's three stages: intact first, then the aspect ratios.
    let stage = |ar: f64| crack_stages.iter().find(|s| s.aspect_ratio == ar);
    let cell =
        |s: Option<&CrackStageCount>| s.map_or("-".into(), |s| format!("{} of {}", s.three_stages, s.runs));
    let (all, three): (usize, usize) =
        crack_stages.iter().fold((0, 0), |(a, t), s| (a + s.runs, t + s.three_stages));
    out.push_str(&format!(
        "| three crack stages | quiet, stable, unstable in order | {} |",
        cell(stage(0.0))
    ));
    for &ar in &ars {
        out.push_str(&format!(" {} |", cell(stage(ar))));
    }
    let verdict = if 10 * three >= 9 * all { "**met**" } else { "**not met**" };
    out.push_str(&format!(" {verdict} ({three} of {all}) |\n"));
    // Smaller Ar changes the curve more: the slope and the peak strain, paired by seed.
    let pair = |id: &str| claims.iter().find(|c| c.id == id).map(|c| c.smaller_ar_lower);
    if let (Some(slope), Some(strain)) = (pair("linear_slope"), pair("peak_strain")) {
        let significant = |(f, n): (f64, usize)| {
            let k = (f * n as f64).round() as usize;
            2 * k > n && sign_test_p(k, n) < 0.05
        };
        out.push_str(&format!(
            "| smaller Ar changes the curve more | seed pairs (same seed and setting, neighbouring Ar) with the \
             smaller Ar lower: E_lin / eps_peak (sign test at 5 %) | | {:.0} % / {:.0} % of {} pairs |{} {} |\n",
            100.0 * slope.0,
            100.0 * strain.0,
            slope.1,
            " |".repeat(ars.len().saturating_sub(1)),
            if significant(slope) && significant(strain) { "**met**" } else { "**not met**" }
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn digits_follow_the_size_of_the_measure() {
        assert_eq!(super::digits(1998.0), 0);
        assert_eq!(super::digits(2.18), 2);
        assert_eq!(super::digits(0.495), 3);
    }
}
