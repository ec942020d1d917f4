//! Least-squares slope of sampled curves over a window, used for Young's modulus and
//! Poisson's ratio.

/// Ordinary least-squares slope of `y` on `x`; `None` for fewer than 3 points or no spread.
pub fn slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for k in 0..n {
        sxy += (x[k] - mx) * (y[k] - my);
        sxx += (x[k] - mx) * (x[k] - mx);
    }
    if sxx > 0.0 {
        Some(sxy / sxx)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_line_is_exact_and_degenerate_input_is_none() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v| 4.0 * v - 1.0).collect();
        assert!((slope(&x, &y).unwrap() - 4.0).abs() < 1e-12);
        assert_eq!(slope(&x[..2], &y[..2]), None);
        assert_eq!(slope(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
    }
}
