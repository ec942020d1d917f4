//! # dem-pack
//!
//! Dense polydisperse bonded specimens for `dem-core` (to be filled by the `[pack]` issue).
