//! The persistent neighbour-pair list: every pair closer than the Verlet skin, sorted by
//! `(i, j)`, with the linear contact's shear force. A rebuild merges the old list into the
//! new one so that contacts keep their shear history.

use serde::{Deserialize, Serialize};

/// A potential ball-ball contact (within the skin) and its shear history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pair {
    /// Lower particle index.
    pub i: u32,
    /// Higher particle index.
    pub j: u32,
    /// Linear shear force on `j` along the current tangent (N per thickness); 0 when apart.
    pub shear: f64,
}

/// Builds the new pair list from sorted `keys`, carrying the shear force of pairs present in
/// the sorted `old` list (a linear merge).
pub fn merge(old: &[Pair], keys: &[(u32, u32)]) -> Vec<Pair> {
    let mut out = Vec::with_capacity(keys.len());
    let mut k = 0;
    for &(i, j) in keys {
        while k < old.len() && (old[k].i, old[k].j) < (i, j) {
            k += 1;
        }
        let shear = if k < old.len() && (old[k].i, old[k].j) == (i, j) { old[k].shear } else { 0.0 };
        out.push(Pair { i, j, shear });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_keeps_history_of_surviving_pairs_only() {
        let old = vec![
            Pair { i: 0, j: 1, shear: 1.0 },
            Pair { i: 0, j: 3, shear: 2.0 },
            Pair { i: 2, j: 3, shear: 3.0 },
        ];
        let new = merge(&old, &[(0, 2), (0, 3), (1, 2), (2, 3)]);
        let shears: Vec<f64> = new.iter().map(|p| p.shear).collect();
        assert_eq!(shears, vec![0.0, 2.0, 0.0, 3.0]);
    }
}
