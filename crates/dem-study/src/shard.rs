//! Cost-balanced sharding of a study's jobs: greedy longest-processing-time assignment, so
//! `--shard i/n` and Slurm array task `i` get shares of similar expected cost. Deterministic:
//! the same job list (ids and costs) and `n` always map the same way.

/// The shard of each job (in input order) for `n` shards. Jobs are taken by decreasing cost
/// (ties by id, then by position) and each goes to the shard with the least cost so far
/// (ties to the lowest index). Non-finite or negative costs count as 0.
pub fn assign(jobs: &[(&str, f64)], n: usize) -> Vec<usize> {
    let n = n.max(1);
    let cost = |k: usize| if jobs[k].1.is_finite() && jobs[k].1 > 0.0 { jobs[k].1 } else { 0.0 };
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| cost(b).total_cmp(&cost(a)).then(jobs[a].0.cmp(jobs[b].0)).then(a.cmp(&b)));
    let mut load = vec![0.0f64; n];
    let mut count = vec![0usize; n];
    let mut shard = vec![0usize; jobs.len()];
    for k in order {
        // Least load; among equal loads the fewest jobs, then the lowest index.
        let best = (0..n)
            .min_by(|&a, &b| load[a].total_cmp(&load[b]).then(count[a].cmp(&count[b])).then(a.cmp(&b)))
            .unwrap_or(0);
        shard[k] = best;
        load[best] += cost(k);
        count[best] += 1;
    }
    shard
}

/// Total expected cost of each of the `n` shards under [`assign`].
pub fn loads(jobs: &[(&str, f64)], n: usize) -> Vec<f64> {
    let mut load = vec![0.0; n.max(1)];
    for (k, s) in assign(jobs, n).into_iter().enumerate() {
        load[s] += if jobs[k].1.is_finite() && jobs[k].1 > 0.0 { jobs[k].1 } else { 0.0 };
    }
    load
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(n: usize) -> Vec<String> {
        (0..n).map(|k| format!("job{k:02}")).collect()
    }

    #[test]
    fn every_job_lands_in_exactly_one_valid_shard() {
        let names = ids(23);
        let jobs: Vec<(&str, f64)> =
            names.iter().enumerate().map(|(k, s)| (s.as_str(), 1.0 + (k * 7 % 5) as f64)).collect();
        for n in 1..=30 {
            let a = assign(&jobs, n);
            assert_eq!(a.len(), jobs.len());
            assert!(a.iter().all(|&s| s < n), "n = {n}: {a:?}");
            let mut per_shard = vec![0; n];
            for &s in &a {
                per_shard[s] += 1;
            }
            assert_eq!(per_shard.iter().sum::<usize>(), jobs.len());
            if n <= jobs.len() {
                assert!(per_shard.iter().all(|&c| c > 0), "n = {n}: an empty shard in {per_shard:?}");
            }
        }
    }

    #[test]
    fn deterministic_and_independent_of_input_order() {
        let names = ids(17);
        let jobs: Vec<(&str, f64)> =
            names.iter().enumerate().map(|(k, s)| (s.as_str(), ((k * 13) % 7) as f64)).collect();
        let a = assign(&jobs, 4);
        assert_eq!(a, assign(&jobs, 4));
        let mut reversed = jobs.clone();
        reversed.reverse();
        let mut b = assign(&reversed, 4);
        b.reverse();
        assert_eq!(a, b, "the assignment depends on ids and costs, not on the order given");
    }

    #[test]
    fn balances_cost_better_than_round_robin() {
        // One expensive job per four cheap ones: round robin (k % 2) puts all the expensive
        // ones on shard 0.
        let names = ids(12);
        let jobs: Vec<(&str, f64)> = names
            .iter()
            .enumerate()
            .map(|(k, s)| (s.as_str(), if k % 2 == 0 { 10.0 } else { 1.0 }))
            .collect();
        let l = loads(&jobs, 2);
        assert_eq!(l, vec![33.0, 33.0]);
        let lpt = l.iter().cloned().fold(0.0, f64::max);
        let rr = jobs.iter().enumerate().filter(|(k, _)| k % 2 == 0).map(|(_, j)| j.1).sum::<f64>();
        assert!(lpt < rr, "LPT max load {lpt} should beat round robin {rr}");
    }

    #[test]
    fn equal_costs_split_evenly_and_bad_costs_count_as_zero() {
        let names = ids(10);
        let jobs: Vec<(&str, f64)> = names.iter().map(|s| (s.as_str(), 2.0)).collect();
        let a = assign(&jobs, 3);
        let mut c = [0; 3];
        a.iter().for_each(|&s| c[s] += 1);
        assert_eq!(c, [4, 3, 3]);
        let odd = [("a", f64::NAN), ("b", -1.0), ("c", 5.0)];
        assert_eq!(loads(&odd, 2).iter().sum::<f64>(), 5.0);
    }
}
