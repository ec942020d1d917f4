//! The displacement field of a specimen on a coarse grid: the mean displacement of the
//! particles whose reference position lies in each cell. It is what the kinematic reading of
//! a failure band needs (opening against sliding across the band, `docs/modes.md`) at a small
//! fraction of the size of the particle positions, so committed records can keep it.
//!
//! A grid serialises compactly: each component as little-endian `i32` nanometres in base64
//! (an empty cell, a pore, as `i32::MIN`), which loses nothing a band-scale reading needs.

use base64::Engine as _;
use dem_core::{DVec2, Rect};
use serde::{Deserialize, Serialize};

/// Cell size of the grids a UCS record keeps, in mean particle radii (three diameters: a
/// cell holds about eight disks, and a band's two sides are a few cells apart).
pub const RECORD_CELL_RADII: f64 = 6.0;

/// Mean particle displacements (m) on a regular grid over a rectangle, by reference position.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplacementGrid {
    /// Lower-left corner of the grid (m).
    pub origin: DVec2,
    /// Cell side (m).
    pub cell: f64,
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Mean displacement of each cell, row by row from the bottom (`None`: no particle).
    pub cells: Vec<Option<DVec2>>,
}

impl DisplacementGrid {
    /// The grid over `rect` with square cells of about `cell` (m): the mean of
    /// `current - reference` over the particles whose `reference` lies in each cell.
    /// `reference` and `current` are the same particles in the same order.
    pub fn from_positions(
        rect: &Rect,
        cell: f64,
        reference: &[DVec2],
        current: &[DVec2],
    ) -> DisplacementGrid {
        // Square cells: the side that tiles the width; the rows then cover rect's height to
        // within half a cell (particles beyond the last row count in it).
        let nx = ((rect.width() / cell).round() as usize).max(1);
        let side = rect.width() / nx as f64;
        let ny = ((rect.height() / side).round() as usize).max(1);
        let mut sum = vec![DVec2::ZERO; nx * ny];
        let mut count = vec![0u32; nx * ny];
        for (r, c) in reference.iter().zip(current) {
            let i = ((r.x - rect.min.x) / side).floor();
            let j = ((r.y - rect.min.y) / side).floor();
            let (i, j) = (i.clamp(0.0, (nx - 1) as f64) as usize, j.clamp(0.0, (ny - 1) as f64) as usize);
            sum[j * nx + i] += *c - *r;
            count[j * nx + i] += 1;
        }
        let cells = sum.iter().zip(&count).map(|(s, &n)| (n > 0).then(|| *s / n as f64)).collect();
        DisplacementGrid { origin: rect.min, cell: side, nx, ny, cells }
    }

    /// The displacement of cell `(i, j)`, if it holds particles.
    pub fn cell(&self, i: usize, j: usize) -> Option<DVec2> {
        (i < self.nx && j < self.ny).then(|| self.cells[j * self.nx + i]).flatten()
    }

    /// Centre of cell `(i, j)` (m).
    pub fn centre(&self, i: usize, j: usize) -> DVec2 {
        self.origin + DVec2::new((i as f64 + 0.5) * self.cell, (j as f64 + 0.5) * self.cell)
    }

    /// The displacement of the cell that holds `p`, if `p` is on the grid and the cell holds
    /// particles.
    pub fn at(&self, p: DVec2) -> Option<DVec2> {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 {
            return None;
        }
        self.cell(q.x as usize, q.y as usize)
    }
}

/// Quantum of the stored displacement components (m).
const QUANTUM: f64 = 1e-9;

/// The serialised form of a [`DisplacementGrid`].
#[derive(Serialize, Deserialize)]
struct PackedGrid {
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    /// x components, `i32` little-endian nanometres in base64 (`i32::MIN`: empty cell).
    ux_nm: String,
    /// y components, likewise.
    uy_nm: String,
}

fn pack_component(cells: &[Option<DVec2>], pick: impl Fn(DVec2) -> f64) -> String {
    let mut bytes = Vec::with_capacity(4 * cells.len());
    for c in cells {
        let q = c.map_or(i32::MIN, |u| {
            (pick(u) / QUANTUM).round().clamp(-(i32::MAX as f64), i32::MAX as f64) as i32
        });
        bytes.extend_from_slice(&q.to_le_bytes());
    }
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Why a packed displacement column does not decode.
#[derive(Debug, thiserror::Error)]
enum GridDecodeError {
    /// Not base64.
    #[error("not base64: {0}")]
    Base64(#[from] base64::DecodeError),
    /// Not one value per cell.
    #[error("{bytes} bytes for {cells} cells (expected {})", 4 * cells)]
    Length { bytes: usize, cells: usize },
}

fn unpack_component(text: &str, n: usize) -> Result<Vec<Option<f64>>, GridDecodeError> {
    let bytes = base64::engine::general_purpose::STANDARD.decode(text)?;
    if bytes.len() != 4 * n {
        return Err(GridDecodeError::Length { bytes: bytes.len(), cells: n });
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|b| {
            let q = i32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            (q != i32::MIN).then_some(q as f64 * QUANTUM)
        })
        .collect())
}

impl Serialize for DisplacementGrid {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        PackedGrid {
            origin: [self.origin.x, self.origin.y],
            cell: self.cell,
            nx: self.nx,
            ny: self.ny,
            ux_nm: pack_component(&self.cells, |u| u.x),
            uy_nm: pack_component(&self.cells, |u| u.y),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for DisplacementGrid {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let p = PackedGrid::deserialize(d)?;
        let n = p.nx.checked_mul(p.ny).ok_or_else(|| serde::de::Error::custom("grid too large"))?;
        let ux =
            unpack_component(&p.ux_nm, n).map_err(|e| serde::de::Error::custom(format!("ux_nm: {e}")))?;
        let uy =
            unpack_component(&p.uy_nm, n).map_err(|e| serde::de::Error::custom(format!("uy_nm: {e}")))?;
        let cells = ux.iter().zip(&uy).map(|(x, y)| Some(DVec2::new((*x)?, (*y)?))).collect();
        Ok(DisplacementGrid {
            origin: DVec2::new(p.origin[0], p.origin[1]),
            cell: p.cell,
            nx: p.nx,
            ny: p.ny,
            cells,
        })
    }
}

/// The displacement fields a UCS record keeps: at the peak stress and where the test stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeakAndEnd {
    /// Step of the peak sample.
    pub peak_step: u64,
    /// The field at the peak sample.
    pub peak: DisplacementGrid,
    /// Step at which the test stopped.
    pub end_step: u64,
    /// The field at the stop.
    pub end: DisplacementGrid,
}

/// Keeps the particle positions of the latest new-peak sample of a running UCS test, so the
/// peak's displacement field can be made once the peak is known.
#[derive(Debug, Clone, Default)]
pub struct PeakTracker {
    step: u64,
    positions: Vec<DVec2>,
}

impl PeakTracker {
    /// Remembers `positions` as those of the sample at `step` (a new peak).
    pub fn capture(&mut self, step: u64, positions: &[DVec2]) {
        self.step = step;
        self.positions.clear();
        self.positions.extend_from_slice(positions);
    }

    /// The fields at the peak and at the end, or `None` if the last capture is not the peak
    /// sample `peak_step` (a capture discarded by a restore of the adaptive loading).
    pub fn fields(
        &self,
        peak_step: u64,
        end_step: u64,
        rect: &Rect,
        cell: f64,
        reference: &[DVec2],
        end: &[DVec2],
    ) -> Option<PeakAndEnd> {
        (self.step == peak_step && self.positions.len() == reference.len()).then(|| PeakAndEnd {
            peak_step,
            peak: DisplacementGrid::from_positions(rect, cell, reference, &self.positions),
            end_step,
            end: DisplacementGrid::from_positions(rect, cell, reference, end),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_stretch_gives_cell_means_of_the_affine_field_and_survives_a_round_trip() {
        let rect = Rect::from_size(1e-3, 2e-3).unwrap();
        // Particles on a fine lattice, displaced by u = (1e-3 x, -2e-3 y).
        let reference: Vec<DVec2> = (0..40)
            .flat_map(|i| {
                (0..80).map(move |j| DVec2::new((i as f64 + 0.5) * 25e-6, (j as f64 + 0.5) * 25e-6))
            })
            .collect();
        let current: Vec<DVec2> =
            reference.iter().map(|r| *r + DVec2::new(1e-3 * r.x, -2e-3 * r.y)).collect();
        let g = DisplacementGrid::from_positions(&rect, 100e-6, &reference, &current);
        assert_eq!((g.nx, g.ny), (10, 20));
        for (i, j) in [(0, 0), (3, 7), (9, 19)] {
            let c = g.centre(i, j);
            let u = g.cell(i, j).unwrap();
            assert!((u.x - 1e-3 * c.x).abs() < 1e-12 && (u.y + 2e-3 * c.y).abs() < 1e-12, "{u:?} at {c:?}");
        }
        assert_eq!(g.at(DVec2::new(2e-3, 0.0)), None);
        let text = serde_json::to_string(&g).unwrap();
        let back: DisplacementGrid = serde_json::from_str(&text).unwrap();
        assert_eq!((back.nx, back.ny, back.cell, back.origin), (g.nx, g.ny, g.cell, g.origin));
        for (a, b) in g.cells.iter().zip(&back.cells) {
            let (a, b) = (a.unwrap(), b.unwrap());
            assert!((a - b).abs().max_element() <= 0.5e-9, "{a:?} {b:?}");
        }
    }

    #[test]
    fn empty_cells_stay_empty_and_a_stale_peak_capture_gives_no_fields() {
        let rect = Rect::from_size(1e-3, 1e-3).unwrap();
        let reference = vec![DVec2::new(0.1e-3, 0.1e-3)];
        let g = DisplacementGrid::from_positions(&rect, 0.5e-3, &reference, &reference);
        assert_eq!(g.cells.iter().filter(|c| c.is_some()).count(), 1);
        let back: DisplacementGrid = serde_json::from_str(&serde_json::to_string(&g).unwrap()).unwrap();
        assert_eq!(back.cells, g.cells);
        let mut t = PeakTracker::default();
        t.capture(100, &reference);
        assert!(t.fields(100, 200, &rect, 0.5e-3, &reference, &reference).is_some());
        assert!(t.fields(120, 200, &rect, 0.5e-3, &reference, &reference).is_none());
        let bad: Result<DisplacementGrid, _> =
            serde_json::from_str(r#"{"origin":[0,0],"cell":1,"nx":2,"ny":2,"ux_nm":"AAAA","uy_nm":"AAAA"}"#);
        assert!(bad.unwrap_err().to_string().contains("ux_nm"));
    }
}
