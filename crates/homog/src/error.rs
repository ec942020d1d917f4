//! Errors of the homogenisation formulas: an input outside its domain (naming the field, the
//! value and the allowed range) or a scheme evaluated where it has no physical meaning.

use thiserror::Error;

/// Everything that can go wrong in `homog`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum HomogError {
    /// A scalar input is outside its allowed range (or is NaN / infinite).
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending input, e.g. `"p"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range in words, e.g. `"finite, in [0, 1)"`.
        allowed: &'static str,
    },
    /// One pore of a pore set has an invalid semi-axis.
    #[error("invalid pores[{index}].{field} = {value:e}: allowed {allowed}")]
    InvalidPore {
        /// Position of the pore in the slice.
        index: usize,
        /// `"a"` or `"b"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// The scheme predicts a non-positive modulus at this density (the self-consistent
    /// scheme for `3p + q >= 1`): its result would be meaningless.
    #[error("{scheme} scheme is meaningless at pore density 3p + q = {density}: allowed {allowed}")]
    OutOfDomain {
        /// Name of the scheme.
        scheme: &'static str,
        /// The pore density `3p + q`.
        density: f64,
        /// Where the scheme is defined, in words.
        allowed: &'static str,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, HomogError>;
