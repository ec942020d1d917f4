//! Random sequential placement of non-overlapping disks in a rectangle (largest first),
//! the starting point of radius expansion. A uniform grid keeps each trial O(1).

use crate::error::{PackError, Result};
use dem_core::{DVec2, Rect};
use rand::Rng;

/// Places disks of the given radii at random, non-overlapping, fully inside `rect`.
/// Tries each disk at most `max_tries` times; returns the centres in the input order.
pub fn random_sequential(
    radii: &[f64],
    rect: &Rect,
    rng: &mut impl Rng,
    max_tries: u32,
) -> Result<Vec<DVec2>> {
    let rmax = radii.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * rmax;
    let nx = ((rect.width() / cell).ceil() as usize).max(1);
    let ny = ((rect.height() / cell).ceil() as usize).max(1);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
    let mut order: Vec<usize> = (0..radii.len()).collect();
    order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]).then(a.cmp(&b)));
    let mut pos = vec![DVec2::ZERO; radii.len()];
    let cell_of = |p: DVec2| {
        let cx = (((p.x - rect.min.x) / cell) as usize).min(nx - 1);
        let cy = (((p.y - rect.min.y) / cell) as usize).min(ny - 1);
        (cx, cy)
    };
    for (placed, &k) in order.iter().enumerate() {
        let r = radii[k];
        let (lo, hi) = (rect.min + DVec2::splat(r), rect.max - DVec2::splat(r));
        if lo.x > hi.x || lo.y > hi.y {
            return Err(PackError::Placement {
                placed,
                total: radii.len(),
                reason: format!("a disk of radius {r:e} m does not fit in the rectangle"),
            });
        }
        let mut done = false;
        for _ in 0..max_tries {
            let p = DVec2::new(rng.random_range(lo.x..=hi.x), rng.random_range(lo.y..=hi.y));
            let (cx, cy) = cell_of(p);
            let mut free = true;
            'scan: for y in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                for x in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                    for &o in &grid[y * nx + x] {
                        let o = o as usize;
                        let d = r + radii[o];
                        if p.distance_squared(pos[o]) < d * d {
                            free = false;
                            break 'scan;
                        }
                    }
                }
            }
            if free {
                pos[k] = p;
                grid[cy * nx + cx].push(k as u32);
                done = true;
                break;
            }
        }
        if !done {
            return Err(PackError::Placement {
                placed,
                total: radii.len(),
                reason: format!("no free spot found in {max_tries} tries; lower the initial area fraction"),
            });
        }
    }
    Ok(pos)
}
