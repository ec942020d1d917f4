//! Errors of specimen genesis: invalid requests name the field, value and allowed range;
//! stages that cannot reach their goal say why they stopped.

use thiserror::Error;

/// Everything that can go wrong while packing a specimen.
#[derive(Debug, Error)]
pub enum PackError {
    /// A request parameter is outside its allowed range.
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range in words.
        allowed: String,
    },
    /// Random placement could not fit every particle.
    #[error("placement stopped after placing {placed} of {total} particles: {reason}")]
    Placement {
        /// Particles placed.
        placed: usize,
        /// Particles requested.
        total: usize,
        /// Why it stopped.
        reason: String,
    },
    /// The engine reported an error during a genesis stage.
    #[error("genesis stage {stage}: {source}")]
    Engine {
        /// The stage that failed.
        stage: &'static str,
        /// The engine error.
        source: dem_core::CoreError,
    },
    /// An assembly file could not be read or written.
    #[error("assembly file {path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, PackError>;

pub(crate) fn engine(stage: &'static str) -> impl Fn(dem_core::CoreError) -> PackError {
    move |source| PackError::Engine { stage, source }
}
