//! Trend statistics of a strength study over its pore grid: the rank correlation of a
//! property with the pore content p, the fit `value / value0 = exp(-b p)` with its 95 %
//! confidence interval, and the ordering of the aspect ratios at equal p (the verdicts of
//! Figs 11 and 12 in docs/validation.md).

use crate::stats::mean_sd;
use crate::strength_run::StrengthRun;
use serde::Serialize;
use std::collections::BTreeMap;

/// Ranks of `v` from 1, ties sharing their average rank.
pub fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut out = vec![0.0; v.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && v[order[end]] == v[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) share the mean of the ranks start+1 ..= end.
        let rank = 0.5 * (start + 1 + end) as f64;
        for &k in &order[start..end] {
            out[k] = rank;
        }
        start = end;
    }
    out
}

/// Pearson's correlation coefficient of `x` and `y`; `None` with fewer than two points or a
/// constant series.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    let (mx, _) = mean_sd(x);
    let (my, _) = mean_sd(y);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Spearman's rank correlation of `x` and `y` (Pearson's coefficient of their ranks, ties
/// averaged).
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    pearson(&ranks(x), &ranks(y))
}

/// The 0.975 quantile of Student's t distribution with `df` degrees of freedom (the half
/// width of a two-sided 95 % interval in standard errors): tabulated values for df 1 to 9,
/// the Cornish-Fisher expansion about the normal quantile beyond (error below 1e-4).
pub fn student_t_975(df: usize) -> f64 {
    match df {
        0 => f64::INFINITY,
        1 => 12.706_204_736,
        2 => 4.302_652_730,
        3 => 3.182_446_305,
        4 => 2.776_445_105,
        5 => 2.570_581_836,
        6 => 2.446_911_851,
        7 => 2.364_624_252,
        8 => 2.306_004_135,
        9 => 2.262_157_163,
        _ => {
            let z: f64 = 1.959_963_985;
            let n = df as f64;
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            let g4 =
                (79.0 * z.powi(9) + 776.0 * z.powi(7) + 1482.0 * z.powi(5) - 1920.0 * z.powi(3) - 945.0 * z)
                    / 92160.0;
            z + g1 / n + g2 / n.powi(2) + g3 / n.powi(3) + g4 / n.powi(4)
        }
    }
}

/// The 5 % two-sided critical value of a correlation over `n` points (t test on rho);
/// infinite below three points.
pub fn critical_rho(n: usize) -> f64 {
    if n < 3 {
        return f64::INFINITY;
    }
    let t = student_t_975(n - 2);
    t / ((n - 2) as f64 + t * t).sqrt()
}

/// The two-sided exact sign test: the probability, with a fair coin, of an outcome of `n`
/// tosses at least as far from `n / 2` as `k` heads (1 for `n = 0`).
pub fn sign_test_p(k: usize, n: usize) -> f64 {
    if n == 0 {
        return 1.0;
    }
    let far = k.max(n - k);
    // ln C(n, j) 2^-n summed over j >= far, by the recurrence C(n, j + 1) = C(n, j) (n - j) / (j + 1).
    let mut ln_c: f64 = 0.0;
    let mut tail = 0.0;
    for j in 0..=n {
        if j >= far {
            tail += (ln_c - n as f64 * std::f64::consts::LN_2).exp();
        }
        if j < n {
            ln_c += ((n - j) as f64).ln() - ((j + 1) as f64).ln();
        }
    }
    let p = if 2 * far == n { 1.0 } else { 2.0 * tail };
    p.min(1.0)
}

/// The fit of normalised values `y = value / value0` over the pore content:
/// `y = exp(-b p)` by least squares on `ln y` (through the intact point), beside the straight
/// line `y = 1 - c p` by least squares on `y`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExpFit {
    /// Decay constant b (-).
    pub b: f64,
    /// Its 95 % confidence interval (t distribution, n - 1 degrees of freedom).
    pub b_ci95: (f64, f64),
    /// Points fitted.
    pub points: usize,
    /// Root-mean-square residual of the exponential in y.
    pub rms_exponential: f64,
    /// Slope c of the straight line.
    pub c: f64,
    /// Root-mean-square residual of the straight line in y.
    pub rms_linear: f64,
}

/// Fits `y = exp(-b p)` and `y = 1 - c p` to positive normalised values `y` at contents `p`;
/// `None` with fewer than two points, a zero p everywhere or a value that is not positive.
pub fn fit_exponential(p: &[f64], y: &[f64]) -> Option<ExpFit> {
    let n = p.len();
    if n != y.len() || n < 2 || y.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return None;
    }
    let spp: f64 = p.iter().map(|x| x * x).sum();
    if spp <= 0.0 {
        return None;
    }
    let b = -p.iter().zip(y).map(|(x, v)| x * v.ln()).sum::<f64>() / spp;
    let s2 = p.iter().zip(y).map(|(x, v)| (v.ln() + b * x).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = student_t_975(n - 1) * (s2 / spp).sqrt();
    let c = p.iter().zip(y).map(|(x, v)| x * (1.0 - v)).sum::<f64>() / spp;
    let rms = |f: &dyn Fn(f64) -> f64| {
        (p.iter().zip(y).map(|(x, v)| (v - f(*x)).powi(2)).sum::<f64>() / n as f64).sqrt()
    };
    Some(ExpFit {
        b,
        b_ci95: (b - half, b + half),
        points: n,
        rms_exponential: rms(&|x| (-b * x).exp()),
        c,
        rms_linear: rms(&|x| 1.0 - c * x),
    })
}

/// The trends of one aspect ratio.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AspectTrend {
    /// Aspect ratio b/a.
    pub aspect_ratio: f64,
    /// Pore settings with a value.
    pub settings: usize,
    /// Spearman's rho of the seed-mean value against p over the settings.
    pub spearman_settings: Option<f64>,
    /// Spearman's rho against p after averaging the settings of equal p (the b2 of a row).
    pub spearman_equal_p: Option<f64>,
    /// Distinct p values of that correlation.
    pub distinct_p: usize,
    /// The fit of seed-mean value / intact mean over p.
    pub fit: Option<ExpFit>,
}

/// How often the smaller aspect ratio is the weaker at equal p.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AspectOrdering {
    /// Aspect ratios, smallest first.
    pub aspect_ratios: Vec<f64>,
    /// Settings (equal N and p) with a seed mean at every aspect ratio.
    pub settings: usize,
    /// Fraction of them whose seed means rise strictly with the aspect ratio.
    pub ordered_fraction: f64,
    /// Seed-setting pairs of neighbouring aspect ratios compared (same seed, N and p).
    pub pairs: usize,
    /// Fraction of those pairs in which the smaller aspect ratio has the smaller value.
    pub smaller_weaker_fraction: f64,
}

/// The trend statistics of `value` over the runs of a strength study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrengthTrends {
    /// Per aspect ratio.
    pub per_aspect_ratio: Vec<AspectTrend>,
    /// Across aspect ratios.
    pub ordering: AspectOrdering,
}

/// A setting's key across aspect ratios: the paper count and p (equal at equal N and b2).
fn setting_key(r: &StrengthRun) -> (usize, String) {
    (r.key.paper_count, format!("{:.6e}", r.key.p))
}

/// Trend statistics of `value` (a property of a run; `None` where it has none) over `runs`
/// (pore runs and the intact runs, `count` 0, that normalise the fit).
pub fn strength_trends(runs: &[StrengthRun], value: &dyn Fn(&StrengthRun) -> Option<f64>) -> StrengthTrends {
    let intact: Vec<f64> = runs.iter().filter(|r| r.key.count == 0).filter_map(value).collect();
    let intact_mean = if intact.is_empty() { f64::NAN } else { mean_sd(&intact).0 };
    let mut ars: Vec<f64> = runs.iter().filter(|r| r.key.count > 0).map(|r| r.key.aspect_ratio).collect();
    ars.sort_by(f64::total_cmp);
    ars.dedup();
    // value per (aspect ratio, setting, seed) and the seed means per (aspect ratio, setting).
    let mut by_seed: BTreeMap<(String, (usize, String), u64), f64> = BTreeMap::new();
    let mut means: BTreeMap<(String, (usize, String)), (f64, f64)> = BTreeMap::new();
    let ar_key = |ar: f64| format!("{ar}");
    for &ar in &ars {
        let mut groups: BTreeMap<(usize, String), Vec<(f64, f64)>> = BTreeMap::new();
        for r in runs.iter().filter(|r| r.key.count > 0 && r.key.aspect_ratio == ar) {
            if let Some(v) = value(r) {
                groups.entry(setting_key(r)).or_default().push((r.key.p, v));
                by_seed.insert((ar_key(ar), setting_key(r), r.key.seed), v);
            }
        }
        for (k, g) in groups {
            let v: Vec<f64> = g.iter().map(|x| x.1).collect();
            means.insert((ar_key(ar), k), (g[0].0, mean_sd(&v).0));
        }
    }
    let per_aspect_ratio = ars
        .iter()
        .map(|&ar| {
            let pts: Vec<(f64, f64)> =
                means.iter().filter(|(k, _)| k.0 == ar_key(ar)).map(|(_, &(p, m))| (p, m)).collect();
            let (p, m): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
            let mut at_p: BTreeMap<String, Vec<f64>> = BTreeMap::new();
            for &(pp, mm) in &pts {
                at_p.entry(format!("{pp:.6e}")).or_default().push(mm);
            }
            let (pe, me): (Vec<f64>, Vec<f64>) =
                at_p.iter().map(|(k, v)| (k.parse::<f64>().unwrap_or(f64::NAN), mean_sd(v).0)).unzip();
            let normalised: Vec<f64> = m.iter().map(|v| v / intact_mean).collect();
            AspectTrend {
                aspect_ratio: ar,
                settings: pts.len(),
                spearman_settings: spearman(&p, &m),
                spearman_equal_p: spearman(&pe, &me),
                distinct_p: pe.len(),
                fit: if intact_mean.is_finite() { fit_exponential(&p, &normalised) } else { None },
            }
        })
        .collect();
    // Ordering at equal settings, over the seed means and over the seeds.
    let settings: Vec<(usize, String)> = {
        let mut s: Vec<(usize, String)> = means.keys().map(|k| k.1.clone()).collect();
        s.sort();
        s.dedup();
        s
    };
    let (mut complete, mut ordered) = (0, 0);
    for s in &settings {
        let m: Option<Vec<f64>> =
            ars.iter().map(|&ar| means.get(&(ar_key(ar), s.clone())).map(|x| x.1)).collect();
        if let Some(m) = m {
            complete += 1;
            if m.windows(2).all(|w| w[0] < w[1]) {
                ordered += 1;
            }
        }
    }
    let (mut pairs, mut weaker) = (0, 0);
    for ((ar, s, seed), v) in &by_seed {
        let Some(k) = ars.iter().position(|a| ar_key(*a) == *ar) else { continue };
        if let Some(next) = ars.get(k + 1) {
            if let Some(w) = by_seed.get(&(ar_key(*next), s.clone(), *seed)) {
                pairs += 1;
                if v < w {
                    weaker += 1;
                }
            }
        }
    }
    let fraction = |a: usize, b: usize| if b == 0 { f64::NAN } else { a as f64 / b as f64 };
    StrengthTrends {
        per_aspect_ratio,
        ordering: AspectOrdering {
            aspect_ratios: ars,
            settings: complete,
            ordered_fraction: fraction(ordered, complete),
            pairs,
            smaller_weaker_fraction: fraction(weaker, pairs),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_average_ties() {
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
    }

    #[test]
    fn spearman_of_monotone_and_reversed_series() {
        let x = [0.1, 0.2, 0.3, 0.4, 0.5];
        assert_eq!(spearman(&x, &[1.0, 4.0, 9.0, 16.0, 100.0]), Some(1.0));
        assert_eq!(spearman(&x, &[5.0, 4.0, 3.0, 2.0, 1.0]), Some(-1.0));
        // Textbook case without ties: rho = 1 - 6 sum d^2 / (n (n^2 - 1)) with d = (0, 2, -1, -1, 0).
        let rho = spearman(&x, &[1.0, 4.0, 2.0, 3.0, 5.0]).unwrap();
        assert!((rho - (1.0 - 6.0 * 6.0 / 120.0)).abs() < 1e-12, "{rho}");
        assert_eq!(spearman(&x, &[1.0; 5]), None);
    }

    #[test]
    fn the_sign_test_matches_the_binomial_by_hand() {
        // 9 of 10: 2 (C(10,9) + C(10,10)) / 1024 = 22 / 1024.
        assert!((sign_test_p(9, 10) - 22.0 / 1024.0).abs() < 1e-12);
        assert!((sign_test_p(1, 10) - 22.0 / 1024.0).abs() < 1e-12, "symmetric");
        assert_eq!(sign_test_p(5, 10), 1.0);
        assert_eq!(sign_test_p(0, 0), 1.0);
        // 158 of 200 is far beyond any usual level; 105 of 200 is not.
        assert!(sign_test_p(158, 200) < 1e-10 && sign_test_p(105, 200) > 0.4);
    }

    #[test]
    fn the_critical_rho_of_twenty_settings_is_the_tabulated_one() {
        // Tables of the t test on a correlation: 0.444 for n = 20 at 5 % two-sided.
        assert!((critical_rho(20) - 0.444).abs() < 2e-3, "{}", critical_rho(20));
        assert_eq!(critical_rho(2), f64::INFINITY);
    }

    #[test]
    fn t_quantiles_match_the_tables() {
        // Standard table values of t(0.975, df).
        for (df, t) in [(10, 2.228_139), (19, 2.093_024), (30, 2.042_272), (12, 2.178_813), (100, 1.983_972)]
        {
            assert!((student_t_975(df) - t).abs() < 1e-4, "df {df}: {} against {t}", student_t_975(df));
        }
    }

    #[test]
    fn the_exponential_fit_recovers_its_decay_and_brackets_it() {
        let p: Vec<f64> = (1..=20).map(|k| 0.005 * k as f64).collect();
        let exact: Vec<f64> = p.iter().map(|x| (-7.0 * x).exp()).collect();
        let f = fit_exponential(&p, &exact).unwrap();
        assert!((f.b - 7.0).abs() < 1e-12 && f.rms_exponential < 1e-12 && f.rms_linear > 1e-3);
        // With alternating scatter of 2 % in ln y the interval still holds the decay.
        let noisy: Vec<f64> = exact
            .iter()
            .enumerate()
            .map(|(k, v)| v * (if k % 2 == 0 { 0.02f64 } else { -0.02 }).exp())
            .collect();
        let f = fit_exponential(&p, &noisy).unwrap();
        assert!(f.b_ci95.0 < 7.0 && 7.0 < f.b_ci95.1 && f.b_ci95.1 - f.b_ci95.0 < 1.0, "{f:?}");
        assert!(fit_exponential(&p, &[0.0; 20]).is_none());
    }
}
