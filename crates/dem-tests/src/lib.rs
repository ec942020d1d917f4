//! # dem-tests
//!
//! Virtual laboratory tests on bonded-particle specimens (to be filled by the `[lab]` issue).
