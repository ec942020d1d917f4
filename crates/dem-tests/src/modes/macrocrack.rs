//! One macrocrack: a cluster of microcracks long enough to matter at the specimen scale, with
//! its principal axis (PCA of the midpoints), its length along that axis, its tensile share,
//! whether it spans the specimen and the local directions of its path.

use super::pca::principal_axes;
use super::{inclination_deg, signed_deg, tensile_shares, Microcrack, ModeConfig};
use dem_core::grid::CellGrid;
use dem_core::{DVec2, Rect};
use serde::{Deserialize, Serialize};

/// A macrocrack.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Macrocrack {
    /// Indices of its microcracks in the analysed crack list, ascending.
    pub members: Vec<usize>,
    /// Number of microcracks.
    pub count: usize,
    /// Extent of the midpoints along the principal axis (m).
    pub length: f64,
    /// Sum of the microcrack lengths `2 Rbar` (m).
    pub crack_length: f64,
    /// Mean of the midpoints (m).
    pub centroid: DVec2,
    /// Inclination of the principal axis from horizontal, folded to `[0, 90]` deg.
    pub angle_deg: f64,
    /// Signed inclination of the principal axis in `(-90, 90]` deg (positive: rising to the
    /// right); mirroring the specimen left-right flips its sign.
    pub signed_angle_deg: f64,
    /// Ends of the fitted axis: the extreme midpoint projections on the principal axis (m).
    pub axis: (DVec2, DVec2),
    /// Anisotropy of the midpoints, `(l1 - l2) / (l1 + l2)`: 1 for a straight line.
    pub coherence: f64,
    /// Share of tensile microcracks by count.
    pub tensile_count_share: f64,
    /// Share of tensile microcracks by microcrack length.
    pub tensile_length_share: f64,
    /// Comes within the span margin of both lateral sides.
    pub spans_lateral: bool,
    /// Comes within the span margin of both platens (top and bottom).
    pub spans_axial: bool,
    /// Pores it touches (indices into the pore list).
    pub pores: Vec<usize>,
    /// Diagnostic: length share of its microcracks whose local path direction lies in the
    /// shear-band window (the classification reads the principal axis, `angle_deg`).
    pub shear_share: f64,
    /// Length share whose local path direction is axial (near the loading axis).
    pub axial_share: f64,
    /// Length share with a coherent local direction flatter than the shear window.
    pub other_share: f64,
    /// Length share without a coherent local direction (too few neighbours or isotropic).
    pub diffuse_share: f64,
}

/// Where an inclination falls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Window {
    Shear,
    Axial,
    Other,
}

/// The window of an inclination `deg` in `[0, 90]`.
pub(crate) fn window(deg: f64, config: &ModeConfig) -> Window {
    if deg >= config.axial_from_deg {
        Window::Axial
    } else if deg >= config.shear_window_deg.0 && deg < config.shear_window_deg.1 {
        Window::Shear
    } else {
        Window::Other
    }
}

impl Macrocrack {
    /// Span of the macrocrack: lateral or axial.
    pub fn spans(&self) -> bool {
        self.spans_lateral || self.spans_axial
    }

    /// Fits the cluster `members` of `cracks` (`None` if empty). `diameter` is the mean
    /// particle diameter (m).
    pub(crate) fn fit(
        cracks: &[Microcrack],
        members: &[usize],
        pores: &[usize],
        specimen: &Rect,
        diameter: f64,
        config: &ModeConfig,
    ) -> Option<Macrocrack> {
        let pts = || members.iter().map(|&i| cracks[i].midpoint);
        let axes = principal_axes(pts())?;
        let dir = axes.direction();
        let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in pts() {
            let t = (p - axes.centroid).dot(dir);
            tmin = tmin.min(t);
            tmax = tmax.max(t);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let margin = config.span_margin_fraction * specimen.width();
        let (tc, tl) = tensile_shares(members.iter().map(|&i| &cracks[i]));
        let crack_length: f64 = members.iter().map(|&i| cracks[i].length).sum();
        let (shear, axial, other, diffuse) = local_shares(cracks, members, diameter, config);
        Some(Macrocrack {
            members: members.to_vec(),
            count: members.len(),
            length: tmax - tmin,
            crack_length,
            centroid: axes.centroid,
            angle_deg: inclination_deg(axes.angle),
            signed_angle_deg: signed_deg(axes.angle),
            axis: (axes.centroid + tmin * dir, axes.centroid + tmax * dir),
            coherence: axes.coherence(),
            tensile_count_share: tc,
            tensile_length_share: tl,
            spans_lateral: lo.x <= specimen.min.x + margin && hi.x >= specimen.max.x - margin,
            spans_axial: lo.y <= specimen.min.y + margin && hi.y >= specimen.max.y - margin,
            pores: pores.to_vec(),
            shear_share: shear,
            axial_share: axial,
            other_share: other,
            diffuse_share: diffuse,
        })
    }
}

/// Length shares `(shear, axial, other, diffuse)` of the members by their local path
/// direction: the principal axis of the member midpoints within `local_diameters * diameter`
/// of each member (itself included), if there are at least 3 and their coherence reaches
/// `min_coherence`.
fn local_shares(
    cracks: &[Microcrack],
    members: &[usize],
    diameter: f64,
    config: &ModeConfig,
) -> (f64, f64, f64, f64) {
    let radius = config.local_diameters * diameter;
    let pos: Vec<DVec2> = members.iter().map(|&i| cracks[i].midpoint).collect();
    let grid = CellGrid::new(&pos, radius);
    let mut near: Vec<DVec2> = Vec::new();
    let mut sums = [0.0f64; 4];
    let mut total = 0.0;
    for (k, &i) in members.iter().enumerate() {
        near.clear();
        grid.for_each_near(pos[k], |j| {
            let q = pos[j as usize];
            if q.distance_squared(pos[k]) <= radius * radius {
                near.push(q);
            }
        });
        // Keep the sums independent of the grid's visiting order.
        near.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        let slot = match principal_axes(near.iter().copied()) {
            Some(a) if near.len() >= 3 && a.coherence() >= config.min_coherence => {
                match window(inclination_deg(a.angle), config) {
                    Window::Shear => 0,
                    Window::Axial => 1,
                    Window::Other => 2,
                }
            }
            _ => 3,
        };
        // Zero-length microcracks get a vanishing weight, so shares stay defined.
        let w = cracks[i].length.max(f64::MIN_POSITIVE);
        sums[slot] += w;
        total += w;
    }
    if total > 0.0 {
        (sums[0] / total, sums[1] / total, sums[2] / total, sums[3] / total)
    } else {
        (0.0, 0.0, 0.0, 1.0)
    }
}
