//! Errors of the static solve: bad options (field, value, allowed range) and systems that
//! have no unique equilibrium (a floating particle, an unconstrained body, a mechanism).

use thiserror::Error;

/// Everything that can go wrong in `dem-static`.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum StaticError {
    /// An option or a load is outside its allowed range (or is NaN).
    #[error("invalid {field} = {value:e}: allowed {allowed}")]
    InvalidParameter {
        /// Name of the offending field, e.g. `"load_steps"`.
        field: &'static str,
        /// The value that was given.
        value: f64,
        /// The allowed range in words.
        allowed: &'static str,
    },
    /// A load names a particle or wall that does not exist, or a per-wall list has the
    /// wrong length.
    #[error("{what} {index} out of range (have {len})")]
    IndexOutOfRange {
        /// What was indexed (`"particle"`, `"wall"`).
        what: &'static str,
        /// The index given.
        index: usize,
        /// How many exist.
        len: usize,
    },
    /// Particles with a free degree of freedom that no bond, contact or fixity holds.
    #[error(
        "{count} particle(s) float (no bond or contact holds their {dof}): {first:?}{more}; \
         remove them or fix those degrees of freedom",
        more = if *count > first.len() { ", ..." } else { "" }
    )]
    FloatingParticles {
        /// How many particles float.
        count: usize,
        /// The first of them (at most 10 indices).
        first: Vec<usize>,
        /// Which degree of freedom is free (`"translation"`, `"rotation"`).
        dof: &'static str,
    },
    /// A connected body whose rigid motion nothing resists (no wall contact or fixity
    /// against it).
    #[error(
        "a body of {count} particle(s) (first {first:?}) can move as a rigid body ({motion}): \
         no wall contact or fixed degree of freedom resists it"
    )]
    RigidBodyMotion {
        /// Particles in the body.
        count: usize,
        /// The first of them (at most 10 indices).
        first: Vec<usize>,
        /// The unresisted motion, e.g. `"x translation"`.
        motion: &'static str,
    },
    /// The stiffness matrix is not positive definite: an internal mechanism that the
    /// checks per particle and per body did not find.
    #[error(
        "the stiffness matrix is not positive definite (pivot {pivot} of {dofs} free degrees of \
         freedom, load step {step}): the network has a mechanism"
    )]
    Singular {
        /// Position of the failed pivot in the solver's elimination order.
        pivot: usize,
        /// Free degrees of freedom.
        dofs: usize,
        /// Load step (1-based).
        step: usize,
    },
    /// A displacement was prescribed for a degree of freedom that is not held.
    #[error("a displacement is prescribed for the {dof} of particle {particle}, which is not held")]
    NotHeld {
        /// Particle index.
        particle: usize,
        /// `"x"`, `"y"` or `"rotation"`.
        dof: &'static str,
    },
    /// The contact active set did not settle.
    #[error(
        "the contact states did not settle in load step {step} after {iterations} iterations \
         ({changing} contacts still changing state; with none, the sliding forces were still \
         changing); use more load steps or a larger StaticOptions::max_iterations"
    )]
    ActiveSetNotConverged {
        /// Load step (1-based).
        step: usize,
        /// Iterations done.
        iterations: usize,
        /// Contacts whose state changed in the last iteration.
        changing: usize,
    },
    /// The solution is not finite.
    #[error("the solution of load step {step} is not finite (NaN or infinite displacement)")]
    NotFinite {
        /// Load step (1-based).
        step: usize,
    },
    /// The sparse solver failed for a reason other than a pivot (e.g. out of memory).
    #[error("sparse solver: {0}")]
    Solver(String),
}

/// Result of this crate.
pub type Result<T> = std::result::Result<T, StaticError>;
