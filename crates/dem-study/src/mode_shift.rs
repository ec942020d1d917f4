//! How far a configuration moves the failure mode from a baseline's, and whether the
//! scatter of a few seeds explains it: the mean mode index (A 0, B 1, C 2) per setting, its
//! mean absolute change over the settings, and a permutation test of that change whose
//! exchangeable units respect the seeds (a seed's runs share one packed specimen).

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// One run's reading: its seed and its mode index (A 0, B 1, C 2), `None` if undetermined.
pub type SeedRun = (u64, Option<u8>);

/// Random relabellings when the exact test would need more (p known to about 0.003 at 0.05).
pub const PERMUTATIONS: usize = 4999;

/// Relabellings up to which the test enumerates every one instead of drawing at random.
pub const EXACT_UP_TO: u64 = 20_000;

/// How the runs of the two configurations relate, which decides what may be exchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Design {
    /// The same seeds on both sides, a seed's run of a setting built from the same specimen
    /// and pore draw on both: each such pair of runs may swap sides.
    Paired,
    /// Disjoint seeds: whole seeds (all their runs together) may move between the sides.
    BySeed,
}

/// The change of the mode between two configurations over their shared settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModeShift {
    /// Mean over the settings of |mean mode index of one - of the other| (0 to 2).
    pub shift: f64,
    /// Settings where both have at least one run with a mode.
    pub settings: usize,
    /// What the test exchanged.
    pub design: Design,
    /// (1 + k) / (1 + N) over N random relabellings, k of them shifting at least as much; or,
    /// when `exact`, the share of all relabellings (the observed one among them) that do.
    pub p_value: f64,
    /// Whether every relabelling was enumerated.
    pub exact: bool,
}

/// The statistic: per setting the runs with a mode of each side, averaged, differenced.
fn statistic(settings: &[(Vec<f64>, Vec<f64>)]) -> Option<(f64, usize)> {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let diffs: Vec<f64> = settings
        .iter()
        .filter(|(a, b)| !a.is_empty() && !b.is_empty())
        .map(|(a, b)| (mean(a) - mean(b)).abs())
        .collect();
    (!diffs.is_empty()).then(|| (diffs.iter().sum::<f64>() / diffs.len() as f64, diffs.len()))
}

/// The runs with a mode of `side` in each setting, for a labelling of seeds: `on_a(seed,
/// setting, side)` says on which side a run counts.
fn split(
    pairs: &[(Vec<SeedRun>, Vec<SeedRun>)],
    on_a: impl Fn(u64, usize, bool) -> bool,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    pairs
        .iter()
        .enumerate()
        .map(|(k, (a, b))| {
            let (mut x, mut y) = (Vec::new(), Vec::new());
            for (&(seed, m), from_a) in a.iter().map(|r| (r, true)).chain(b.iter().map(|r| (r, false))) {
                if let Some(m) = m {
                    if on_a(seed, k, from_a) {
                        x.push(f64::from(m));
                    } else {
                        y.push(f64::from(m));
                    }
                }
            }
            (x, y)
        })
        .collect()
}

fn seeds_of(runs: &[(Vec<SeedRun>, Vec<SeedRun>)], side_a: bool) -> Vec<u64> {
    let mut s: Vec<u64> = runs.iter().flat_map(|(a, b)| if side_a { a } else { b }).map(|r| r.0).collect();
    s.sort_unstable();
    s.dedup();
    s
}

/// The shift of `a` from `b`: one entry per setting, the runs of each side. The design is
/// [`Design::Paired`] if both sides have the same seeds and [`Design::BySeed`] if they
/// share none; `None` for seeds that partly overlap (no exchange is valid) or when no
/// setting has runs with a mode on both sides. Random relabellings come from a fixed seed:
/// the same runs give the same p.
pub fn mode_shift(pairs: &[(Vec<SeedRun>, Vec<SeedRun>)]) -> Option<ModeShift> {
    let (seeds_a, seeds_b) = (seeds_of(pairs, true), seeds_of(pairs, false));
    let design = if seeds_a == seeds_b {
        Design::Paired
    } else if seeds_a.iter().all(|s| seeds_b.binary_search(s).is_err()) {
        Design::BySeed
    } else {
        return None;
    };
    let (observed, settings) = statistic(&split(pairs, |_, _, from_a| from_a))?;
    let at_least = |labelled: &[(Vec<f64>, Vec<f64>)]| {
        // A tolerance for shifts equal up to rounding (means are ratios of small integers).
        statistic(labelled).is_some_and(|(t, _)| t >= observed - 1e-9)
    };
    let mut rng = rand_pcg::Pcg64::seed_from_u64(0x5eed);
    let (hits, total, exact) = match design {
        Design::Paired => {
            // One coin per (seed, setting) pair present on both sides.
            let units: Vec<(u64, usize)> = pairs
                .iter()
                .enumerate()
                .flat_map(|(k, (a, b))| {
                    a.iter().filter(|r| b.iter().any(|q| q.0 == r.0)).map(move |r| (r.0, k))
                })
                .collect();
            let relabel = |swapped: &dyn Fn(usize) -> bool| {
                split(pairs, |seed, k, from_a| {
                    let i = units.iter().position(|&u| u == (seed, k));
                    from_a != i.is_some_and(swapped)
                })
            };
            if units.len() < 64 && 1u64 << units.len() <= EXACT_UP_TO {
                let all = 1u64 << units.len();
                let hits = (0..all).filter(|m| at_least(&relabel(&|i| m >> i & 1 == 1))).count();
                (hits, all as usize, true)
            } else {
                let mut hits = 0;
                for _ in 0..PERMUTATIONS {
                    let coins: Vec<bool> = (0..units.len()).map(|_| rng.random::<bool>()).collect();
                    hits += usize::from(at_least(&relabel(&|i| coins[i])));
                }
                (hits + 1, PERMUTATIONS + 1, false)
            }
        }
        Design::BySeed => {
            let pool: Vec<u64> = seeds_a.iter().chain(&seeds_b).copied().collect();
            let n = seeds_a.len();
            let relabel = |group: &[u64]| split(pairs, |seed, _, _| group.contains(&seed));
            if binomial(pool.len(), n) <= EXACT_UP_TO {
                let groups = subsets(&pool, n);
                let hits = groups.iter().filter(|g| at_least(&relabel(g))).count();
                (hits, groups.len(), true)
            } else {
                let mut hits = 0;
                let mut shuffled = pool.clone();
                for _ in 0..PERMUTATIONS {
                    shuffled.shuffle(&mut rng);
                    hits += usize::from(at_least(&relabel(&shuffled[..n])));
                }
                (hits + 1, PERMUTATIONS + 1, false)
            }
        }
    };
    Some(ModeShift { shift: observed, settings, design, p_value: hits as f64 / total as f64, exact })
}

/// n choose k (saturating; 0 for k > n).
fn binomial(n: usize, k: usize) -> u64 {
    if k > n {
        return 0;
    }
    // Each partial product is itself a binomial coefficient, so the division is exact.
    (0..k.min(n - k)).fold(1u64, |acc, i| acc.saturating_mul((n - i) as u64) / (i as u64 + 1))
}

/// Every subset of `k` of `pool`, in lexicographic order of positions.
fn subsets(pool: &[u64], k: usize) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    let mut idx: Vec<usize> = (0..k).collect();
    loop {
        out.push(idx.iter().map(|&i| pool[i]).collect());
        // Next combination: the rightmost index that can move, then the ones after it.
        let Some(i) = (0..k).rev().find(|&i| idx[i] < pool.len() - k + i) else { return out };
        idx[i] += 1;
        for j in i + 1..k {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs of seeds `seeds` with mode indices `modes` (`None`: undetermined).
    fn runs(seeds: &[u64], modes: &[Option<u8>]) -> Vec<SeedRun> {
        seeds.iter().copied().zip(modes.iter().copied()).collect()
    }

    const S15: [u64; 5] = [1, 2, 3, 4, 5];
    const S610: [u64; 5] = [6, 7, 8, 9, 10];

    #[test]
    fn five_seeds_a_against_five_seeds_c_is_as_rare_as_the_two_whole_groups() {
        let a = runs(&S15, &[Some(0); 5]);
        // Disjoint seeds: C(10, 5) = 252 splits of whole seeds; only the two that keep the
        // groups whole shift by 2.
        let s = mode_shift(&[(a.clone(), runs(&S610, &[Some(2); 5]))]).unwrap();
        assert_eq!((s.shift, s.design, s.exact), (2.0, Design::BySeed, true));
        assert!((s.p_value - 2.0 / 252.0).abs() < 1e-12, "{}", s.p_value);
        // The same seeds, paired: 2^5 swaps; only none and all shift by 2.
        let s = mode_shift(&[(a, runs(&S15, &[Some(2); 5]))]).unwrap();
        assert_eq!((s.shift, s.design, s.exact), (2.0, Design::Paired, true));
        assert!((s.p_value - 2.0 / 32.0).abs() < 1e-12, "{}", s.p_value);
    }

    #[test]
    fn a_seed_moves_with_all_its_runs_in_the_by_seed_test() {
        // Two settings whose differences sit on the same seeds: seeds 1 and 2 read C in both
        // where seeds 6 and 7 read A. Moving a seed moves both its runs, so the settings do
        // not count as independent evidence: the exact p is that of one setting, 2 / C(4, 2).
        let a = runs(&[1, 2], &[Some(2), Some(2)]);
        let b = runs(&[6, 7], &[Some(0), Some(0)]);
        let s = mode_shift(&[(a.clone(), b.clone()), (a, b)]).unwrap();
        assert_eq!((s.shift, s.settings), (2.0, 2));
        assert!((s.p_value - 2.0 / 6.0).abs() < 1e-12, "{}", s.p_value);
    }

    #[test]
    fn equal_runs_do_not_shift_and_undetermined_runs_are_left_out() {
        let a = runs(&S15, &[Some(0), Some(1), Some(1), Some(2), None]);
        let s = mode_shift(&[(a.clone(), a)]).unwrap();
        assert_eq!((s.shift, s.p_value), (0.0, 1.0));
        let none = runs(&S15, &[None; 5]);
        assert_eq!(mode_shift(&[(none.clone(), runs(&S15, &[Some(0); 5]))]), None);
        // Partly shared seeds: no valid exchange.
        assert_eq!(mode_shift(&[(runs(&[1, 2], &[Some(0); 2]), runs(&[2, 3], &[Some(1); 2]))]), None);
    }

    #[test]
    fn one_paired_setting_is_counted_exactly_and_random_relabellings_match_a_full_count() {
        let a = runs(&S15, &[Some(0), Some(0), Some(1), Some(0), Some(2)]);
        let b = runs(&S15, &[Some(1), Some(2), Some(2), Some(1), Some(2)]);
        let one = mode_shift(&[(a.clone(), b.clone())]).unwrap();
        assert!(one.exact);
        // By hand: differences per seed -1, -2, -1, -1, 0 (observed |mean| 1); a relabelling
        // flips the signs of some; |sum| = 5 only with the four nonzero signs equal: 2 of 16
        // patterns, times 2 for the zero difference, 4 of 32.
        assert!((one.p_value - 4.0 / 32.0).abs() < 1e-12, "{}", one.p_value);
        // Three settings: 2^15 = 32768 relabellings, more than EXACT_UP_TO, so the test
        // draws; counted here in full with the signs of the per-seed differences.
        let c = runs(&S15, &[Some(1), Some(0), Some(2), Some(1), Some(1)]);
        let d = runs(&S15, &[Some(1), Some(1), Some(2), Some(2), Some(0)]);
        let sets = [(a.clone(), b.clone()), (c.clone(), d.clone()), (a, d)];
        let drawn = mode_shift(&sets).unwrap();
        assert!(!drawn.exact);
        let diffs: Vec<Vec<f64>> = sets
            .iter()
            .map(|(x, y)| {
                x.iter().zip(y).map(|(p, q)| f64::from(p.1.unwrap()) - f64::from(q.1.unwrap())).collect()
            })
            .collect();
        let stat = |m: u32| {
            diffs
                .iter()
                .enumerate()
                .map(|(k, d)| {
                    let sum: f64 = d
                        .iter()
                        .enumerate()
                        .map(|(i, v)| if m >> (5 * k + i) & 1 == 1 { -v } else { *v })
                        .sum();
                    (sum / 5.0).abs()
                })
                .sum::<f64>()
                / 3.0
        };
        let observed = stat(0);
        assert!((observed - drawn.shift).abs() < 1e-12);
        let exact = (0..1u32 << 15).filter(|&m| stat(m) >= observed - 1e-9).count() as f64 / 32768.0;
        // Monte Carlo s.d. sqrt(p (1 - p) / 4999) is at most 0.0071.
        assert!((drawn.p_value - exact).abs() < 0.025, "{} against {exact}", drawn.p_value);
    }

    #[test]
    fn subsets_and_binomials_count_right() {
        assert_eq!(subsets(&[1, 2, 3, 4], 2).len(), 6);
        assert_eq!(binomial(10, 5), 252);
        assert_eq!(binomial(4, 0), 1);
        assert_eq!(subsets(&[1, 2, 3], 3), vec![vec![1, 2, 3]]);
    }
}
