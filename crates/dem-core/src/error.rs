//! Errors of the engine: invalid input (naming the field, the value and the allowed range)
//! and numerical faults found while stepping (naming the step and the particle).

use thiserror::Error;

/// Everything that can go wrong in `dem-core`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoreError {
    /// A parameter is outside its allowed range (or is NaN).
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending field, e.g. `"contact.kratio"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range in words, e.g. `"> 0"`.
        allowed: &'static str,
    },
    /// A particle or wall index does not exist.
    #[error("{what} index {index} out of range (have {len})")]
    IndexOutOfRange {
        /// What kind of object was indexed (`"particle"`, `"wall"`, `"bond"`).
        what: &'static str,
        /// The index that was given.
        index: usize,
        /// How many objects exist.
        len: usize,
    },
    /// A per-particle (or per-object) array has the wrong length.
    #[error("{what} has {len} entries, expected {expected}")]
    LengthMismatch {
        /// Which array, e.g. `"removal mask"`.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A container would exceed the capacity of its index type.
    #[error("too many {what}: at most {limit}")]
    TooMany {
        /// What is counted, e.g. `"particles"`.
        what: &'static str,
        /// The largest allowed count.
        limit: usize,
    },
    /// Two indices that must differ are equal (a bond of a particle with itself).
    #[error("bond between particle {0} and itself")]
    SelfBond(usize),
    /// An explicit time step above the critical one was requested.
    #[error("time step {dt:e} s exceeds the critical time step {critical:e} s (step {step})")]
    TimeStepTooLarge {
        /// The requested time step (s).
        dt: f64,
        /// The critical time step of the current configuration (s).
        critical: f64,
        /// The step at which the check failed.
        step: u64,
    },
    /// A position, velocity, force or rotation became NaN or infinite.
    #[error("non-finite {quantity} of particle {particle} at step {step}")]
    NonFinite {
        /// Step counter when the fault was detected.
        step: u64,
        /// Index of the first faulty particle.
        particle: usize,
        /// Which quantity went bad.
        quantity: &'static str,
    },
    /// A particle moved further in one step than the runaway limit allows.
    #[error(
        "runaway particle {particle} at step {step}: moved {displacement:e} m in one step, \
         limit {limit:e} m ({fraction} of its radius)"
    )]
    Runaway {
        /// Step counter when the fault was detected.
        step: u64,
        /// Index of the first runaway particle.
        particle: usize,
        /// Distance moved in that step (m).
        displacement: f64,
        /// The allowed displacement per step (m).
        limit: f64,
        /// Limit as a fraction of the particle radius.
        fraction: f64,
    },
    /// A wall moved further in one step than the runaway limit allows: it would pass through
    /// particles without ever touching them.
    #[error(
        "runaway wall {wall} at step {step}: moved {displacement:e} m in one step, limit {limit:e} m \
         ({fraction} of the smallest radius)"
    )]
    WallRunaway {
        /// Step counter when the fault was detected.
        step: u64,
        /// Index of the first runaway wall.
        wall: usize,
        /// Distance the wall would move in that step (m).
        displacement: f64,
        /// The allowed displacement per step (m).
        limit: f64,
        /// Limit as a fraction of the smallest particle radius.
        fraction: f64,
    },
    /// The world has no particles where some are needed (e.g. for a time step).
    #[error("the world has no particles")]
    Empty,
    /// A checkpoint could not be read or written.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// A file could not be written or read, or its content is damaged.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, CoreError>;

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::InvalidParameter { field, value, allowed: "finite and > 0" })
    }
}

/// Checks that both components of `v` are finite; the error names the bad component
/// (`fields` are the names of the x and y components).
pub(crate) fn finite_vec(fields: [&'static str; 2], v: glam::DVec2) -> Result<glam::DVec2> {
    for (field, value) in fields.into_iter().zip([v.x, v.y]) {
        if !value.is_finite() {
            return Err(CoreError::InvalidParameter { field, value, allowed: "finite" });
        }
    }
    Ok(v)
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::InvalidParameter { field, value, allowed: "finite and >= 0" })
    }
}

/// Checks that `value` lies in `[lo, hi]` (both finite).
pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(CoreError::InvalidParameter { field, value, allowed })
    }
}
