//! Errors of pore generation and carving: an input outside its range (naming the field, the
//! value and the allowed range), a placement that ran out of tries, or an engine error.

use dem_core::CoreError;
use thiserror::Error;

/// Everything that can go wrong in `dem-defects`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DefectError {
    /// A parameter is outside its allowed range (or is NaN / infinite).
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending field, e.g. `"spec.aspect_ratio"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range in words, e.g. `"finite, in (0, 1]"`.
        allowed: &'static str,
    },
    /// Random placement stopped: one pore found no admissible position.
    #[error(
        "placement stopped after {placed} of {requested} pores: pore {placed} found no admissible \
         position in {tries} tries ({boundary_rejections} candidates violated the boundary policy, \
         {overlap_rejections} came closer than {min_gap:e} m to an already placed pore)"
    )]
    PlacementFailed {
        /// How many pores were placed before the failure.
        placed: usize,
        /// How many pores were requested.
        requested: usize,
        /// Tries spent on the failing pore (the configured limit).
        tries: u32,
        /// Candidates of the failing pore rejected by the boundary policy.
        boundary_rejections: u64,
        /// Candidates of the failing pore rejected by the overlap policy.
        overlap_rejections: u64,
        /// The overlap policy's minimum gap (m), 0 when overlaps are allowed.
        min_gap: f64,
    },
    /// A pore cannot lie fully inside the placement region whatever its position and angle.
    #[error(
        "a pore of semi-minor axis {semi_minor:e} m cannot lie fully inside a {width:e} m x {height:e} m \
         region: needs 2 b <= min(width, height)"
    )]
    PoreDoesNotFit {
        /// Semi-minor axis `b` of the pore (m).
        semi_minor: f64,
        /// Width of the region (m).
        width: f64,
        /// Height of the region (m).
        height: f64,
    },
    /// An error of the DEM engine.
    #[error(transparent)]
    Core(#[from] CoreError),
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, DefectError>;

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DefectError::InvalidParameter { field, value, allowed: "finite, > 0" })
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(DefectError::InvalidParameter { field, value, allowed: "finite, >= 0" })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DefectError::InvalidParameter { field, value, allowed: "finite" })
    }
}
