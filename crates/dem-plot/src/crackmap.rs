//! Crack pictures of a finished compression test: the specimen map in the paper's style
//! (Figs 5 and 7: outline, platens, pores, microcracks as short lines coloured by mode,
//! macrocracks with their fitted axes, the classified mode in the title) and a rose diagram.

use crate::plot::Render;
use dem_core::{BreakMode, Rect};
use dem_defects::Ellipse;
use dem_tests::modes::{FailureAnalysis, Microcrack, Rose};
use plotters::coord::Shift;
use plotters::prelude::*;

const TENSILE: RGBColor = RGBColor(214, 39, 40);
const SHEAR: RGBColor = RGBColor(31, 119, 180);
const TENSILE_PALE: RGBColor = RGBColor(240, 160, 160);
const SHEAR_PALE: RGBColor = RGBColor(150, 190, 225);
const PLATEN: RGBColor = RGBColor(150, 150, 150);

/// The crack map of one specimen.
pub struct CrackMap<'a> {
    /// Title line (the mode is appended).
    pub title: String,
    /// Specimen rectangle before loading (m).
    pub specimen: Rect,
    /// Pores (outlined).
    pub pores: &'a [Ellipse],
    /// Microcracks.
    pub cracks: &'a [Microcrack],
    /// Their analysis (macrocracks and mode).
    pub analysis: &'a FailureAnalysis,
}

impl CrackMap<'_> {
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (w, h) = (self.specimen.width() * 1e3, self.specimen.height() * 1e3);
        let (x0, y0) = (self.specimen.min.x * 1e3, self.specimen.min.y * 1e3);
        let pad = 0.25 * w;
        ((x0 - pad, x0 + w + pad), (y0 - 0.08 * h, y0 + 1.08 * h))
    }
}

/// The outline of `pore` as a closed path of `segments` segments, in mm.
pub(crate) fn outline_mm(pore: &Ellipse, segments: usize) -> Vec<(f64, f64)> {
    (0..=segments)
        .map(|k| {
            let q = pore.boundary_point(k as f64 * std::f64::consts::TAU / segments as f64);
            (q.x * 1e3, q.y * 1e3)
        })
        .collect()
}

fn e<E: std::error::Error + Send + Sync>(x: DrawingAreaErrorKind<E>) -> String {
    x.to_string()
}

impl Render for CrackMap<'_> {
    fn size(&self) -> (u32, u32) {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let plot_h = 900.0;
        let plot_w = plot_h * (x1 - x0) / (y1 - y0);
        ((plot_w + 90.0).round() as u32, (plot_h + 150.0) as u32)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(e)?;
        let a = self.analysis;
        let f = &a.features;
        let (rest, footer) = root.split_vertically(root.dim_in_pixel().1 - 70);
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(&rest)
            .caption(format!("{}: {} ({})", self.title, a.mode.label(), a.mode.letter()), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        let s = &self.specimen;
        let mm = |v: f64| v * 1e3;
        let (sx0, sx1, sy0, sy1) = (mm(s.min.x), mm(s.max.x), mm(s.min.y), mm(s.max.y));
        let over = 0.15 * (sx1 - sx0);
        let thick = 0.05 * (sy1 - sy0);
        for (lo, hi) in [(sy0 - thick, sy0), (sy1, sy1 + thick)] {
            chart
                .draw_series([Rectangle::new([(sx0 - over, lo), (sx1 + over, hi)], PLATEN.filled())])
                .map_err(e)?;
        }
        chart
            .draw_series([PathElement::new(
                vec![(sx0, sy0), (sx1, sy0), (sx1, sy1), (sx0, sy1), (sx0, sy0)],
                BLACK.stroke_width(1),
            )])
            .map_err(e)?;
        for p in self.pores {
            let pts = outline_mm(p, 72);
            chart.draw_series([PathElement::new(pts, BLACK.stroke_width(1))]).map_err(e)?;
        }
        let mut in_macro = vec![false; self.cracks.len()];
        for m in &a.macrocracks {
            for &i in &m.members {
                if i < in_macro.len() {
                    in_macro[i] = true;
                }
            }
        }
        let segment = |c: &Microcrack| {
            let h = 0.5 * c.length * dem_core::DVec2::new(c.orientation.cos(), c.orientation.sin());
            vec![
                (mm(c.midpoint.x - h.x), mm(c.midpoint.y - h.y)),
                (mm(c.midpoint.x + h.x), mm(c.midpoint.y + h.y)),
            ]
        };
        // Background microcracks first, macrocrack members on top.
        for pass in [false, true] {
            chart
                .draw_series(self.cracks.iter().zip(&in_macro).filter(|(_, &m)| m == pass).map(|(c, _)| {
                    let colour = match (c.mode, pass) {
                        (BreakMode::Tensile, true) => TENSILE,
                        (BreakMode::Shear, true) => SHEAR,
                        (BreakMode::Tensile, false) => TENSILE_PALE,
                        (BreakMode::Shear, false) => SHEAR_PALE,
                    };
                    PathElement::new(segment(c), colour.stroke_width(if pass { 2 } else { 1 }))
                }))
                .map_err(e)?;
        }
        for (k, m) in a.macrocracks.iter().enumerate() {
            let (p, q) = m.axis;
            chart
                .draw_series([PathElement::new(
                    vec![(mm(p.x), mm(p.y)), (mm(q.x), mm(q.y))],
                    BLACK.stroke_width(3),
                )])
                .map_err(e)?;
            chart
                .draw_series([Text::new(
                    format!("M{} {:.0}°", k + 1, m.angle_deg),
                    (mm(q.x), mm(q.y)),
                    ("sans-serif", 14).into_font().color(&BLACK),
                )])
                .map_err(e)?;
        }
        let tensile = self.cracks.iter().filter(|c| c.mode == BreakMode::Tensile).count();
        let lines = [
            format!(
                "microcracks: {} tensile (red), {} shear (blue); pale: not in a macrocrack",
                tensile,
                self.cracks.len() - tensile
            ),
            format!(
                "{} macrocrack(s), {} spanning; by axes: shear-band S = {:.2}, axial V = {:.2}, V/(S+V) = {}",
                f.macrocracks,
                f.spanning.len(),
                f.shear_band_share,
                f.axial_share,
                f.axial_fraction.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into())
            ),
        ];
        for (k, line) in lines.iter().enumerate() {
            footer
                .draw(&Text::new(line.clone(), (12, 8 + 24 * k as i32), ("sans-serif", 14).into_font()))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }
}

/// A rose diagram of microcrack orientations: one wedge per bin and its opposite (a crack
/// line at `theta` is the line at `theta + 180`), radius proportional to the count; the
/// tensile part drawn over the total.
pub struct RoseDiagram<'a> {
    /// Title line.
    pub title: String,
    /// Microcracks.
    pub cracks: &'a [Microcrack],
    /// Bins over `[0, 180)` deg.
    pub bins: usize,
}

impl Render for RoseDiagram<'_> {
    fn size(&self) -> (u32, u32) {
        (640, 680)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(e)?;
        let all = Rose::of(self.cracks, self.bins);
        let tensile: Vec<Microcrack> =
            self.cracks.iter().filter(|c| c.mode == BreakMode::Tensile).copied().collect();
        let ten = Rose::of(&tensile, self.bins);
        let max = all.counts.iter().copied().max().unwrap_or(0).max(1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 17))
            .margin(20)
            .build_cartesian_2d(-1.2f64..1.2, -1.2f64..1.2)
            .map_err(e)?;
        for r in [0.25, 0.5, 0.75, 1.0] {
            let ring: Vec<(f64, f64)> = (0..=96)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / 96.0;
                    (r * t.cos(), r * t.sin())
                })
                .collect();
            chart
                .draw_series([PathElement::new(ring, RGBColor(200, 200, 200).stroke_width(1))])
                .map_err(e)?;
        }
        for (hist, colour) in [(&all, SHEAR_PALE), (&ten, TENSILE)] {
            for (k, &n) in hist.counts.iter().enumerate() {
                let r = n as f64 / max;
                if r <= 0.0 {
                    continue;
                }
                for turn in [0.0, 180.0] {
                    let (a0, a1) = (
                        (k as f64 * all.bin_deg + turn).to_radians(),
                        ((k + 1) as f64 * all.bin_deg + turn).to_radians(),
                    );
                    let mut pts = vec![(0.0, 0.0)];
                    for j in 0..=8 {
                        let t = a0 + (a1 - a0) * j as f64 / 8.0;
                        pts.push((r * t.cos(), r * t.sin()));
                    }
                    chart.draw_series([Polygon::new(pts, colour.mix(0.85).filled())]).map_err(e)?;
                }
            }
        }
        for (label, (x, y)) in
            [("0°", (1.08, 0.0)), ("90°", (-0.06, 1.1)), ("45°", (0.8, 0.8)), ("135°", (-0.9, 0.8))]
        {
            chart.draw_series([Text::new(label, (x, y), ("sans-serif", 14).into_font())]).map_err(e)?;
        }
        root.draw(&Text::new(
            format!(
                "{} microcracks ({} tensile, red; all, blue); outer ring = {} per {:.0}° bin",
                self.cracks.len(),
                tensile.len(),
                max as u64,
                all.bin_deg
            ),
            (14, self.size().1 as i32 - 26),
            ("sans-serif", 13).into_font(),
        ))
        .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }
}
