//! Statistics over seeds shared by the study summaries.

/// Mean and sample standard deviation (n - 1; 0 for a single value) of `v`.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd =
        if v.len() > 1 { (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, sd)
}

/// The `q` quantile (0 to 1) of `v` by linear interpolation between the sorted values (the
/// "type 7" definition of R and numpy); NaN for an empty slice.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let h = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    s[lo] + (h - lo as f64) * (s[hi] - s[lo])
}

#[cfg(test)]
mod tests {
    #[test]
    fn quantiles_match_numpy() {
        // numpy.quantile([3, 1, 4, 1, 5], [0, 0.1, 0.5, 0.9, 1]) = 1, 1, 3, 4.6, 5.
        let v = [3.0, 1.0, 4.0, 1.0, 5.0];
        let q: Vec<f64> = [0.0, 0.1, 0.5, 0.9, 1.0].iter().map(|&q| super::quantile(&v, q)).collect();
        for (a, b) in q.iter().zip([1.0, 1.0, 3.0, 4.6, 5.0]) {
            assert!((a - b).abs() < 1e-12, "{q:?}");
        }
        assert!(super::quantile(&[], 0.5).is_nan());
    }
}
