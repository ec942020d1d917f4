//! Stepping from Python: how long the GIL is released at a time (signals are checked between
//! chunks), and the microcrack modes as Python strings.

use dem_core::{BreakEvent, BreakMode};
use std::time::Duration;

/// Longest stretch of stepping between two checks for signals (Ctrl-C).
pub(crate) const STEP_CHUNK: Duration = Duration::from_millis(20);

/// The failure modes of microcracks as str.
pub(crate) fn crack_modes(cracks: &[BreakEvent]) -> Vec<&'static str> {
    cracks
        .iter()
        .map(|c| match c.mode {
            BreakMode::Tensile => "tensile",
            BreakMode::Shear => "shear",
        })
        .collect()
}
