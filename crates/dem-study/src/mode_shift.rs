//! How far a configuration moves the failure mode from a baseline's, and whether the
//! scatter of a few seeds explains it: the mean mode index (A 0, B 1, C 2) per setting, its
//! mean absolute change over the settings, and a permutation test of that change that
//! shuffles the two configurations' runs setting by setting.

use rand::seq::SliceRandom;
use rand::SeedableRng;
use serde::Serialize;

/// Runs per letter A, B, C and undetermined, as the sensitivity study counts them.
pub type Counts = [usize; 4];

/// Permutations of the test: p is known to about 0.003 at p = 0.05.
pub const PERMUTATIONS: usize = 4999;

/// The change of the mode between two configurations over their shared settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeShift {
    /// Mean over the settings of |mean mode index of one - of the other| (0 to 2).
    pub shift: f64,
    /// Settings where both have at least one run with a mode.
    pub settings: usize,
    /// Share of the permutations (runs shuffled between the two within each setting) whose
    /// shift is at least as large, counting the observed one: (1 + k) / (1 + N).
    pub p_value: f64,
}

/// The mode indices of the runs of `c` with a mode: A 0, B 1, C 2.
fn indices(c: &Counts) -> Vec<f64> {
    (0..3).flat_map(|k| std::iter::repeat_n(k as f64, c[k])).collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The shift over pooled settings, each split at `n` into the first and the second group.
fn statistic(pools: &[(Vec<f64>, usize)]) -> f64 {
    pools.iter().map(|(v, n)| (mean(&v[..*n]) - mean(&v[*n..])).abs()).sum::<f64>() / pools.len() as f64
}

/// The shift of `a` from `b`, setting by setting (pairs of counts of the same setting), and
/// its permutation p-value (`PERMUTATIONS` shuffles from a fixed seed: the same counts give
/// the same p). `None` when no setting has runs with a mode in both.
pub fn mode_shift(pairs: &[(Counts, Counts)]) -> Option<ModeShift> {
    let mut pools: Vec<(Vec<f64>, usize)> = pairs
        .iter()
        .map(|(a, b)| (indices(a), indices(b)))
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .map(|(a, b)| {
            let n = a.len();
            (a.into_iter().chain(b).collect(), n)
        })
        .collect();
    if pools.is_empty() {
        return None;
    }
    let observed = statistic(&pools);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed);
    let mut at_least = 0;
    for _ in 0..PERMUTATIONS {
        for (v, _) in pools.iter_mut() {
            v.shuffle(&mut rng);
        }
        // A tolerance for shifts equal up to rounding (the means are ratios of small integers).
        at_least += usize::from(statistic(&pools) >= observed - 1e-9);
    }
    Some(ModeShift {
        shift: observed,
        settings: pools.len(),
        p_value: (1 + at_least) as f64 / (1 + PERMUTATIONS) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact p-value by every split of each setting's pooled runs (a product of
    /// binomials: small cases only).
    fn exact_p(pairs: &[(Counts, Counts)]) -> f64 {
        let pools: Vec<(Vec<f64>, usize)> = pairs
            .iter()
            .map(|(a, b)| {
                let (a, b) = (indices(a), indices(b));
                let n = a.len();
                (a.into_iter().chain(b).collect(), n)
            })
            .collect();
        let observed = statistic(&pools);
        // All subsets of size n of each pool, as bit masks.
        let splits: Vec<Vec<(Vec<f64>, usize)>> = pools
            .iter()
            .map(|(v, n)| {
                (0u32..1 << v.len())
                    .filter(|m| m.count_ones() as usize == *n)
                    .map(|m| {
                        let first = (0..v.len()).filter(|i| m >> i & 1 == 1).map(|i| v[i]);
                        let second = (0..v.len()).filter(|i| m >> i & 1 == 0).map(|i| v[i]);
                        (first.chain(second).collect(), *n)
                    })
                    .collect()
            })
            .collect();
        let (mut hits, mut all) = (0usize, 0usize);
        let mut idx = vec![0usize; splits.len()];
        loop {
            let pick: Vec<(Vec<f64>, usize)> = idx.iter().zip(&splits).map(|(&i, s)| s[i].clone()).collect();
            hits += usize::from(statistic(&pick) >= observed - 1e-9);
            all += 1;
            // Next combination, odometer style.
            let mut k = 0;
            while k < idx.len() {
                idx[k] += 1;
                if idx[k] < splits[k].len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
            if k == idx.len() {
                break;
            }
        }
        hits as f64 / all as f64
    }

    #[test]
    fn equal_counts_do_not_shift_and_a_full_swap_is_rare_under_shuffling() {
        let same = mode_shift(&[([2, 2, 1, 0], [2, 2, 1, 0]), ([5, 0, 0, 0], [5, 0, 0, 0])]).unwrap();
        assert_eq!((same.shift, same.settings, same.p_value), (0.0, 2, 1.0));
        // Five A against five C: shift 2; only the two splits that keep the groups whole (of
        // C(10, 5) = 252) are as extreme.
        let swap = mode_shift(&[([5, 0, 0, 0], [0, 0, 5, 0])]).unwrap();
        assert_eq!(swap.shift, 2.0);
        assert!((swap.p_value - 2.0 / 252.0).abs() < 0.004, "{}", swap.p_value);
    }

    #[test]
    fn the_permutation_p_value_matches_the_exact_one_over_every_split() {
        for pairs in [
            vec![([3, 1, 1, 0], [1, 2, 2, 0]), ([4, 1, 0, 0], [0, 3, 2, 0])],
            vec![([2, 2, 1, 0], [2, 1, 2, 0]), ([1, 3, 1, 0], [3, 1, 1, 0])],
            // Undetermined runs are left out: 4 runs with a mode against 5.
            vec![([3, 0, 1, 1], [0, 2, 3, 0])],
        ] {
            let mc = mode_shift(&pairs).unwrap();
            let exact = exact_p(&pairs);
            // Monte Carlo s.d. sqrt(p (1 - p) / 4999) is at most 0.0071.
            assert!((mc.p_value - exact).abs() < 0.025, "{pairs:?}: {} against {exact}", mc.p_value);
        }
    }

    #[test]
    fn settings_without_runs_with_a_mode_on_either_side_are_left_out() {
        assert_eq!(mode_shift(&[([0, 0, 0, 5], [5, 0, 0, 0])]), None);
        let s = mode_shift(&[([0, 0, 0, 5], [5, 0, 0, 0]), ([0, 5, 0, 0], [5, 0, 0, 0])]).unwrap();
        assert_eq!((s.settings, s.shift), (1, 1.0));
    }
}
