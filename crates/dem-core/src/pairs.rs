//! The persistent interaction list: every pair closer than the Verlet skin plus every
//! intact bond, sorted by `(i, j)`, with the linear contact's shear force and the index of
//! the pair's bond. A rebuild merges the old list into the new one so that contacts keep
//! their shear history.

use crate::bond_record::Bond;
use serde::{Deserialize, Serialize};

/// Marker of a pair without an intact bond (inside the packed [`Pair`]).
pub(crate) const NO_BOND: u32 = u32::MAX;

/// A potential ball-ball contact (within the skin, or bonded) and its shear history.
///
/// Packed to 4-byte alignment: 20 bytes instead of 24, for a list that holds about three
/// pairs per particle and is streamed through at every step (`docs/performance.md`). The
/// fields are read through accessors, which return copies, so nothing borrows a possibly
/// unaligned field:
///
/// ```
/// use dem_core::Pair;
///
/// let pair = Pair::new(0, 1, 2.5e-3, None);
/// assert_eq!((pair.i(), pair.j(), pair.shear(), pair.bond()), (0, 1, 2.5e-3, None));
/// assert_eq!(std::mem::size_of::<Pair>(), 20);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[repr(C, packed(4))]
pub struct Pair {
    /// Lower particle index.
    pub(crate) i: u32,
    /// Higher particle index.
    pub(crate) j: u32,
    /// Linear shear force on `j` along the current tangent (N); 0 when apart.
    pub(crate) shear: f64,
    /// Index of the pair's intact bond in the world's bond list, or [`NO_BOND`].
    pub(crate) bond: u32,
}

impl Pair {
    /// The pair of particles `i < j` with contact shear force `shear` (N) and intact bond
    /// `bond` (an index into the world's bond list), if any.
    pub const fn new(i: u32, j: u32, shear: f64, bond: Option<u32>) -> Pair {
        Pair {
            i,
            j,
            shear,
            bond: match bond {
                Some(b) => b,
                None => NO_BOND,
            },
        }
    }

    /// Lower particle index.
    pub const fn i(&self) -> u32 {
        self.i
    }

    /// Higher particle index.
    pub const fn j(&self) -> u32 {
        self.j
    }

    /// Linear shear force on `j` along the current tangent (N); 0 when apart.
    pub const fn shear(&self) -> f64 {
        self.shear
    }

    /// Index of the pair's intact bond in the world's bond list, if it has one.
    pub const fn bond(&self) -> Option<u32> {
        if self.bond == NO_BOND {
            None
        } else {
            Some(self.bond)
        }
    }
}

/// Union of two sorted, duplicate-free key lists, sorted and duplicate-free (the reference
/// the chunked rebuild is tested against).
#[cfg(test)]
pub(crate) fn union(a: &[(u32, u32)], b: &[(u32, u32)]) -> Vec<(u32, u32)> {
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
#[cfg(test)]
pub(crate) fn merge(old: &[Pair], keys: &[(u32, u32)], bonds: &[(u32, u32, bool)]) -> Vec<Pair> {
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

/// One chunk of a rebuild, in a single linear merge: appends to `out` the union of the sorted
/// `near` keys and the intact `bonds` (a sorted slice of the world's bond list starting at
/// index `bond_base`), each linked to its intact bond and carrying the shear force of the same
/// pair in the sorted `old` list; `emit` gets the pairs in order. Equal to [`merge`] of
/// [`union`] over the same pairs.
pub(crate) fn merge_chunk(
    mut emit: impl FnMut(Pair),
    old: &[Pair],
    near: &[(u32, u32)],
    bonds: &[Bond],
    bond_base: u32,
) {
    let (mut a, mut b, mut k) = (0, 0, 0);
    loop {
        while b < bonds.len() && bonds[b].broken {
            b += 1;
        }
        let ka = near.get(a).copied();
        let kb = bonds.get(b).map(|x| (x.i, x.j));
        let key = match (ka, kb) {
            (None, None) => break,
            (Some(x), None) => x,
            (None, Some(y)) => y,
            (Some(x), Some(y)) => x.min(y),
        };
        if ka == Some(key) {
            a += 1;
        }
        let bond = if kb == Some(key) {
            b += 1;
            bond_base + (b - 1) as u32
        } else {
            NO_BOND
        };
        while k < old.len() && (old[k].i, old[k].j) < key {
            k += 1;
        }
        let shear = if k < old.len() && (old[k].i, old[k].j) == key { old[k].shear } else { 0.0 };
        emit(Pair { i: key.0, j: key.1, shear, bond });
    }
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
    fn merge_chunk_equals_union_then_merge() {
        let p = |i, j, shear| Pair { i, j, shear, bond: NO_BOND };
        let old = vec![p(0, 1, 1.0), p(0, 3, 2.0), p(2, 3, 3.0), p(3, 4, 4.0)];
        let mut bonds = vec![Bond::new(0, 3), Bond::new(1, 2), Bond::new(2, 3), Bond::new(2, 5)];
        bonds[1].broken = true;
        let near = [(0, 2), (0, 3), (1, 2), (3, 4)];
        let bonded: Vec<(u32, u32)> = bonds.iter().filter(|b| !b.broken).map(|b| (b.i, b.j)).collect();
        let links: Vec<(u32, u32, bool)> = bonds.iter().map(|b| (b.i, b.j, !b.broken)).collect();
        let expected = merge(&old, &union(&near, &bonded), &links);
        let mut whole = Vec::new();
        merge_chunk(|p| whole.push(p), &old, &near, &bonds, 0);
        assert_eq!(whole, expected);
        // Split at particle 2: the second chunk sees bonds from index 1 on.
        let mut split = Vec::new();
        merge_chunk(|p| split.push(p), &old[..2], &near[..3], &bonds[..1], 0);
        merge_chunk(|p| split.push(p), &old[2..], &near[3..], &bonds[1..], 1);
        assert_eq!(split, expected);
        assert_eq!(
            expected.iter().map(|c| c.bond).collect::<Vec<_>>(),
            vec![NO_BOND, 0, NO_BOND, 2, 3, NO_BOND]
        );
    }

    #[test]
    fn union_is_sorted_and_unique() {
        assert_eq!(union(&[(0, 1), (0, 4), (2, 3)], &[(0, 4), (1, 2)]), vec![(0, 1), (0, 4), (1, 2), (2, 3)]);
    }
}
