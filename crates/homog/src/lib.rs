//! # homog
//!
//! Effective elastic moduli of porous solids (to be filled by the `[defects]` issue).
