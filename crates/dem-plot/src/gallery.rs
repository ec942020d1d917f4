//! Galleries of crack maps in the paper's style (Figs 5 and 7): a grid of small specimen
//! maps, rows and columns labelled (pore content or aspect ratio against seed), each map
//! with its outline, pores and microcracks (tensile red, shear blue). Labels under a map
//! (the mode readings) and the bands a reading found are drawn only when given, so that a
//! reader can judge the maps first.

use crate::plot::Render;
use dem_core::{BreakMode, DVec2, Rect};
use dem_defects::Ellipse;
use dem_tests::modes::{Band, BandKind, Microcrack};
use plotters::coord::Shift;
use plotters::prelude::*;

const TENSILE: RGBColor = RGBColor(214, 39, 40);
const SHEAR: RGBColor = RGBColor(31, 119, 180);

/// One map of a gallery.
pub struct MapPanel<'a> {
    /// Specimen rectangle before loading (m).
    pub specimen: Rect,
    /// Pores (outlined).
    pub pores: &'a [Ellipse],
    /// Microcracks.
    pub cracks: &'a [Microcrack],
    /// Text under the map (none for a blind reading).
    pub label: Option<String>,
    /// Bands to draw over the map (none for a blind reading).
    pub bands: Option<&'a [Band]>,
}

/// A grid of maps; `panels` row by row, `None` for an empty place.
pub struct Gallery<'a> {
    /// Title line.
    pub title: String,
    /// Row labels (left).
    pub rows: Vec<String>,
    /// Column labels (top).
    pub columns: Vec<String>,
    /// The maps, `rows.len() * columns.len()` of them.
    pub panels: Vec<Option<MapPanel<'a>>>,
    /// Width of one map (pixels).
    pub panel_width: u32,
    /// A line under the grid.
    pub footer: String,
}

const LEFT: u32 = 150;
const TOP: u32 = 70;
const BOTTOM: u32 = 40;
const GAP: u32 = 12;

impl Gallery<'_> {
    fn panel_height(&self) -> u32 {
        let aspect =
            self.panels.iter().flatten().next().map_or(2.0, |p| p.specimen.height() / p.specimen.width());
        (self.panel_width as f64 * aspect).round() as u32
    }

    fn label_height(&self) -> u32 {
        if self.panels.iter().flatten().any(|p| p.label.is_some()) {
            34
        } else {
            0
        }
    }
}

fn e<E: std::error::Error + Send + Sync>(x: DrawingAreaErrorKind<E>) -> String {
    x.to_string()
}

impl Render for Gallery<'_> {
    fn size(&self) -> (u32, u32) {
        let (w, h) = (self.panel_width + GAP, self.panel_height() + self.label_height() + GAP);
        (LEFT + w * self.columns.len() as u32 + GAP, TOP + h * self.rows.len() as u32 + BOTTOM)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(e)?;
        let (pw, ph, lh) = (self.panel_width, self.panel_height(), self.label_height());
        let font = |size: u32| ("sans-serif", size).into_font();
        root.draw(&Text::new(self.title.clone(), (14, 12), font(20))).map_err(e)?;
        for (j, c) in self.columns.iter().enumerate() {
            let x = LEFT + j as u32 * (pw + GAP);
            root.draw(&Text::new(c.clone(), (x as i32 + 4, TOP as i32 - 24), font(15))).map_err(e)?;
        }
        for (i, r) in self.rows.iter().enumerate() {
            let y = TOP + i as u32 * (ph + lh + GAP);
            for (k, line) in r.split('\n').enumerate() {
                root.draw(&Text::new(
                    line.to_string(),
                    (10, (y + ph / 2) as i32 - 10 + 18 * k as i32),
                    font(14),
                ))
                .map_err(e)?;
            }
            for j in 0..self.columns.len() {
                let Some(Some(panel)) = self.panels.get(i * self.columns.len() + j) else { continue };
                let x = LEFT + j as u32 * (pw + GAP);
                let area = root.clone().shrink((x, y), (pw, ph));
                draw_panel(panel, &area)?;
                if let Some(label) = &panel.label {
                    for (k, line) in label.split('\n').enumerate() {
                        root.draw(&Text::new(
                            line.to_string(),
                            (x as i32, (y + ph + 3) as i32 + 15 * k as i32),
                            font(12),
                        ))
                        .map_err(e)?;
                    }
                }
            }
        }
        let (_, height) = self.size();
        root.draw(&Text::new(self.footer.clone(), (14, height as i32 - 28), font(14))).map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }
}

/// One map into `area`, its coordinates the specimen's in mm.
pub(crate) fn draw_panel<DB: DrawingBackend>(
    p: &MapPanel,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), crate::PlotError>
where
    DB::ErrorType: 'static,
{
    let s = &p.specimen;
    let mm = |v: f64| v * 1e3;
    let mut chart = ChartBuilder::on(area)
        .build_cartesian_2d(mm(s.min.x)..mm(s.max.x), mm(s.min.y)..mm(s.max.y))
        .map_err(e)?;
    let (x0, x1, y0, y1) = (mm(s.min.x), mm(s.max.x), mm(s.min.y), mm(s.max.y));
    chart
        .draw_series([PathElement::new(
            vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
            BLACK.stroke_width(1),
        )])
        .map_err(e)?;
    for pore in p.pores {
        let pts = crate::crackmap::outline_mm(pore, 48);
        chart.draw_series([PathElement::new(pts, RGBColor(60, 60, 60).stroke_width(1))]).map_err(e)?;
    }
    // Tensile first, the rarer shear cracks on top.
    for kind in [BreakMode::Tensile, BreakMode::Shear] {
        let colour = if kind == BreakMode::Tensile { TENSILE } else { SHEAR };
        chart
            .draw_series(p.cracks.iter().filter(|c| c.mode == kind).map(|c| {
                let h = 0.5 * c.length * DVec2::new(c.orientation.cos(), c.orientation.sin());
                let (a, b) = (c.midpoint - h, c.midpoint + h);
                PathElement::new(vec![(mm(a.x), mm(a.y)), (mm(b.x), mm(b.y))], colour.stroke_width(1))
            }))
            .map_err(e)?;
    }
    for b in p.bands.unwrap_or(&[]) {
        let t = DVec2::new(b.signed_angle_deg.to_radians().cos(), b.signed_angle_deg.to_radians().sin());
        let (a, c) = (b.centre - t * (0.5 * b.length), b.centre + t * (0.5 * b.length));
        let colour = match b.kind {
            BandKind::Shear => RGBColor(0, 130, 0),
            BandKind::Axial => RGBColor(120, 0, 160),
            BandKind::Other => RGBColor(120, 120, 120),
        };
        chart
            .draw_series([PathElement::new(
                vec![(mm(a.x), mm(a.y)), (mm(c.x), mm(c.y))],
                colour.stroke_width(3),
            )])
            .map_err(e)?;
    }
    Ok(())
}
