//! Crack growth you can watch: an animated GIF of a specimen's crack map growing, beside its
//! stress-strain and crack-count curves with the current point marked. One frame per chosen
//! curve sample; the map of a frame holds the cracks formed up to that sample (the crack
//! list in the order the cracks formed, cut at the sample's crack count).

use crate::gallery::{draw_panel, MapPanel};
use dem_core::Rect;
use dem_defects::Ellipse;
use dem_tests::modes::Microcrack;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Frames of an animation at most (the GIF of a full-scale run stays near a megabyte).
pub const MAX_FRAMES: usize = 48;

/// What an animation shows.
pub struct CrackGrowth<'a> {
    /// Title line (the run).
    pub title: String,
    /// Specimen rectangle before loading (m).
    pub specimen: Rect,
    /// Pores (outlined).
    pub pores: &'a [Ellipse],
    /// Every microcrack, in the order they formed.
    pub cracks: &'a [Microcrack],
    /// The curve: (axial strain, stress Pa, broken bonds so far) per sample.
    pub curve: &'a [(f64, f64, u64)],
}

/// Why an animation cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum AnimationError {
    /// The curve has fewer than two samples.
    #[error("the curve has {0} samples, at least 2 needed")]
    ShortCurve(usize),
    /// A drawing or file error.
    #[error("drawing {path}: {reason}")]
    Draw {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

/// The colours of a frame: white, black, greys of the grid and the text, the curves' and
/// the cracks' colours, and pale tints for antialiased edges.
const PALETTE: [RGBColor; 16] = [
    RGBColor(255, 255, 255),
    RGBColor(0, 0, 0),
    RGBColor(60, 60, 60),
    RGBColor(120, 120, 120),
    RGBColor(170, 170, 170),
    RGBColor(200, 200, 200),
    RGBColor(225, 225, 225),
    RGBColor(242, 242, 242),
    RGBColor(214, 39, 40),
    RGBColor(235, 150, 150),
    RGBColor(31, 119, 180),
    RGBColor(150, 190, 220),
    RGBColor(0, 130, 0),
    RGBColor(120, 0, 160),
    RGBColor(110, 80, 80),
    RGBColor(80, 90, 120),
];

/// The palette index nearest to an RGB pixel.
fn nearest_colour(px: &[u8]) -> u8 {
    let d = |c: &RGBColor| {
        let (r, g, b) = (c.0 as i32 - px[0] as i32, c.1 as i32 - px[1] as i32, c.2 as i32 - px[2] as i32);
        r * r + g * g + b * b
    };
    (0..PALETTE.len()).min_by_key(|&k| d(&PALETTE[k])).unwrap_or(0) as u8
}

const MAP_WIDTH: u32 = 260;
const WIDTH: u32 = 900;
const HEIGHT: u32 = 600;

impl CrackGrowth<'_> {
    /// The curve samples that become frames: from a little (at least a sample) before the first crack to the
    /// end, evenly, at most [`MAX_FRAMES`]; the last sample always.
    pub fn frames(&self) -> Vec<usize> {
        let n = self.curve.len();
        if n == 0 {
            return Vec::new();
        }
        let first = self.curve.iter().position(|p| p.2 > 0).unwrap_or(0);
        let start = first.saturating_sub((first / 4).max(1));
        let span = n - start;
        let count = span.min(MAX_FRAMES);
        let mut out: Vec<usize> = (0..count).map(|k| start + (k * (span - 1)) / (count - 1).max(1)).collect();
        out.dedup();
        out
    }

    /// Writes the animated GIF, `frame_ms` per frame (the last held for a second and a half
    /// more), looping. Frames are drawn in RGB and mapped to the nearest colour of a fixed
    /// palette: a few flat colours compress far better than a per-frame quantisation.
    pub fn write_gif(&self, path: &Path, frame_ms: u32) -> Result<(), AnimationError> {
        if self.curve.len() < 2 {
            return Err(AnimationError::ShortCurve(self.curve.len()));
        }
        let draw_err = |reason: String| AnimationError::Draw { path: path.display().to_string(), reason };
        crate::plot::font().map_err(|e| draw_err(e.to_string()))?;
        let mut order: Vec<&Microcrack> = self.cracks.iter().collect();
        order.sort_by_key(|c| c.step);
        let shown: Vec<Microcrack> = order.into_iter().cloned().collect();
        let file = std::fs::File::create(path).map_err(|e| draw_err(e.to_string()))?;
        let palette: Vec<u8> = PALETTE.iter().flat_map(|c| [c.0, c.1, c.2]).collect();
        let mut encoder =
            gif::Encoder::new(std::io::BufWriter::new(file), WIDTH as u16, HEIGHT as u16, &palette)
                .map_err(|e| draw_err(e.to_string()))?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(|e| draw_err(e.to_string()))?;
        let frames = self.frames();
        let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        let mut nearest = std::collections::HashMap::new();
        for (k, &i) in frames.iter().enumerate() {
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (WIDTH, HEIGHT)).into_drawing_area();
                self.frame(&root, &shown, i).map_err(|e| draw_err(e.to_string()))?;
                root.present().map_err(|e| draw_err(e.to_string()))?;
            }
            let indices: Vec<u8> = rgb
                .chunks_exact(3)
                .map(|px| *nearest.entry([px[0], px[1], px[2]]).or_insert_with(|| nearest_colour(px)))
                .collect();
            let last = k + 1 == frames.len();
            let ms = if last { frame_ms + 1500 } else { frame_ms };
            let frame = gif::Frame {
                width: WIDTH as u16,
                height: HEIGHT as u16,
                delay: (ms / 10).min(u16::MAX as u32) as u16,
                buffer: std::borrow::Cow::Owned(indices),
                ..gif::Frame::default()
            };
            encoder.write_frame(&frame).map_err(|e| draw_err(e.to_string()))?;
        }
        Ok(())
    }

    /// Draws the frame of curve sample `i`.
    fn frame<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        cracks: &[Microcrack],
        i: usize,
    ) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (strain, stress, count) = self.curve[i];
        let font = |size: u32| ("sans-serif", size).into_font();
        root.draw(&Text::new(self.title.clone(), (14, 10), font(18))).map_err(e)?;
        root.draw(&Text::new(
            format!("strain {:.3} %   stress {:.0} MPa   {count} broken bonds", strain * 100.0, stress / 1e6),
            (14, 34),
            font(15),
        ))
        .map_err(e)?;
        let aspect = self.specimen.height() / self.specimen.width();
        let map_height = ((MAP_WIDTH as f64 * aspect).round() as u32).min(HEIGHT - 80);
        let map_width = (map_height as f64 / aspect).round() as u32;
        let map = root.clone().shrink((20, 64), (map_width, map_height));
        let upto = (count as usize).min(cracks.len());
        let panel = MapPanel {
            specimen: self.specimen,
            pores: self.pores,
            cracks: &cracks[..upto],
            label: None,
            bands: None,
        };
        draw_panel(&panel, &map)?;
        let right = root.clone().shrink((map_width + 50, 56), (WIDTH - map_width - 60, HEIGHT - 60));
        let (top, bottom) = right.split_vertically((HEIGHT - 60) / 2);
        let emax = self.curve.iter().map(|p| p.0).fold(1e-6, f64::max) * 100.0 * 1.05;
        let smax = self.curve.iter().map(|p| p.1).fold(1.0, f64::max) / 1e6 * 1.1;
        let cmax = self.curve.iter().map(|p| p.2 as f64).fold(1.0, f64::max) * 1.1;
        for (area, ymax, y_label, value) in [
            (&top, smax, "stress (MPa)", (|p: &(f64, f64, u64)| p.1 / 1e6) as fn(&(f64, f64, u64)) -> f64),
            (&bottom, cmax, "broken bonds", |p: &(f64, f64, u64)| p.2 as f64),
        ] {
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .x_label_area_size(36)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..emax, 0.0..ymax)
                .map_err(e)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE)
                .x_desc("axial strain (%)")
                .y_desc(y_label)
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .draw()
                .map_err(e)?;
            let line = |upto: usize, colour: RGBColor, width: u32| {
                LineSeries::new(
                    self.curve[..upto].iter().map(|p| (p.0 * 100.0, value(p))),
                    colour.stroke_width(width),
                )
            };
            chart.draw_series(line(self.curve.len(), RGBColor(200, 200, 200), 1)).map_err(e)?;
            chart.draw_series(line(i + 1, RGBColor(31, 119, 180), 2)).map_err(e)?;
            let now = (strain * 100.0, value(&self.curve[i]));
            chart.draw_series([Circle::new(now, 5, RGBColor(214, 39, 40).filled())]).map_err(e)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dem_core::{BreakMode, DVec2};

    fn growth(curve: &[(f64, f64, u64)]) -> CrackGrowth<'_> {
        CrackGrowth {
            title: "test".into(),
            specimen: Rect::new(DVec2::ZERO, DVec2::new(2e-3, 4e-3)),
            pores: &[],
            cracks: &[],
            curve,
        }
    }

    #[test]
    fn frames_start_before_the_first_crack_end_at_the_last_sample_and_are_capped() {
        let curve: Vec<(f64, f64, u64)> =
            (0..120).map(|i| (i as f64 * 1e-5, 1e7 * i as f64, i.max(80) - 80)).collect();
        let g = growth(&curve);
        let f = g.frames();
        assert!(f.len() <= MAX_FRAMES, "{}", f.len());
        assert_eq!(*f.last().unwrap(), 119);
        // The first crack is at sample 81; frames begin a quarter of that earlier.
        assert_eq!(f[0], 81 - 81 / 4);
        assert!(f.windows(2).all(|w| w[0] < w[1]));
        let short: Vec<(f64, f64, u64)> = (0..5).map(|i| (i as f64, 1.0, i)).collect();
        assert_eq!(growth(&short).frames(), vec![0, 1, 2, 3, 4]);
    }

    /// The delay (centiseconds) of every image of a GIF, by walking its blocks (GIF89a
    /// specification): each image follows a graphic control extension.
    fn gif_delays(b: &[u8]) -> Vec<u16> {
        let table = |flags: u8| if flags & 0x80 != 0 { 3 << ((flags & 7) + 1) } else { 0 };
        let skip_sub_blocks = |mut i: usize| {
            while b[i] != 0 {
                i += b[i] as usize + 1;
            }
            i + 1
        };
        let mut i = 13 + table(b[10]);
        let (mut delays, mut pending) = (Vec::new(), None);
        loop {
            match b[i] {
                0x21 => {
                    if b[i + 1] == 0xf9 {
                        pending = Some(u16::from_le_bytes([b[i + 4], b[i + 5]]));
                    }
                    i = skip_sub_blocks(i + 2);
                }
                0x2c => {
                    delays.push(pending.take().expect("an image without its control extension"));
                    i = skip_sub_blocks(i + 10 + table(b[i + 9]) + 1);
                }
                0x3b => return delays,
                other => panic!("unexpected GIF block 0x{other:02x} at {i}"),
            }
        }
    }

    #[test]
    fn a_gif_is_written_with_one_image_per_frame() {
        if crate::plot::font().is_err() {
            return;
        }
        let cracks: Vec<Microcrack> = (0..40)
            .map(|k| Microcrack {
                midpoint: DVec2::new(1e-3, 1e-4 * k as f64),
                orientation: 1.5,
                length: 2e-5,
                mode: BreakMode::Tensile,
                step: k,
            })
            .collect();
        let curve: Vec<(f64, f64, u64)> = (0..20).map(|i| (i as f64 * 1e-4, 1e8 * i as f64, 2 * i)).collect();
        let g = CrackGrowth { cracks: &cracks, ..growth(&curve) };
        let path = std::env::temp_dir().join(format!("dem-plot-anim-{}.gif", std::process::id()));
        g.write_gif(&path, 200).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(&bytes[..6], b"GIF89a");
        // One image per frame, 0.2 s each, the last held 1.5 s more.
        let delays = gif_delays(&bytes);
        assert_eq!(delays.len(), g.frames().len());
        assert!(delays[..delays.len() - 1].iter().all(|&d| d == 20), "{delays:?}");
        assert_eq!(*delays.last().unwrap(), 170);
        assert!(growth(&curve[..1]).write_gif(&path, 100).is_err());
    }
}
