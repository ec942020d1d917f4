//! The band-scale reading of the failure mode (`docs/modes.md`, "The band reading"):
//! through-going damage bands found as straight strips of a few diameters' width in which
//! the crack density stays well above the specimen's mean, so that an en-echelon array of
//! steep microcrack segments is one band with the array's direction; each band's kinematics
//! (opening against sliding across it) from the displacement field; the mode from the
//! bands' types and lengths.

use super::{inclination_deg, principal_axes, signed_deg, FailureMode, Microcrack};
use crate::displacement::DisplacementGrid;
use crate::error::{check, Result};
use dem_core::{DVec2, Rect};
use dem_defects::Ellipse;
use serde::{Deserialize, Serialize};

/// Settings of the band reading; lengths in mean particle diameters `d` or specimen widths
/// `w`. The defaults and their reasons are in `docs/modes.md` and were fixed before the
/// reading met the paper's Table 5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BandConfig {
    /// Width of a band strip (d); default 8.
    pub width_diameters: f64,
    /// Length of the strip's segments along the band (d); default 4.
    pub segment_diameters: f64,
    /// A segment is damaged if its crack length per area is at least this multiple of the
    /// specimen's mean; default 3.
    pub density_factor: f64,
    /// ... and it holds at least this many microcracks; default 2.
    pub min_cracks: usize,
    /// Undamaged segments a band may bridge in a row; default 1.
    pub max_gap_segments: usize,
    /// A band's damaged run is at least this fraction of the specimen width; default 0.5.
    pub min_length_fraction: f64,
    /// At most this many bands are read; default 8.
    pub max_bands: usize,
    /// Angle step of the search (deg); default 1.
    pub angle_step_deg: f64,
    /// The displacement jump across a band is read this far from its centre line on each
    /// side, beyond the strip's half width (d); default 4.
    pub jump_offset_diameters: f64,
    /// A band whose median jump is below this fraction of `d` has no kinematic reading;
    /// default 0.02.
    pub min_jump_diameters: f64,
    /// A band's sides open if their relative motion lies within this angle of the band's
    /// normal, and slide if it lies within this angle of the band (deg); between the two
    /// the motion is mixed and the direction decides; default 30.
    pub pure_motion_deg: f64,
    /// Inclination window (deg from horizontal) of a sliding band that counts as a shear
    /// band; default `(45, 80)`.
    pub sliding_window_deg: (f64, f64),
    /// An opening band at or steeper than this (deg) is an axial split; default 70.
    pub opening_axial_from_deg: f64,
    /// Geometry-only windows, for a band without a kinematic reading: the shear window
    /// `[lo, hi)` and axial from `hi` (deg); default `(50, 70)`, those of the
    /// macrocrack rule.
    pub geometric_shear_window_deg: (f64, f64),
}

impl Default for BandConfig {
    fn default() -> Self {
        BandConfig {
            width_diameters: 8.0,
            segment_diameters: 4.0,
            density_factor: 3.0,
            min_cracks: 2,
            max_gap_segments: 1,
            min_length_fraction: 0.5,
            max_bands: 8,
            angle_step_deg: 1.0,
            jump_offset_diameters: 4.0,
            min_jump_diameters: 0.02,
            pure_motion_deg: 30.0,
            sliding_window_deg: (45.0, 80.0),
            opening_axial_from_deg: 70.0,
            geometric_shear_window_deg: (50.0, 70.0),
        }
    }
}

impl BandConfig {
    /// Checks every field; errors name the field, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let c = self;
        check("width_diameters", c.width_diameters, c.width_diameters > 0.0, "> 0")?;
        check("segment_diameters", c.segment_diameters, c.segment_diameters > 0.0, "> 0")?;
        check("density_factor", c.density_factor, c.density_factor > 0.0, "> 0")?;
        check("min_length_fraction", c.min_length_fraction, c.min_length_fraction > 0.0, "> 0")?;
        check("max_bands", c.max_bands as f64, c.max_bands >= 1, ">= 1")?;
        check(
            "angle_step_deg",
            c.angle_step_deg,
            c.angle_step_deg > 0.0 && c.angle_step_deg <= 15.0,
            "in (0, 15] deg",
        )?;
        check("jump_offset_diameters", c.jump_offset_diameters, c.jump_offset_diameters >= 0.0, ">= 0")?;
        check("min_jump_diameters", c.min_jump_diameters, c.min_jump_diameters >= 0.0, ">= 0")?;
        check(
            "pure_motion_deg",
            c.pure_motion_deg,
            (0.0..=45.0).contains(&c.pure_motion_deg),
            "in [0, 45] deg",
        )?;
        for (field, (lo, hi)) in [
            ("sliding_window_deg", c.sliding_window_deg),
            ("geometric_shear_window_deg", c.geometric_shear_window_deg),
        ] {
            check(field, lo, (0.0..90.0).contains(&lo), "lower end in [0, 90) deg")?;
            check(field, hi, hi > lo && hi <= 90.0, "upper end in (lower end, 90] deg")?;
        }
        check(
            "opening_axial_from_deg",
            c.opening_axial_from_deg,
            (0.0..=90.0).contains(&c.opening_axial_from_deg),
            "in [0, 90] deg",
        )?;
        Ok(())
    }
}

/// What a band is, from its direction and, where the displacement field shows it, its motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BandKind {
    /// An inclined band whose sides slide past each other (the paper's shear band).
    Shear,
    /// A steep band whose sides open apart (the paper's axial tensile macrocrack).
    Axial,
    /// Neither: a flat band, an inclined band that opens, a steep band that slides.
    Other,
}

/// The relative motion of a band's two sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandMotion {
    /// Median opening across the band, normal to it (m; negative: closing).
    pub opening: f64,
    /// Median sliding along the band (m, magnitude).
    pub sliding: f64,
    /// Positions along the band where both sides were read.
    pub samples: usize,
}

/// How a band's sides move relative to each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionKind {
    /// Apart, within [`BandConfig::pure_motion_deg`] of the band's normal (mode I).
    Opening,
    /// Along the band, within that angle of it (mode II), or closing.
    Sliding,
    /// In between: the motion does not decide.
    Mixed,
}

impl BandMotion {
    /// Angle of the relative motion from the band's normal (deg): 0 pure opening, 90 pure
    /// sliding, above 90 sliding while closing.
    pub fn angle_from_normal_deg(&self) -> f64 {
        self.sliding.atan2(self.opening).to_degrees()
    }

    /// Whether the motion is opening, sliding or mixed, with `pure_deg` the half-width of
    /// the pure windows.
    pub fn kind(&self, pure_deg: f64) -> MotionKind {
        let a = self.angle_from_normal_deg();
        if a <= pure_deg {
            MotionKind::Opening
        } else if a >= 90.0 - pure_deg {
            MotionKind::Sliding
        } else {
            MotionKind::Mixed
        }
    }
}

/// One through-going damage band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Direction of the band as a signed inclination in (-90, 90] deg from +x.
    pub signed_angle_deg: f64,
    /// Inclination from horizontal in [0, 90] deg.
    pub angle_deg: f64,
    /// The centroid of the band's microcracks (m), on its centre line.
    pub centre: DVec2,
    /// Length of the damaged run (m).
    pub length: f64,
    /// Microcracks in the run.
    pub cracks: usize,
    /// The motion across the band, if the displacement field was given and shows one.
    pub motion: Option<BandMotion>,
    /// Its kind.
    pub kind: BandKind,
}

/// The band reading of one specimen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandReading {
    /// The bands, in the order found (longest first).
    pub bands: Vec<Band>,
    /// Summed length of the shear bands (m).
    pub shear_length: f64,
    /// Summed length of the axial splits (m).
    pub axial_length: f64,
    /// `axial / (shear + axial)`, if either is present.
    pub axial_fraction: Option<f64>,
    /// Share of the microcracks inside the bands.
    pub in_bands: f64,
    /// Whether every band's kind used a kinematic reading.
    pub kinematic: bool,
    /// The mode: the macrocrack rule's thirds applied to the band lengths.
    pub mode: FailureMode,
}

/// One candidate strip: its direction, its offset along the normal and its best run.
#[derive(Debug, Clone, Copy)]
struct Run {
    angle: f64,
    offset: f64,
    /// First and last segment of the run (inclusive).
    first: i64,
    last: i64,
    damaged: usize,
}

/// Reads the bands of a finished test: `cracks` (any order), the specimen rectangle before
/// loading, its pores, the mean particle radius (m) and, for the kinematics, the
/// displacement increment that failure caused (the field at the stop less that at the peak,
/// see [`failure_increment`]).
pub fn read_bands(
    cracks: &[Microcrack],
    specimen: &Rect,
    pores: &[Ellipse],
    mean_radius: f64,
    motion: Option<&DisplacementGrid>,
    config: &BandConfig,
) -> Result<BandReading> {
    config.validate()?;
    check("mean_radius", mean_radius, mean_radius > 0.0, "> 0 m (mean particle radius)")?;
    check("specimen width", specimen.width(), specimen.width() > 0.0, "> 0 m")?;
    check("specimen height", specimen.height(), specimen.height() > 0.0, "> 0 m")?;
    let d = 2.0 * mean_radius;
    let (half_width, seg) = (0.5 * config.width_diameters * d, config.segment_diameters * d);
    let solid = (specimen.area() - pores.iter().map(Ellipse::area).sum::<f64>()).max(1e-30);
    let total_length: f64 = cracks.iter().map(|c| c.length).sum();
    let threshold = config.density_factor * total_length / solid * (2.0 * half_width * seg);
    let min_run = config.min_length_fraction * specimen.width();
    let centre = 0.5 * (specimen.min + specimen.max);
    let reach = 0.5 * (specimen.width().hypot(specimen.height())) + half_width;
    let mut alive = vec![true; cracks.len()];
    let mut bands = Vec::new();
    let steps = (180.0 / config.angle_step_deg).round().max(1.0) as usize;
    // A segment bridges (neither damaged nor a gap) where its centre lies in a pore grown by
    // one diameter: a band runs through the pores it links.
    let grown: Vec<GrownPore> = pores.iter().map(|e| GrownPore::new(e, d)).collect();
    let in_pore = |p: DVec2| grown.iter().any(|e| e.contains(p));
    let offsets_per_strip = 4usize;
    let offset_step = 2.0 * half_width / offsets_per_strip as f64;
    let offset_bins = (2.0 * reach / offset_step).ceil() as i64 + 1;
    let seg_bins = (2.0 * reach / seg).ceil() as i64 + 1;
    while bands.len() < config.max_bands {
        let mut best: Option<Run> = None;
        for k in 0..steps {
            let angle = (k as f64 * config.angle_step_deg).to_radians();
            let t = DVec2::new(angle.cos(), angle.sin());
            let n = DVec2::new(-t.y, t.x);
            // Crack length and count per (offset bin, segment) for strips of this direction;
            // strip `o` covers offsets [o * step - half_width, o * step + half_width).
            let mut length = vec![0.0f64; (offset_bins * seg_bins) as usize];
            let mut count = vec![0u32; (offset_bins * seg_bins) as usize];
            // Cells holding cracks of bands already found: a later band runs through them
            // (two conjugate bands cross).
            let mut taken = vec![false; (offset_bins * seg_bins) as usize];
            for (c, a) in cracks.iter().zip(&alive) {
                let r = c.midpoint - centre;
                let (along, across) = (r.dot(t) + reach, r.dot(n) + reach);
                let s = (along / seg).floor() as i64;
                if !(0..seg_bins).contains(&s) {
                    continue;
                }
                let lo = ((across - half_width) / offset_step).floor() as i64 + 1;
                let hi = ((across + half_width) / offset_step).floor() as i64;
                for o in lo.max(0)..=hi.min(offset_bins - 1) {
                    let i = (o * seg_bins + s) as usize;
                    if *a {
                        length[i] += c.length;
                        count[i] += 1;
                    } else {
                        taken[i] = true;
                    }
                }
            }
            for o in 0..offset_bins {
                let offset = o as f64 * offset_step - reach;
                let damaged = |s: i64| {
                    let i = (o * seg_bins + s) as usize;
                    length[i] >= threshold && count[i] as usize >= config.min_cracks
                };
                let bridge = |s: i64| {
                    taken[(o * seg_bins + s) as usize]
                        || in_pore(centre + t * ((s as f64 + 0.5) * seg - reach) + n * offset)
                };
                let run = longest_run(seg_bins, config.max_gap_segments, damaged, bridge);
                if let Some((first, last, damaged)) = run {
                    let better = match &best {
                        None => true,
                        Some(b) => (last - first, damaged) > (b.last - b.first, b.damaged),
                    };
                    if better {
                        best = Some(Run { angle, offset, first, last, damaged });
                    }
                }
            }
        }
        let Some(run) = best else { break };
        let run_length = (run.last - run.first + 1) as f64 * seg;
        if run_length < min_run {
            break;
        }
        let t = DVec2::new(run.angle.cos(), run.angle.sin());
        let n = DVec2::new(-t.y, t.x);
        let (from, to) = (run.first as f64 * seg - reach, (run.last + 1) as f64 * seg - reach);
        let mut points = Vec::new();
        for (c, a) in cracks.iter().zip(alive.iter_mut()).filter(|(_, a)| **a) {
            let r = c.midpoint - centre;
            let (along, across) = (r.dot(t), r.dot(n) - run.offset);
            if along >= from && along < to && across.abs() < half_width {
                *a = false;
                points.push(c.midpoint);
            }
        }
        // The band's direction and centre: the principal axis of its microcracks (the strips
        // are searched at whole angle steps; the array within one has its own direction).
        let (mid, angle) = match principal_axes(points.iter().copied()) {
            Some(axes) => (axes.centroid, axes.angle),
            None => (centre + t * (0.5 * (from + to)) + n * run.offset, run.angle),
        };
        let (t, n) = (DVec2::new(angle.cos(), angle.sin()), DVec2::new(-angle.sin(), angle.cos()));
        let members = points.len();
        let band_motion = motion.and_then(|g| {
            measure_motion(g, mid, t, n, run_length, half_width + config.jump_offset_diameters * d, seg)
                .filter(|m| m.opening.abs().max(m.sliding) >= config.min_jump_diameters * d)
        });
        let angle_deg = inclination_deg(angle);
        bands.push(Band {
            signed_angle_deg: signed_deg(angle),
            angle_deg,
            centre: mid,
            length: run_length,
            cracks: members,
            motion: band_motion,
            kind: kind_of(angle_deg, band_motion.as_ref(), config),
        });
    }
    let sum = |k: BandKind| bands.iter().filter(|b| b.kind == k).map(|b| b.length).sum::<f64>();
    let (shear_length, axial_length) = (sum(BandKind::Shear), sum(BandKind::Axial));
    let directed = shear_length + axial_length;
    let axial_fraction = (directed > 0.0).then(|| axial_length / directed);
    let mode = match axial_fraction {
        None => FailureMode::Undetermined,
        Some(f) if f < 1.0 / 3.0 => FailureMode::BrittleFracture,
        Some(f) if f > 2.0 / 3.0 => FailureMode::AxialSplitting,
        Some(_) => FailureMode::TensileShearMix,
    };
    let in_bands = if cracks.is_empty() {
        0.0
    } else {
        bands.iter().map(|b| b.cracks).sum::<usize>() as f64 / cracks.len() as f64
    };
    Ok(BandReading {
        kinematic: bands.iter().all(|b| b.motion.is_some()),
        bands,
        shear_length,
        axial_length,
        axial_fraction,
        in_bands,
        mode,
    })
}

/// The kind of a band at inclination `angle_deg` with the motion `motion`, if read: a band
/// whose sides clearly slide is a shear band within the sliding window, one whose sides
/// clearly open is an axial split if steep; a mixed motion, or none, leaves the decision to
/// the geometric windows of the macrocrack rule.
fn kind_of(angle_deg: f64, motion: Option<&BandMotion>, c: &BandConfig) -> BandKind {
    let within = |(lo, hi): (f64, f64)| angle_deg >= lo && angle_deg < hi;
    match motion.map(|m| m.kind(c.pure_motion_deg)) {
        Some(MotionKind::Sliding) if within(c.sliding_window_deg) => BandKind::Shear,
        Some(MotionKind::Opening) if angle_deg >= c.opening_axial_from_deg => BandKind::Axial,
        Some(MotionKind::Sliding | MotionKind::Opening) => BandKind::Other,
        Some(MotionKind::Mixed) | None => {
            if within(c.geometric_shear_window_deg) {
                BandKind::Shear
            } else if angle_deg >= c.geometric_shear_window_deg.1 {
                BandKind::Axial
            } else {
                BandKind::Other
            }
        }
    }
}

/// The median opening and sliding across the band through `mid` along `t` (normal `n`),
/// read every `step` along its `length` at `offset` on each side.
fn measure_motion(
    g: &DisplacementGrid,
    mid: DVec2,
    t: DVec2,
    n: DVec2,
    length: f64,
    offset: f64,
    step: f64,
) -> Option<BandMotion> {
    let k = (length / step).floor() as i64;
    let (mut opening, mut sliding) = (Vec::new(), Vec::new());
    for i in -k / 2..=k / 2 {
        let p = mid + t * (i as f64 * step);
        if let (Some(up), Some(down)) = (g.at(p + n * offset), g.at(p - n * offset)) {
            let jump = up - down;
            opening.push(jump.dot(n));
            sliding.push(jump.dot(t));
        }
    }
    if opening.is_empty() {
        return None;
    }
    Some(BandMotion {
        opening: median(&mut opening),
        sliding: median(&mut sliding).abs(),
        samples: sliding.len(),
    })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// The displacement that failure caused: the field at the stop less that at the peak, less
/// the best-fitting uniform strain of that difference (least squares over the cells), so
/// that what remains is the motion of the blocks and bands, not the platens' shortening.
pub fn failure_increment(peak: &DisplacementGrid, end: &DisplacementGrid) -> Option<DisplacementGrid> {
    if (peak.nx, peak.ny) != (end.nx, end.ny) {
        return None;
    }
    let cells: Vec<Option<DVec2>> =
        peak.cells.iter().zip(&end.cells).map(|(a, b)| Some((*b)? - (*a)?)).collect();
    let mut diff = DisplacementGrid { cells, ..peak.clone() };
    // Least-squares affine fit u = a + B (x - x0), per component.
    let points: Vec<(DVec2, DVec2)> = (0..diff.ny)
        .flat_map(|j| (0..diff.nx).map(move |i| (i, j)))
        .filter_map(|(i, j)| diff.cell(i, j).map(|u| (diff.centre(i, j), u)))
        .collect();
    if points.len() < 3 {
        return Some(diff);
    }
    let mean_x = points.iter().map(|p| p.0).sum::<DVec2>() / points.len() as f64;
    let mean_u = points.iter().map(|p| p.1).sum::<DVec2>() / points.len() as f64;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    let (mut sux, mut suy) = (DVec2::ZERO, DVec2::ZERO);
    for (x, u) in &points {
        let (dx, du) = (*x - mean_x, *u - mean_u);
        sxx += dx.x * dx.x;
        sxy += dx.x * dx.y;
        syy += dx.y * dx.y;
        sux += du * dx.x;
        suy += du * dx.y;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() < 1e-300 {
        return Some(diff);
    }
    // Gradient columns: d u / d x and d u / d y.
    let du_dx = (sux * syy - suy * sxy) / det;
    let du_dy = (suy * sxx - sux * sxy) / det;
    for j in 0..diff.ny {
        for i in 0..diff.nx {
            let x = diff.centre(i, j) - mean_x;
            let cell = &mut diff.cells[j * diff.nx + i];
            if let Some(u) = cell {
                *u -= mean_u + du_dx * x.x + du_dy * x.y;
            }
        }
    }
    Some(diff)
}

/// The longest run over cells `0..n`: damaged cells joined across bridge cells and across
/// at most `max_gap` other cells in a row, trimmed to damaged ends; `(first, last, damaged)`.
/// `bridge` is asked only inside a run.
fn longest_run(
    n: i64,
    max_gap: usize,
    damaged: impl Fn(i64) -> bool,
    bridge: impl Fn(i64) -> bool,
) -> Option<(i64, i64, usize)> {
    let mut best: Option<(i64, i64, usize)> = None;
    let mut current: Option<(i64, i64, usize)> = None;
    let mut gap = 0usize;
    for s in 0..n {
        if damaged(s) {
            current = Some(match current {
                Some((first, _, k)) => (first, s, k + 1),
                None => (s, s, 1),
            });
            gap = 0;
        } else if current.is_some() && !bridge(s) {
            gap += 1;
            if gap > max_gap {
                current = None;
            }
        }
        if let Some(c) = current {
            if best.is_none_or(|b| (c.1 - c.0, c.2) > (b.1 - b.0, b.2)) {
                best = Some(c);
            }
        }
    }
    best
}

/// Whether `p` lies in the ellipse `e` with both semi-axes grown by `margin`.
/// A pore grown by `margin` on both semi-axes, with its rotation computed once: the band
/// reading asks it about many points.
struct GrownPore {
    centre: DVec2,
    /// `sin` and `cos` of the inclination, as [`Ellipse::to_local`] computes them.
    sin_cos: (f64, f64),
    a: f64,
    b: f64,
    /// Squared radius of a circle that holds the grown ellipse: its semi-major axis, with a
    /// relative slack of 1e-9 so that no point the exact test would admit (rounding
    /// included) is rejected.
    outer_sq: f64,
}

impl GrownPore {
    fn new(e: &Ellipse, margin: f64) -> GrownPore {
        let (a, b) = (e.a() + margin, e.b() + margin);
        GrownPore {
            centre: e.centre(),
            sin_cos: e.theta().sin_cos(),
            a,
            b,
            outer_sq: a.max(b).powi(2) * (1.0 + 1e-9),
        }
    }

    /// Whether `p` lies in the grown ellipse: the test of `Ellipse::to_local` and eq 11 with
    /// the grown axes, after rejecting the points outside the holding circle (which it would
    /// reject too).
    fn contains(&self, p: DVec2) -> bool {
        let d = p - self.centre;
        if d.length_squared() > self.outer_sq {
            return false;
        }
        let (s, c) = self.sin_cos;
        let q = DVec2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
        (q.x / self.a).powi(2) + (q.y / self.b).powi(2) <= 1.0
    }
}

#[cfg(test)]
#[path = "bands_tests.rs"]
mod tests;
