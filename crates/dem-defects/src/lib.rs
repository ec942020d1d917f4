//! # dem-defects
//!
//! Random elliptical pores carved into bonded-particle specimens (to be filled by the
//! `[defects]` issue).
