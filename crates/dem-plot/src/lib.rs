//! # dem-plot
//!
//! The figures of ceramdem's studies and lab runs: scatter series with error bars and theory
//! curves ([`plot`]), crack maps and rose diagrams of a failed specimen ([`crackmap`]), each
//! written as SVG and PNG with plotters; galleries of maps ([`gallery`]) and animated crack
//! growth ([`animation`], GIF), grids of failure-mode shares ([`mode_grid`]). Drawing only:
//! the numbers come from the caller.

pub mod animation;
pub mod crackmap;
pub mod error;
pub mod gallery;
pub mod mode_grid;
pub mod plot;

pub use crackmap::{CrackMap, RoseDiagram};
pub use error::PlotError;
pub use mode_grid::{ModeCell, ModeGrid};
#[allow(deprecated)]
pub use plot::report;
pub use plot::{write, write_render, y_top, Figure, Kind, Render, Series};
