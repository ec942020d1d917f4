//! Area covered by possibly overlapping pores: exact sums for isolated pores, scanline
//! integration with exact chords for clusters of overlapping ones.

use crate::ellipse::Ellipse;

/// Scanlines per smallest vertical half-extent in a cluster of overlapping pores.
pub const LINES_PER_HALF_HEIGHT: usize = 1000;

/// Cap on the scanlines of one cluster (bounds the cost of a cluster much taller than its
/// smallest pore).
const MAX_LINES: usize = 4_000_000;

/// Pairs of pores that may overlap ([`Ellipse::overlaps`] with zero gap; conservative), as
/// index pairs `(i, j)` with `i < j`.
pub fn overlapping_pairs(pores: &[Ellipse]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for i in 0..pores.len() {
        for j in i + 1..pores.len() {
            if pores[i].overlaps(&pores[j], 0.0) {
                out.push((i, j));
            }
        }
    }
    out
}

/// Area of the union of `pores` (m^2).
///
/// Pores that overlap no other (by the conservative [`Ellipse::overlaps`] test) contribute
/// `pi a b` exactly. Each cluster of mutually overlapping pores is integrated over `y` with
/// the midpoint rule: on each scanline the chord of every ellipse is exact (from the conic
/// equation) and the chords are merged, so the only error is the quadrature of the
/// union's chord length, with [`LINES_PER_HALF_HEIGHT`] lines per smallest vertical
/// half-extent of the cluster. Its relative error is below `1e-5` (tests: a single ellipse
/// against `pi a b`, two circles against the exact lens formula); it grows only if a cluster
/// spans more than `4e6` lines, when the spacing is widened.
pub fn union_area(pores: &[Ellipse]) -> f64 {
    // Union-find of overlapping pores.
    let mut parent: Vec<usize> = (0..pores.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, j) in overlapping_pairs(pores) {
        let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
        if ri != rj {
            parent[ri.max(rj)] = ri.min(rj);
        }
    }
    let mut clusters: Vec<Vec<Ellipse>> = vec![Vec::new(); pores.len()];
    for (k, e) in pores.iter().enumerate() {
        let r = root(&mut parent, k);
        clusters[r].push(*e);
    }
    clusters
        .iter()
        .map(|c| match c.len() {
            0 => 0.0,
            1 => c[0].area(),
            _ => scanline_area(c, LINES_PER_HALF_HEIGHT),
        })
        .sum()
}

/// Exact chord `[x_lo, x_hi]` of `e` on the horizontal line at `y`, if the line cuts it.
///
/// With `M = R diag(1/a^2, 1/b^2) R^T` the ellipse is `M11 dx^2 + 2 M12 dx dy + M22 dy^2 <= 1`;
/// the chord is centred at `dx = -M12 dy / M11` with half-length
/// `sqrt(M11 - dy^2 / (a b)^2) / M11`.
fn chord(e: &Ellipse, y: f64) -> Option<(f64, f64)> {
    let (s, c) = e.theta().sin_cos();
    let (ia2, ib2) = (1.0 / (e.a() * e.a()), 1.0 / (e.b() * e.b()));
    let m11 = c * c * ia2 + s * s * ib2;
    let m12 = c * s * (ia2 - ib2);
    let dy = y - e.centre().y;
    let disc = m11 - dy * dy * ia2 * ib2;
    if disc <= 0.0 {
        return None;
    }
    let mid = e.centre().x - m12 * dy / m11;
    let half = disc.sqrt() / m11;
    Some((mid - half, mid + half))
}

/// Midpoint-rule area of the union of `pores` with `lines_per_half_height` scanlines per
/// smallest vertical half-extent (at most `MAX_LINES` in all).
pub(crate) fn scanline_area(pores: &[Ellipse], lines_per_half_height: usize) -> f64 {
    if pores.is_empty() {
        return 0.0;
    }
    let (mut lo, mut hi, mut hmin) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
    for e in pores {
        let (a, b) = e.bounding_box();
        lo = lo.min(a.y);
        hi = hi.max(b.y);
        hmin = hmin.min(e.half_extents().y);
    }
    let height = hi - lo;
    let wanted = (height / hmin * lines_per_half_height.max(1) as f64).ceil();
    let lines = if wanted.is_finite() { (wanted as usize).clamp(1, MAX_LINES) } else { MAX_LINES };
    let h = height / lines as f64;
    let mut chords: Vec<(f64, f64)> = Vec::with_capacity(pores.len());
    let mut total = 0.0;
    for k in 0..lines {
        let y = lo + (k as f64 + 0.5) * h;
        chords.clear();
        chords.extend(pores.iter().filter_map(|e| chord(e, y)));
        chords.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut length = 0.0;
        let mut current: Option<(f64, f64)> = None;
        for &(x0, x1) in &chords {
            current = match current {
                Some((c0, c1)) if x0 <= c1 => Some((c0, c1.max(x1))),
                Some((c0, c1)) => {
                    length += c1 - c0;
                    Some((x0, x1))
                }
                None => Some((x0, x1)),
            };
        }
        if let Some((c0, c1)) = current {
            length += c1 - c0;
        }
        total += length;
    }
    total * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;
    use std::f64::consts::PI;

    /// Area of the union of two circles of radius `r` whose centres are `d` apart.
    fn two_circles(r: f64, d: f64) -> f64 {
        let lens = 2.0 * r * r * (d / (2.0 * r)).acos() - 0.5 * d * (4.0 * r * r - d * d).sqrt();
        2.0 * PI * r * r - lens
    }

    #[test]
    fn single_ellipse_by_scanlines() {
        for theta in [0.0, 0.3, 1.2, PI / 2.0] {
            let e = Ellipse::new(DVec2::new(1.0, -2.0), 3.0, 0.6, theta).unwrap();
            let s = scanline_area(&[e], LINES_PER_HALF_HEIGHT);
            let rel = (s / e.area() - 1.0).abs();
            assert!(rel < 1e-5, "theta {theta}: relative error {rel:e}");
        }
        let e = Ellipse::new(DVec2::ZERO, 2.0, 1.0, 0.5).unwrap();
        assert_eq!(union_area(&[e]), e.area());
    }

    #[test]
    fn two_circles_match_the_lens_formula() {
        for d in [0.1, 0.7, 1.3, 1.99] {
            let c1 = Ellipse::circle(DVec2::ZERO, 1.0).unwrap();
            let c2 = Ellipse::circle(DVec2::new(d * 0.6, d * 0.8), 1.0).unwrap();
            let u = union_area(&[c1, c2]);
            let exact = two_circles(1.0, d);
            assert!((u / exact - 1.0).abs() < 1e-5, "d = {d}: {u} vs {exact}");
        }
    }

    #[test]
    fn disjoint_pores_sum_exactly_and_nesting_counts_once() {
        let pores = [
            Ellipse::new(DVec2::ZERO, 2.0, 1.0, 0.0).unwrap(),
            Ellipse::new(DVec2::new(10.0, 0.0), 2.0, 1.0, 1.0).unwrap(),
        ];
        assert_eq!(union_area(&pores), pores[0].area() + pores[1].area());
        assert!(overlapping_pairs(&pores).is_empty());
        let nested = [pores[0], Ellipse::new(DVec2::new(0.5, 0.0), 0.5, 0.3, 0.7).unwrap()];
        assert_eq!(overlapping_pairs(&nested), vec![(0, 1)]);
        assert!((union_area(&nested) / pores[0].area() - 1.0).abs() < 1e-5);
        // Identical pores count once.
        assert!((union_area(&[pores[1], pores[1]]) / pores[1].area() - 1.0).abs() < 1e-5);
        assert_eq!(union_area(&[]), 0.0);
    }

    #[test]
    fn chain_of_three_matches_a_fine_grid() {
        let pores = [
            Ellipse::new(DVec2::ZERO, 2.0, 0.5, 0.2).unwrap(),
            Ellipse::new(DVec2::new(1.5, 0.5), 1.0, 0.8, -0.4).unwrap(),
            Ellipse::new(DVec2::new(2.6, 0.9), 1.2, 0.3, 1.3).unwrap(),
        ];
        let u = union_area(&pores);
        // Independent estimate: cell-centre grid of 1e-3 spacing (error ~1e-4 relative).
        let (h, mut count) = (1e-3, 0u64);
        for i in 0..6000 {
            for j in 0..4000 {
                let p = DVec2::new(-2.5 + (i as f64 + 0.5) * h, -1.5 + (j as f64 + 0.5) * h);
                if pores.iter().any(|e| e.contains(p)) {
                    count += 1;
                }
            }
        }
        let grid = count as f64 * h * h;
        assert!((u / grid - 1.0).abs() < 5e-4, "{u} vs grid {grid}");
        assert!(u < pores.iter().map(Ellipse::area).sum::<f64>());
    }
}
