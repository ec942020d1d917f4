//! A grid of failure-mode shares: rows (configurations, say) against columns (specimen
//! settings), each cell a bar split into the shares of runs read A, B, C and undetermined,
//! framed where the caller says the reading agrees with the paper. For comparing many
//! configurations over the same settings, where a table of counts is slow to scan.

use crate::plot::Render;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Bar colours of the letters A, B, C and undetermined.
pub const LETTER_COLOURS: [RGBColor; 4] =
    [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(214, 39, 40), RGBColor(190, 190, 190)];

/// One cell: runs per letter and whether it is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModeCell {
    /// Runs read A, B, C and undetermined.
    pub counts: [usize; 4],
    /// Drawn with a thick frame (the caller's test: the commonest letter is the paper's).
    pub framed: bool,
}

/// Rows against columns of mode shares; `cells` row by row, `None` for a setting a row
/// does not have.
#[derive(Debug, Clone)]
pub struct ModeGrid {
    /// Title line.
    pub title: String,
    /// Row labels (left), one line each.
    pub rows: Vec<String>,
    /// Column labels (top); a `\n` splits a label into two lines.
    pub columns: Vec<String>,
    /// `rows.len() * columns.len()` cells.
    pub cells: Vec<Option<ModeCell>>,
    /// A line under the legend.
    pub footer: String,
}

const LEFT: u32 = 330;
const TOP: u32 = 84;
const CELL_W: u32 = 112;
const CELL_H: u32 = 30;
const GAP: u32 = 6;
const BOTTOM: u32 = 70;

impl ModeGrid {
    /// The grid's shape is consistent: one cell per row and column.
    pub fn check(&self) -> Result<(), crate::PlotError> {
        let want = self.rows.len() * self.columns.len();
        if self.cells.len() != want {
            return Err(crate::PlotError::Input {
                field: "cells",
                value: self.cells.len().to_string(),
                allowed: format!(
                    "rows x columns = {} x {} = {want} cells",
                    self.rows.len(),
                    self.columns.len()
                ),
            });
        }
        Ok(())
    }
}

fn e<E: std::error::Error + Send + Sync>(x: DrawingAreaErrorKind<E>) -> String {
    x.to_string()
}

impl Render for ModeGrid {
    fn size(&self) -> (u32, u32) {
        let w = LEFT + (CELL_W + GAP) * self.columns.len() as u32 + GAP;
        (w.max(760), TOP + (CELL_H + GAP) * self.rows.len() as u32 + BOTTOM)
    }

    fn render<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), crate::PlotError>
    where
        DB::ErrorType: 'static,
    {
        self.check()?;
        root.fill(&WHITE).map_err(e)?;
        let font = |size: u32| ("sans-serif", size).into_font();
        root.draw(&Text::new(self.title.clone(), (14, 12), font(20))).map_err(e)?;
        for (j, c) in self.columns.iter().enumerate() {
            let x = (LEFT + j as u32 * (CELL_W + GAP)) as i32;
            for (k, line) in c.split('\n').enumerate() {
                root.draw(&Text::new(line.to_string(), (x + 2, TOP as i32 - 40 + 17 * k as i32), font(14)))
                    .map_err(e)?;
            }
        }
        let n = self.columns.len();
        for (i, r) in self.rows.iter().enumerate() {
            let y = (TOP + i as u32 * (CELL_H + GAP)) as i32;
            root.draw(&Text::new(r.clone(), (10, y + CELL_H as i32 / 2 - 8), font(14))).map_err(e)?;
            for j in 0..n {
                let Some(cell) = self.cells[i * n + j] else { continue };
                let x = (LEFT + j as u32 * (CELL_W + GAP)) as i32;
                draw_cell(&root, cell, x, y)?;
            }
        }
        // Legend: the letters' colours and what the frame means.
        let ly = (TOP + self.rows.len() as u32 * (CELL_H + GAP)) as i32 + 10;
        let names = ["A brittle fracture", "B tensile-shear mix", "C axial splitting", "undetermined"];
        let mut x = 14;
        for (colour, name) in LETTER_COLOURS.iter().zip(names) {
            root.draw(&Rectangle::new([(x, ly), (x + 16, ly + 14)], colour.filled())).map_err(e)?;
            root.draw(&Text::new(name, (x + 22, ly), font(14))).map_err(e)?;
            x += 36 + 9 * name.len() as i32;
        }
        root.draw(&frame_path(x, ly - 2, 26, 18, BLACK.stroke_width(3))).map_err(e)?;
        root.draw(&Text::new("the paper's mode is the commonest", (x + 34, ly), font(14))).map_err(e)?;
        root.draw(&Text::new(self.footer.clone(), (14, ly + 28), font(13))).map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }
}

/// One cell at pixel `(x, y)`: the stacked bar, its counts as text, the frame.
fn draw_cell<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    cell: ModeCell,
    x: i32,
    y: i32,
) -> Result<(), crate::PlotError>
where
    DB::ErrorType: 'static,
{
    let (w, h) = (CELL_W as i32, CELL_H as i32);
    let total: usize = cell.counts.iter().sum();
    if total > 0 {
        let mut left = x;
        let mut seen = 0;
        for (k, &c) in cell.counts.iter().enumerate() {
            if c == 0 {
                continue;
            }
            seen += c;
            // Edges from the cumulative count, so the segments tile the bar without gaps.
            let right = x + (w as f64 * seen as f64 / total as f64).round() as i32;
            root.draw(&Rectangle::new([(left, y), (right, y + h)], LETTER_COLOURS[k].filled())).map_err(e)?;
            if right - left >= 12 {
                let text =
                    Text::new(c.to_string(), ((left + right) / 2 - 4, y + h / 2 - 8), ("sans-serif", 15));
                root.draw(&text).map_err(e)?;
            }
            left = right;
        }
    }
    let frame = if cell.framed { BLACK.stroke_width(3) } else { RGBColor(150, 150, 150).stroke_width(1) };
    root.draw(&frame_path(x, y, w, h, frame)).map_err(e)?;
    Ok(())
}

/// A rectangle's outline as a path: the SVG backend draws a rectangle's stroke one pixel wide.
fn frame_path(x: i32, y: i32, w: i32, h: i32, style: ShapeStyle) -> PathElement<(i32, i32)> {
    PathElement::new(vec![(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)], style)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> ModeGrid {
        let cell = |counts, framed| Some(ModeCell { counts, framed });
        ModeGrid {
            title: "t".into(),
            rows: vec!["today".into(), "other".into()],
            columns: vec!["intact\n(A)".into(), "n10 (A)".into(), "n40 (C)".into()],
            cells: vec![
                cell([5, 0, 0, 0], true),
                cell([2, 2, 1, 0], false),
                cell([0, 1, 4, 0], true),
                cell([1, 1, 1, 2], false),
                None,
                cell([0, 0, 0, 0], false),
            ],
            footer: "f".into(),
        }
    }

    #[test]
    fn a_grid_frames_the_cells_it_is_told_to_and_labels_rows_and_columns() {
        if crate::plot::font().is_err() {
            eprintln!("no font: skipped");
            return;
        }
        let dir = std::env::temp_dir().join(format!("dem-plot-grid-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = crate::plot::write_render(&grid(), &dir.join("g")).unwrap();
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        // Two framed cells and the legend's frame have the thick stroke.
        assert_eq!(svg.matches("stroke-width=\"3\"").count(), 3, "{svg}");
        for label in ["today", "other", "intact", "(A)", "n40 (C)", "undetermined"] {
            assert!(svg.contains(label), "{label}");
        }
        // Segments: 1 + 3 + 2 + 4 (the empty cell and the missing one have none), each a
        // filled rectangle in a letter colour.
        let filled = LETTER_COLOURS
            .iter()
            .map(|c| svg.matches(&format!("fill=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2)).count())
            .sum::<usize>();
        assert_eq!(filled, 10 + 4, "segments plus the legend's four swatches");
        assert!(std::fs::metadata(&files[1]).unwrap().len() > 1000);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_grid_with_the_wrong_number_of_cells_is_refused_naming_the_shape() {
        let mut g = grid();
        g.cells.pop();
        let err = g.check().unwrap_err().to_string();
        assert!(err.contains("cells = 5") && err.contains("2 x 3 = 6"), "{err}");
    }
}
