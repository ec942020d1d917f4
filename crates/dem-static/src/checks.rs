//! Checks that a network has one equilibrium before it is factorised: every particle is held
//! in translation and rotation by some spring or fixity, and every connected body is held
//! against each rigid motion by a wall contact or a fixity. A failure names the particles.

use crate::error::{Result, StaticError};
use dem_core::DVec2;

/// One spring row seen by the checks: the degrees of freedom of its bodies (`None` where
/// prescribed), its coefficients and its stiffness.
pub(crate) struct RowView<'a> {
    /// Global degree-of-freedom numbers `3 k + c` of the six local ones (`None`: prescribed).
    pub dofs: &'a [Option<usize>; 6],
    /// Coefficients of the row.
    pub coefficients: &'a [f64; 6],
    /// Stiffness of the row (N/m, or N m/rad for bending).
    pub stiffness: f64,
}

/// The first ten of a list of particle indices.
fn first(list: &[usize]) -> Vec<usize> {
    list.iter().copied().take(10).collect()
}

/// Smallest eigenvalue and its eigenvector of a symmetric 3x3 matrix (cyclic Jacobi).
fn smallest_eigen(mut a: [[f64; 3]; 3]) -> (f64, [f64; 3]) {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-300 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = 0.5 * (a[q][q] - a[p][p]) / a[p][q];
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let k = (0..3).min_by(|&x, &y| a[x][x].total_cmp(&a[y][y])).expect("three eigenvalues");
    (a[k][k], [v[0][k], v[1][k], v[2][k]])
}

/// Particles whose translation (first list) or rotation (second) nothing holds, from the
/// diagonal blocks `[xx, xy, yy, rr]` of their stiffness.
fn floating(block: &[[f64; 4]], held: &[bool], radius: &[f64]) -> (Vec<usize>, Vec<usize>) {
    let n = block.len();
    let (mut loose, mut spinning) = (Vec::new(), Vec::new());
    for k in 0..n {
        let [xx, xy, yy, rr] = block[k];
        let (hx, hy, hr) = (held[3 * k], held[3 * k + 1], held[3 * k + 2]);
        let scale = xx + yy;
        let translation_ok = match (hx, hy) {
            (true, true) => true,
            (true, false) => yy > 0.0,
            (false, true) => xx > 0.0,
            (false, false) => scale > 0.0 && xx * yy - xy * xy > 1e-10 * xx * yy,
        };
        if !translation_ok {
            loose.push(k);
        } else if !hr && rr <= 1e-12 * scale.max(f64::MIN_POSITIVE) * radius[k] * radius[k] {
            spinning.push(k);
        }
    }
    (loose, spinning)
}

/// The particles that float under the springs of `rows` (see [`check_constraints`]):
/// translation first, then rotation.
pub(crate) fn find_floating<'a>(
    rows: impl Iterator<Item = RowView<'a>>,
    held: &[bool],
    radius: &[f64],
) -> (Vec<usize>, Vec<usize>) {
    let block = diagonal_blocks(rows, radius.len(), &mut |_, _| {});
    floating(&block, held, radius)
}

/// Diagonal 3x3 blocks `[xx, xy, yy, rr]` of the stiffness per particle; `link` is told
/// the two particles of every spring row between two free particles.
fn diagonal_blocks<'a>(
    rows: impl Iterator<Item = RowView<'a>>,
    n: usize,
    link: &mut dyn FnMut(usize, usize),
) -> Vec<[f64; 4]> {
    let mut block = vec![[0.0f64; 4]; n];
    for r in rows {
        if r.stiffness == 0.0 {
            continue;
        }
        let mut bodies = [usize::MAX; 2];
        for side in 0..2 {
            let d = &r.dofs[3 * side..3 * side + 3];
            let c = &r.coefficients[3 * side..3 * side + 3];
            if let Some(x) = d[0].or(d[1]).or(d[2]) {
                let k = x / 3;
                bodies[side] = k;
                let b = &mut block[k];
                b[0] += r.stiffness * c[0] * c[0];
                b[1] += r.stiffness * c[0] * c[1];
                b[2] += r.stiffness * c[1] * c[1];
                b[3] += r.stiffness * c[2] * c[2];
            }
        }
        if bodies[0] != usize::MAX && bodies[1] != usize::MAX {
            link(bodies[0], bodies[1]);
        }
    }
    block
}

/// Union-find root with path halving.
fn root(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

/// Checks particles and bodies (see the module doc). `held[3 k + c]` marks a held degree of
/// freedom, `pos` and `radius` are the particles'.
pub(crate) fn check_constraints<'a>(
    rows: impl Iterator<Item = RowView<'a>> + Clone,
    held: &[bool],
    pos: &[DVec2],
    radius: &[f64],
) -> Result<()> {
    check_bodies(rows, held, pos, radius, None)
}

/// The bodies (their particles) and the motion (0: x, 1: y, 2: rotation) that nothing
/// resists, after the per-particle check has passed.
pub(crate) fn unsupported_bodies<'a>(
    rows: impl Iterator<Item = RowView<'a>> + Clone,
    held: &[bool],
    pos: &[DVec2],
    radius: &[f64],
) -> Result<Vec<(Vec<usize>, usize)>> {
    let mut out = Vec::new();
    check_bodies(rows, held, pos, radius, Some(&mut out))?;
    Ok(out)
}

/// [`check_constraints`]; with `collect`, an unsupported body is listed there instead of
/// being an error.
fn check_bodies<'a>(
    rows: impl Iterator<Item = RowView<'a>> + Clone,
    held: &[bool],
    pos: &[DVec2],
    radius: &[f64],
    mut collect: Option<&mut Vec<(Vec<usize>, usize)>>,
) -> Result<()> {
    let n = pos.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let block = diagonal_blocks(rows.clone(), n, &mut |a, b| {
        let (a, b) = (root(&mut parent, a), root(&mut parent, b));
        if a != b {
            parent[a.max(b)] = a.min(b);
        }
    });
    let (loose, spinning) = floating(&block, held, radius);
    if !loose.is_empty() {
        return Err(StaticError::FloatingParticles {
            count: loose.len(),
            first: first(&loose),
            dof: "translation",
        });
    }
    if !spinning.is_empty() {
        return Err(StaticError::FloatingParticles {
            count: spinning.len(),
            first: first(&spinning),
            dof: "rotation",
        });
    }

    // Bodies: the rigid motions (x, y, rotation about the body's centroid scaled by its rms
    // radius) against the springs to prescribed degrees of freedom and the held ones.
    let roots: Vec<usize> = (0..n).map(|k| root(&mut parent, k)).collect();
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (k, &r) in roots.iter().enumerate() {
        members.entry(r).or_default().push(k);
    }
    let mut centre = vec![(DVec2::ZERO, 1.0); n];
    for list in members.values() {
        let c = list.iter().map(|&k| pos[k]).sum::<DVec2>() / list.len() as f64;
        let rms =
            (list.iter().map(|&k| (pos[k] - c).length_squared()).sum::<f64>() / list.len() as f64).sqrt();
        let scale = if rms > 0.0 { rms } else { radius[list[0]] };
        for &k in list {
            centre[k] = (c, scale);
        }
    }
    let mut boundary: std::collections::BTreeMap<usize, ([[f64; 3]; 3], f64)> = Default::default();
    // Rigid-mode coefficients of particle k's three degrees of freedom.
    let mode = |k: usize| -> [[f64; 3]; 3] {
        let (c, l) = centre[k];
        let d = (pos[k] - c) / l;
        [[1.0, 0.0, -d.y], [0.0, 1.0, d.x], [0.0, 0.0, 1.0 / l]]
    };
    for r in rows {
        if r.stiffness == 0.0 {
            continue;
        }
        let free_side = |side: usize| r.dofs[3 * side..3 * side + 3].iter().any(|d| d.is_some());
        let sides: Vec<usize> = (0..2).filter(|&s| free_side(s)).collect();
        let prescribed = (0..6).any(|a| r.dofs[a].is_none() && r.coefficients[a] != 0.0);
        if sides.len() != 1 || !prescribed {
            continue;
        }
        let side = sides[0];
        let k = r.dofs[3 * side..3 * side + 3].iter().flatten().next().expect("a free side") / 3;
        let m = mode(k);
        let mut g = [0.0; 3];
        for (c, coefficient) in r.coefficients[3 * side..3 * side + 3].iter().enumerate() {
            for (q, gq) in g.iter_mut().enumerate() {
                *gq += coefficient * m[c][q];
            }
        }
        let entry = boundary.entry(roots[k]).or_insert(([[0.0; 3]; 3], 0.0));
        for a in 0..3 {
            for b in 0..3 {
                entry.0[a][b] += r.stiffness * g[a] * g[b];
            }
        }
        entry.1 = entry.1.max(r.stiffness);
    }
    for (k, _) in roots.iter().enumerate() {
        for c in 0..3 {
            if held[3 * k + c] {
                let m = mode(k);
                let entry = boundary.entry(roots[k]).or_insert(([[0.0; 3]; 3], 0.0));
                let weight = entry.1.max(block[k][0] + block[k][2]).max(f64::MIN_POSITIVE);
                entry.1 = weight;
                for a in 0..3 {
                    for b in 0..3 {
                        entry.0[a][b] += weight * m[c][a] * m[c][b];
                    }
                }
            }
        }
    }
    for (r, list) in &members {
        let (g, scale) = boundary.get(r).copied().unwrap_or(([[0.0; 3]; 3], 0.0));
        let (lambda, v) = smallest_eigen(g);
        if !(scale > 0.0 && lambda > 1e-10 * scale) {
            let axis = (0..3).max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs())).expect("three components");
            if let Some(out) = collect.as_deref_mut() {
                out.push((list.clone(), axis));
                continue;
            }
            let motion = ["x translation", "y translation", "rotation"][axis];
            return Err(StaticError::RigidBodyMotion { count: list.len(), first: first(list), motion });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::smallest_eigen;

    #[test]
    fn jacobi_finds_the_smallest_eigenvalue_of_a_known_matrix() {
        // Eigenvalues of [[2,1,0],[1,2,0],[0,0,5]] are 1, 3, 5; the first eigenvector (1,-1,0)/sqrt2.
        let (l, v) = smallest_eigen([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        assert!((l - 1.0).abs() < 1e-12, "{l}");
        assert!((v[0] + v[1]).abs() < 1e-12 && v[2].abs() < 1e-12, "{v:?}");
    }
}
