//! Figures for the studies: scatter series with error bars and theory curves, written as SVG
//! and PNG with plotters. Text needs a TrueType font: DejaVu Sans from the system (Debian's
//! fonts-dejavu-core) or the file named by `CERAMDEM_FONT`.

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::OnceLock;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Markers with vertical error bars.
    Points,
    /// A solid line.
    Line,
    /// A dashed-looking thin line.
    ThinLine,
    /// A shaded band from `y - y_error` to `y + y_error`, pale, under the lines.
    Band,
    /// Open circles, without error bars.
    OpenMarks,
    /// Crosses, without error bars.
    Crosses,
}

/// One series of a figure.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points `(x, y, y_error)`.
    pub points: Vec<(f64, f64, f64)>,
    /// Drawing style.
    pub kind: Kind,
    /// Colour index into the palette.
    pub colour: usize,
}

/// A 2D figure.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title line.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// X range.
    pub x_range: (f64, f64),
    /// Y range.
    pub y_range: (f64, f64),
    /// The series.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(90, 90, 90),
];

/// Registers a sans-serif font once; `Err` says why figures cannot carry text.
pub fn font() -> Result<(), crate::PlotError> {
    static FONT: OnceLock<Result<(), crate::PlotError>> = OnceLock::new();
    FONT.get_or_init(|| {
        let candidates = [
            std::env::var("CERAMDEM_FONT").unwrap_or_default(),
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".to_string(),
            "/usr/share/fonts/TTF/DejaVuSans.ttf".to_string(),
            "/usr/share/fonts/dejavu/DejaVuSans.ttf".to_string(),
        ];
        for path in candidates.iter().filter(|p| !p.is_empty()) {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                return register_font("sans-serif", FontStyle::Normal, bytes)
                    .map_err(|_| crate::PlotError::Font(format!("{path} is not a usable TrueType font")));
            }
        }
        Err(crate::PlotError::Font(
            "no TrueType font found: install fonts-dejavu-core or set CERAMDEM_FONT".into(),
        ))
    })
    .clone()
}

/// A picture that can be drawn on any plotters backend (SVG and PNG).
pub trait Render {
    /// Image size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws onto `root`.
    fn render<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static;
}

impl Render for Figure {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }
    fn render<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        draw(self, root)
    }
}

/// The top of the data: the largest `y + y_error` over every point of `series` (NaN
/// points skipped), at least `floor`. A figure's y range must reach it, or points beyond
/// the range are drawn clipped at its edge.
pub fn y_top(series: &[Series], floor: f64) -> f64 {
    series
        .iter()
        .flat_map(|s| s.points.iter())
        .map(|&(_, y, err)| y + err.max(0.0))
        .filter(|v| v.is_finite())
        .fold(floor, f64::max)
}

/// Writes `<stem>.svg` and `<stem>.png`; returns the files written.
pub fn write(fig: &Figure, stem: &Path) -> Result<Vec<std::path::PathBuf>, crate::PlotError> {
    write_render(fig, stem)
}

/// Writes any [`Render`] as `<stem>.svg` and `<stem>.png`; returns the files written.
pub fn write_render<R: Render>(item: &R, stem: &Path) -> Result<Vec<std::path::PathBuf>, crate::PlotError> {
    font()?;
    // Append (not replace) the extension: stems like `fig9_stress_ar0.5` contain dots.
    let with = |ext: &str| {
        let mut name = stem.as_os_str().to_owned();
        name.push(ext);
        std::path::PathBuf::from(name)
    };
    let (svg, png) = (with(".svg"), with(".png"));
    let size = item.size();
    item.render(SVGBackend::new(&svg, size).into_drawing_area())?;
    item.render(BitMapBackend::new(&png, size).into_drawing_area())?;
    Ok(vec![svg, png])
}

fn draw<DB: DrawingBackend>(
    fig: &Figure,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> Result<(), crate::PlotError>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(fig.x_range.0..fig.x_range.1, fig.y_range.0..fig.y_range.1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    // Bands first, so that every line is drawn over them.
    for s in fig.series.iter().filter(|s| s.kind == Kind::Band) {
        let c = PALETTE[s.colour % PALETTE.len()];
        let outline: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (p.0, p.1 - p.2))
            .chain(s.points.iter().rev().map(|p| (p.0, p.1 + p.2)))
            .collect();
        let drawn =
            chart.draw_series(std::iter::once(Polygon::new(outline, c.mix(0.18).filled()))).map_err(e)?;
        if !s.label.is_empty() {
            drawn
                .label(&s.label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], c.mix(0.18).filled()));
        }
    }
    for s in &fig.series {
        let c = PALETTE[s.colour % PALETTE.len()];
        match s.kind {
            Kind::Band => {}
            Kind::OpenMarks | Kind::Crosses => {
                let open = s.kind == Kind::OpenMarks;
                let drawn = chart
                    .draw_series(s.points.iter().map(|p| -> DynElement<'static, DB, (f64, f64)> {
                        if open {
                            Circle::new((p.0, p.1), 5, BLACK.stroke_width(2)).into_dyn()
                        } else {
                            Cross::new((p.0, p.1), 5, BLACK.stroke_width(2)).into_dyn()
                        }
                    }))
                    .map_err(e)?;
                if !s.label.is_empty() {
                    drawn.label(&s.label).legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                        if open {
                            Circle::new((x + 10, y), 5, BLACK.stroke_width(2)).into_dyn()
                        } else {
                            Cross::new((x + 10, y), 5, BLACK.stroke_width(2)).into_dyn()
                        }
                    });
                }
            }
            Kind::Line | Kind::ThinLine => {
                let width = if s.kind == Kind::Line { 2 } else { 1 };
                let drawn = chart
                    .draw_series(LineSeries::new(s.points.iter().map(|p| (p.0, p.1)), c.stroke_width(width)))
                    .map_err(e)?;
                if !s.label.is_empty() {
                    drawn.label(&s.label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(width))
                    });
                }
            }
            Kind::Points => {
                chart
                    .draw_series(s.points.iter().map(|p| {
                        PathElement::new(vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)], c.stroke_width(1))
                    }))
                    .map_err(e)?;
                let drawn = chart
                    .draw_series(s.points.iter().map(|p| Circle::new((p.0, p.1), 5, c.filled())))
                    .map_err(e)?;
                if !s.label.is_empty() {
                    drawn.label(&s.label).legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
                }
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Lists the files a figure wrote, or says why it was skipped, on standard error.
#[deprecated(
    since = "0.3.0",
    note = "a library does not print: match on the result, or hand it to a dem-study observer (`ObserverHandle::figure`)"
)]
pub fn report<E: std::fmt::Display>(result: Result<Vec<std::path::PathBuf>, E>) {
    use std::io::Write;
    let mut err = std::io::stderr().lock();
    // Kept for one release as it was; nothing in the workspace calls it.
    let _ = match result {
        Ok(files) => files.iter().try_for_each(|f| writeln!(err, "wrote {}", f.display())),
        Err(e) => writeln!(err, "figure skipped: {e}"),
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(points: Vec<(f64, f64, f64)>) -> Series {
        Series { label: String::new(), points, kind: Kind::Points, colour: 0 }
    }

    #[test]
    fn y_top_reaches_every_point_and_its_error_bar() {
        let s = [series(vec![(0.0, 1472.0, 0.0), (0.015, 997.0, 30.0)]), series(vec![(0.02, 1450.0, 40.0)])];
        assert_eq!(y_top(&s, 1.0), 1490.0);
        assert_eq!(y_top(&[series(vec![(0.0, f64::NAN, 0.0), (1.0, 2.0, -5.0)])], 1.0), 2.0);
        assert_eq!(y_top(&[], 100.0), 100.0);
    }
}
