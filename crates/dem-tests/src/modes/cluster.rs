//! Clustering of microcracks into connected groups: midpoints within a link distance are
//! joined (cell grid of `dem_core`, so O(n) for bounded density), and optionally every
//! microcrack touching one pore is joined with the others touching it.

use super::Microcrack;
use dem_core::grid::CellGrid;
use dem_core::DVec2;
use dem_defects::Ellipse;

/// Connected groups of microcracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Clusters {
    /// Indices into the crack list per group, ascending; groups ordered by their first index.
    pub members: Vec<Vec<usize>>,
    /// Indices of the pores each group touches, ascending.
    pub pores: Vec<Vec<usize>>,
}

/// Union-find with path halving; the root of a set is its smallest element, so labels do not
/// depend on the order of unions.
struct Sets(Vec<usize>);

impl Sets {
    fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        self.0[hi] = lo;
    }
}

/// True if `p` lies within the ellipse `e` grown by `margin` on both semi-axes, i.e.
/// `(x' / (a + margin))^2 + (y' / (b + margin))^2 <= 1` in the frame of eq 12: an
/// approximation of the band within `margin` of the pore, exact for circles and at the four
/// vertices, slightly narrower elsewhere (for a slit it is the ellipse inscribed in the stadium).
pub fn near_pore(e: &Ellipse, p: DVec2, margin: f64) -> bool {
    let l = e.to_local(p);
    (l.x / (e.a() + margin)).powi(2) + (l.y / (e.b() + margin)).powi(2) <= 1.0
}

/// Groups `cracks` whose midpoints are at most `link` apart (transitively); with `pores`
/// non-empty, all microcracks within `link` of one pore (inside the pore's ellipse grown by
/// `link` on both semi-axes) join one group.
pub fn cluster(cracks: &[Microcrack], link: f64, pores: &[Ellipse]) -> Clusters {
    let n = cracks.len();
    let pos: Vec<DVec2> = cracks.iter().map(|c| c.midpoint).collect();
    let mut sets = Sets((0..n).collect());
    let grid = CellGrid::new(&pos, link);
    let link2 = link * link;
    for i in 0..n {
        grid.for_each_near(pos[i], |j| {
            let j = j as usize;
            if j > i && pos[i].distance_squared(pos[j]) <= link2 {
                sets.union(i, j);
            }
        });
    }
    // Microcracks touching each pore, found through the pore's bounding box.
    let mut touching: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, e) in pores.iter().enumerate() {
        let (lo, hi) = e.bounding_box();
        let (lo, hi) = (lo - DVec2::splat(link), hi + DVec2::splat(link));
        let mut first: Option<usize> = None;
        for i in 0..n {
            let p = pos[i];
            if p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y || !near_pore(e, p, link) {
                continue;
            }
            touching[i].push(k);
            match first {
                None => first = Some(i),
                Some(f) => sets.union(f, i),
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut pore_sets: Vec<Vec<usize>> = Vec::new();
    for i in 0..n {
        let r = sets.find(i);
        if label[r] == usize::MAX {
            label[r] = members.len();
            members.push(Vec::new());
            pore_sets.push(Vec::new());
        }
        members[label[r]].push(i);
        pore_sets[label[r]].extend_from_slice(&touching[i]);
    }
    for p in &mut pore_sets {
        p.sort_unstable();
        p.dedup();
    }
    Clusters { members, pores: pore_sets }
}
