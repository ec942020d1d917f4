//! # dem-plot
//!
//! The figures of ceramdem's studies and lab runs: scatter series with error bars and theory
//! curves ([`plot`]), crack maps and rose diagrams of a failed specimen ([`crackmap`]), each
//! written as SVG and PNG with plotters; galleries of maps ([`gallery`]) and animated crack
//! growth ([`animation`], GIF). Drawing only: the numbers come from the caller.

pub mod animation;
pub mod crackmap;
pub mod error;
pub mod gallery;
pub mod plot;

pub use crackmap::{CrackMap, RoseDiagram};
pub use error::PlotError;
#[allow(deprecated)]
pub use plot::report;
pub use plot::{write, write_render, y_top, Figure, Kind, Render, Series};
