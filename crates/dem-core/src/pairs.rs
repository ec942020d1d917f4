//! The persistent interaction list: every pair closer than the Verlet skin plus every
//! intact bond, sorted by `(i, j)`, with the linear contact's shear force and the index of
//! the pair's bond. A rebuild merges the old list into the new one so that contacts keep
//! their shear history.

use serde::{Deserialize, Serialize};

/// Marker of a pair without an intact bond.
pub const NO_BOND: u32 = u32::MAX;

/// A potential ball-ball contact (within the skin, or bonded) and its shear history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    /// Lower particle index.
    pub i: u32,
    /// Higher particle index.
    pub j: u32,
    /// Linear shear force on `j` along the current tangent (N per thickness); 0 when apart.
    pub shear: f64,
    /// Index of the pair's intact bond in the world's bond list, or [`NO_BOND`].
    pub bond: u32,
}

/// Union of two sorted, duplicate-free key lists, sorted and duplicate-free.
pub fn union(a: &[(u32, u32)], b: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut x, mut y) = (0, 0);
    while x < a.len() || y < b.len() {
        if y == b.len() || (x < a.len() && a[x] < b[y]) {
            out.push(a[x]);
            x += 1;
        } else if x == a.len() || b[y] < a[x] {
            out.push(b[y]);
            y += 1;
        } else {
            out.push(a[x]);
            x += 1;
            y += 1;
        }
    }
    out
}

/// Builds the new pair list from sorted `keys`, carrying the shear force of pairs present in
/// the sorted `old` list, and linking each pair to its intact bond in the sorted `bonds`
/// list `(i, j, intact)` (linear merges).
pub fn merge(old: &[Pair], keys: &[(u32, u32)], bonds: &[(u32, u32, bool)]) -> Vec<Pair> {
    let mut out = Vec::with_capacity(keys.len());
    let (mut k, mut b) = (0, 0);
    for &(i, j) in keys {
        while k < old.len() && (old[k].i, old[k].j) < (i, j) {
            k += 1;
        }
        while b < bonds.len() && (bonds[b].0, bonds[b].1) < (i, j) {
            b += 1;
        }
        let shear = if k < old.len() && (old[k].i, old[k].j) == (i, j) { old[k].shear } else { 0.0 };
        let bond = if b < bonds.len() && (bonds[b].0, bonds[b].1) == (i, j) && bonds[b].2 {
            b as u32
        } else {
            NO_BOND
        };
        out.push(Pair { i, j, shear, bond });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_keeps_history_of_surviving_pairs_only() {
        let p = |i, j, shear| Pair { i, j, shear, bond: NO_BOND };
        let old = vec![p(0, 1, 1.0), p(0, 3, 2.0), p(2, 3, 3.0)];
        let bonds = [(0, 3, true), (1, 2, false), (2, 3, true)];
        let new = merge(&old, &[(0, 2), (0, 3), (1, 2), (2, 3)], &bonds);
        let shears: Vec<f64> = new.iter().map(|p| p.shear).collect();
        assert_eq!(shears, vec![0.0, 2.0, 0.0, 3.0]);
        let links: Vec<u32> = new.iter().map(|p| p.bond).collect();
        assert_eq!(links, vec![NO_BOND, 0, NO_BOND, 2]);
    }

    #[test]
    fn union_is_sorted_and_unique() {
        assert_eq!(union(&[(0, 1), (0, 4), (2, 3)], &[(0, 4), (1, 2)]), vec![(0, 1), (0, 4), (1, 2), (2, 3)]);
    }
}
