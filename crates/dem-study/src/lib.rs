//! # dem-study
//!
//! The paper's studies as a library: typed study files ([`spec`], [`catalogue`]), the one
//! specimen recipe (material + genesis + seed -> pack -> place pores -> carve:
//! [`recipe`], with [`specimen_material`], [`specimens`] and [`pores`]), the run cache with fingerprints and
//! committed records ([`runner`], [`records`], [`fingerprint`]), shards and Slurm arrays, and
//! one driver per study kind ([`strength`], [`failure`], [`modulus`], [`table1`],
//! [`table4`]). `cargo xtask study` is a thin command line over it; another program can run
//! a study with [`catalogue::run_named`] and a [`StudyOptions`].

pub mod calibration;
pub mod catalogue;
pub mod cost;
pub mod crack_list;
pub mod current;
pub mod curves;
pub mod docs;
pub mod envelope;
pub mod envelope_fit;
pub mod error;
pub mod events;
pub mod failure;
pub mod fingerprint;
pub mod growth;
pub mod input;
mod json_path;
pub mod lab;
pub mod lab_plus;
pub mod material;
pub mod mode_shift;
pub mod modulus;
pub mod options;
pub mod pores;
pub mod provenance;
pub mod recipe;
pub mod records;
pub mod resolution;
pub mod run_file;
pub mod runner;
#[cfg(test)]
mod runner_tests;
pub mod sensitivity;
pub mod shard;
pub mod slurm;
pub mod spec;
#[cfg(test)]
mod spec_props;
pub mod specimen_material;
pub mod specimens;
pub mod stats;
pub mod strength;
pub mod strength_run;
pub mod table1;
pub mod table4;
pub mod test_kind;
pub mod trend_table;
pub mod trends;

pub use options::{StudyOptions, VtkRequest};
pub use recipe::{PoreRecipe, Specimen, SpecimenRecipe};
pub use specimen_material::SpecimenMaterial;

use std::path::PathBuf;

/// The environment variable that names the data root (the folder holding `studies/`) in
/// place of the checkout the crate was built in.
pub const DATA_ROOT_VAR: &str = "CERAMDEM_ROOT";

/// Where `studies/` and the committed records live: the folder named by
/// [`DATA_ROOT_VAR`] when it is set and not empty, else the workspace checkout this crate
/// was built in.
pub fn project_root() -> PathBuf {
    match std::env::var_os(DATA_ROOT_VAR).filter(|v| !v.is_empty()) {
        Some(root) => PathBuf::from(root),
        None => checkout_root(),
    }
}

/// The workspace checkout this crate was built in.
pub fn checkout_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .and_then(|p| p.parent())
        .expect("dem-study lives in crates/ of the workspace")
        .to_path_buf()
}

/// When this process started: the first call fixes it (the command line calls it first
/// thing), later calls return the same instant.
pub fn started() -> std::time::Instant {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    *START.get_or_init(std::time::Instant::now)
}

/// The result of the study entry points.
pub type CmdResult = Result<(), StudyError>;

pub use error::{StudyError, StudyResult};
