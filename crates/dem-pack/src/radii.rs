//! Radius distributions of the polydisperse disks, sampled with a seeded PCG generator.
//! Table 2: radii uniform in `[r_min, n r_min]` with `r_min = 4.5 um`, `n = 1.5`.

use rand::Rng;
use serde::{Deserialize, Serialize};

/// How radii are distributed between `r_min` and `r_max`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RadiusDistribution {
    /// Radius uniform in `[r_min, r_max]` (PFC's `ball distribute` default).
    #[default]
    Uniform,
    /// Disk area uniform in `[pi r_min^2, pi r_max^2]` (more large disks).
    UniformArea,
}

impl RadiusDistribution {
    /// Draws one radius.
    pub fn sample(&self, rng: &mut impl Rng, r_min: f64, r_max: f64) -> f64 {
        let u: f64 = rng.random();
        match self {
            RadiusDistribution::Uniform => r_min + u * (r_max - r_min),
            RadiusDistribution::UniformArea => (r_min * r_min + u * (r_max * r_max - r_min * r_min)).sqrt(),
        }
    }

    /// Mean disk area `E[pi R^2]` of the distribution.
    pub fn mean_area(&self, r_min: f64, r_max: f64) -> f64 {
        let pi = std::f64::consts::PI;
        match self {
            // E[R^2] = (b^3 - a^3) / (3 (b - a)); for a = b it is a^2.
            RadiusDistribution::Uniform => {
                if r_max > r_min {
                    pi * (r_max.powi(3) - r_min.powi(3)) / (3.0 * (r_max - r_min))
                } else {
                    pi * r_min * r_min
                }
            }
            RadiusDistribution::UniformArea => pi * 0.5 * (r_min * r_min + r_max * r_max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn sample_means_match_the_formulas() {
        for d in [RadiusDistribution::Uniform, RadiusDistribution::UniformArea] {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
            let n = 200_000;
            let (a, b) = (4.5e-6, 6.75e-6);
            let mean: f64 = (0..n).map(|_| d.sample(&mut rng, a, b).powi(2)).sum::<f64>() / n as f64
                * std::f64::consts::PI;
            // Standard error of the mean area is ~0.1 % here; allow 0.5 %.
            assert!((mean / d.mean_area(a, b) - 1.0).abs() < 5e-3, "{d:?}");
        }
    }
}
