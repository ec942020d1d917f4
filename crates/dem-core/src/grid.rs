//! Uniform cell hash for neighbour search: particles are binned by a counting sort into
//! square cells no smaller than the largest interaction range, and each particle looks at
//! the 3x3 block around its cell. The output is ordered and independent of the thread count.

use crate::par::CHUNK;
use glam::DVec2;
use rayon::prelude::*;

/// Number of cells of edge `cell` covering `extent`, as a float; 1 when both are infinite.
fn cells_along(extent: f64, cell: f64) -> f64 {
    let n = (extent / cell).floor() + 1.0;
    if n.is_nan() {
        1.0
    } else {
        n
    }
}

/// A uniform grid of square cells over the bounding box of a point set.
#[derive(Debug, Clone)]
pub struct CellGrid {
    origin: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `members` for cell `c`.
    start: Vec<u32>,
    members: Vec<u32>,
}

impl CellGrid {
    /// Bins `pos` into cells of edge at least `min_cell`. The cell count is capped near
    /// `4 N` (cells grow instead) so that scattered particles cannot exhaust memory.
    pub fn new(pos: &[DVec2], min_cell: f64) -> CellGrid {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for &p in pos {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        if pos.is_empty() {
            lo = DVec2::ZERO;
            hi = DVec2::ZERO;
        }
        let extent = (hi - lo).max(DVec2::splat(0.0));
        let mut cell = min_cell.max(f64::MIN_POSITIVE);
        let max_cells = (4 * pos.len() + 16) as f64;
        // Counted in f64: coordinates far apart (up to f64::MAX, or an infinite extent) end
        // in one huge cell instead of an overflowing cell count.
        while cells_along(extent.x, cell) * cells_along(extent.y, cell) > max_cells {
            cell *= 2.0;
        }
        let nx = cells_along(extent.x, cell) as usize;
        let ny = cells_along(extent.y, cell) as usize;
        let cell_of = |p: DVec2| -> usize {
            let cx = (((p.x - lo.x) / cell) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) / cell) as usize).min(ny - 1);
            cy * nx + cx
        };
        // Counting sort: `start[c]` counts cell c, then holds the end of its range, and
        // filling backwards moves it to the start (members of a cell stay in index order).
        let mut start = vec![0u32; nx * ny + 1];
        let cells: Vec<u32> = pos.iter().map(|&p| cell_of(p) as u32).collect();
        for &c in &cells {
            start[c as usize] += 1;
        }
        for c in 1..=nx * ny {
            start[c] += start[c - 1];
        }
        let mut members = vec![0u32; pos.len()];
        for (k, &c) in cells.iter().enumerate().rev() {
            start[c as usize] -= 1;
            members[start[c as usize] as usize] = k as u32;
        }
        CellGrid { origin: lo, cell, nx, ny, start, members }
    }

    /// Cell coordinates of a point (clamped to the grid).
    fn coords(&self, p: DVec2) -> (usize, usize) {
        let cx = (((p.x - self.origin.x) / self.cell).max(0.0) as usize).min(self.nx - 1);
        let cy = (((p.y - self.origin.y) / self.cell).max(0.0) as usize).min(self.ny - 1);
        (cx, cy)
    }

    /// Particle indices sorted by cell (row-major), i.e. a locality-preserving order.
    pub fn cell_order(&self) -> &[u32] {
        &self.members
    }

    /// Calls `f(j)` for every particle in the 3x3 block of cells around `p`.
    #[inline]
    pub fn for_each_near(&self, p: DVec2, mut f: impl FnMut(u32)) {
        let (cx, cy) = self.coords(p);
        for y in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            let row = y * self.nx;
            for x in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                let c = row + x;
                for &j in &self.members[self.start[c] as usize..self.start[c + 1] as usize] {
                    f(j);
                }
            }
        }
    }
}

/// All pairs `(i, j)`, `i < j`, whose surface gap `d - R_i - R_j` is below `range`, sorted by
/// `(i, j)`. Parallel over fixed chunks of particles, so the result is the same for any pool.
pub fn neighbour_pairs(pos: &[DVec2], radius: &[f64], range: f64) -> Vec<(u32, u32)> {
    let chunks = pos.len().div_ceil(CHUNK);
    let grid = neighbour_grid(pos, radius, range);
    map_neighbour_chunks(&grid, pos, radius, range, vec![(); chunks], |_, near, ()| near.to_vec()).concat()
}

/// The grid that the chunked neighbour search of the rebuild needs for pairs closer than `range` (cells of
/// `2 max(R) + range`).
pub fn neighbour_grid(pos: &[DVec2], radius: &[f64], range: f64) -> CellGrid {
    let rmax = radius.iter().copied().fold(0.0, f64::max);
    CellGrid::new(pos, 2.0 * rmax + range.max(0.0))
}

/// The pairs of [`neighbour_pairs`] one chunk of particles at a time: `f(particles, near,
/// item)` gets the index range of chunk `c` ([`CHUNK`] particles), the sorted pairs whose
/// lower index lies in it, and `items[c]`; the results are returned in chunk order. Parallel
/// over the chunks, so no list of all pairs is ever held. Panics unless there is one item per
/// chunk (`pos.len().div_ceil(CHUNK)`). `grid` must come from [`neighbour_grid`] with the
/// same arguments.
pub(crate) fn map_neighbour_chunks<I, T, F>(
    grid: &CellGrid,
    pos: &[DVec2],
    radius: &[f64],
    range: f64,
    items: Vec<I>,
    f: F,
) -> Vec<T>
where
    I: Send,
    T: Send,
    F: Fn(std::ops::Range<usize>, &[(u32, u32)], I) -> T + Sync,
{
    assert_eq!(items.len(), pos.len().div_ceil(CHUNK), "one item per chunk of particles");
    items
        .into_par_iter()
        .enumerate()
        .map(|(c, item)| {
            let idx = c * CHUNK..((c + 1) * CHUNK).min(pos.len());
            let mut out = Vec::new();
            let mut mine: Vec<u32> = Vec::new();
            for i in idx.clone() {
                mine.clear();
                let (pi, ri) = (pos[i], radius[i]);
                grid.for_each_near(pi, |j| {
                    let j_us = j as usize;
                    if j_us > i {
                        let cut = ri + radius[j_us] + range;
                        if pi.distance_squared(pos[j_us]) < cut * cut {
                            mine.push(j);
                        }
                    }
                });
                mine.sort_unstable();
                out.extend(mine.iter().map(|&j| (i as u32, j)));
            }
            f(idx, &out, item)
        })
        .collect()
}
