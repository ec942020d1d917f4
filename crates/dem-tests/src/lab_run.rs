//! The common face of a lab test in progress ([`UcsRun`](crate::ucs::UcsRun),
//! [`BendRun`](crate::bending::BendRun)): one step at a time, with the events a driver
//! reacts to (sample, new peak, post-peak drop, end), serialisable for checkpoints.

use crate::error::Result;
use dem_core::{DVec2, Stepper, World};
use serde::{de::DeserializeOwned, Serialize};

/// What one step of a lab run did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Tick {
    /// A sample was recorded.
    pub sampled: bool,
    /// The sample set a new peak (stress or load).
    pub new_peak: bool,
    /// The sample is the first below the post-peak fraction of the peak (the stop rule).
    pub post_peak: bool,
    /// The run has ended.
    pub done: bool,
}

/// A lab test in progress. Its serialised form is its whole state: a run deserialised from
/// it continues bit-identically with a fresh [`Stepper`].
pub trait LabRun: Serialize + DeserializeOwned {
    /// Short name of the test kind, stored in checkpoints (`"ucs"`, `"bend"`).
    const KIND: &'static str;
    /// The world in its current state.
    fn world(&self) -> &World;
    /// Particle positions at the start of the test, the reference of displacements (m).
    fn reference(&self) -> &[DVec2];
    /// Steps taken.
    fn steps(&self) -> u64;
    /// True once the run has stopped.
    fn is_done(&self) -> bool;
    /// Advances one step (a no-op once done).
    fn step(&mut self, stepper: &mut Stepper) -> Result<Tick>;
}
