//! Why a figure was not drawn: no usable font for its text, or a drawing or file error.

use thiserror::Error;

/// A figure that could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// No TrueType font for the text (set `CERAMDEM_FONT`).
    #[error("{0}")]
    Font(String),
    /// The drawing backend or the file failed.
    #[error("{0}")]
    Draw(String),
    /// What the caller asked to draw is inconsistent: the field, its value and what it may be.
    #[error("{field} = {value}: {allowed}")]
    Input {
        /// The field.
        field: &'static str,
        /// Its value.
        value: String,
        /// What it may be.
        allowed: String,
    },
}

impl From<String> for PlotError {
    fn from(message: String) -> Self {
        PlotError::Draw(message)
    }
}

impl From<&str> for PlotError {
    fn from(message: &str) -> Self {
        PlotError::Draw(message.to_string())
    }
}

/// For callers whose errors are messages.
impl From<PlotError> for String {
    fn from(e: PlotError) -> String {
        e.to_string()
    }
}
