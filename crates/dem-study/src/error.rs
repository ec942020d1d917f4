//! The errors of the study layer: typed, naming the field, value and allowed range of bad
//! input, the run or study they concern, and carrying the error of the layer below
//! (a lab test, the packer, the pores, the engine) as their source. They name no command-line
//! flag: `xtask` says which flag sets what.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in a study.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A setting is outside its allowed range.
    #[error("{field} = {value}: allowed {allowed}")]
    Invalid {
        /// The setting (a field of a study file, or an option).
        field: String,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// An option of [`crate::StudyOptions`] or [`crate::slurm::SlurmOptions`] is out of its
    /// range or does not fit the study; `option` is the field's name (a command line maps it
    /// to its flag).
    #[error("option {option} = {value}: {allowed}")]
    InvalidOption {
        /// The option's field name.
        option: &'static str,
        /// The value given.
        value: String,
        /// What is allowed, or why it does not fit.
        allowed: String,
    },
    /// A study file has problems; every one is listed.
    #[error("{}: {}", file.display(), problems.join("; "))]
    StudyFile {
        /// The file.
        file: PathBuf,
        /// Each problem, with its field, value and allowed range.
        problems: Vec<String>,
    },
    /// No study of that name.
    #[error("unknown study '{name}'; available: {}", known.join(", "))]
    UnknownStudy {
        /// The name asked for.
        name: String,
        /// The studies there are.
        known: Vec<String>,
    },
    /// No run of that id in the study.
    #[error("no run {id:?} in study {study} at scale {scale}; its {} runs include {}", known.len(), known.iter().take(8).cloned().collect::<Vec<_>>().join(", "))]
    UnknownRun {
        /// The id asked for.
        id: String,
        /// The study.
        study: String,
        /// The scale.
        scale: String,
        /// The ids of its runs, sorted.
        known: Vec<String>,
    },
    /// A committed record of version 1 keeps no crack list.
    #[error(
        "run {run} of study {study} (scale {scale}) keeps no crack list: its record predates record \
         version 2; recompute it with record upgrading (`StudyOptions::upgrade_records`)"
    )]
    NoCrackList {
        /// The run (its id and words).
        run: String,
        /// The study.
        study: String,
        /// The scale.
        scale: String,
    },
    /// A lab test failed.
    #[error(transparent)]
    Lab(#[from] dem_tests::LabError),
    /// Packing a specimen failed.
    #[error(transparent)]
    Pack(#[from] dem_pack::PackError),
    /// Pores could not be drawn or carved.
    #[error(transparent)]
    Defects(#[from] dem_defects::DefectError),
    /// The engine stopped with an error.
    #[error(transparent)]
    Core(#[from] dem_core::CoreError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] dem_plot::PlotError),
    /// JSON could not be written or read.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// Any other failure, in words (a run that failed, a file that could not be written).
    #[error("{0}")]
    Failed(String),
}

impl StudyError {
    /// An [`StudyError::InvalidOption`].
    pub fn option(option: &'static str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        StudyError::InvalidOption { option, value: value.to_string(), allowed: allowed.into() }
    }
}

impl From<String> for StudyError {
    fn from(message: String) -> Self {
        StudyError::Failed(message)
    }
}

impl From<&str> for StudyError {
    fn from(message: &str) -> Self {
        StudyError::Failed(message.to_string())
    }
}

/// For callers whose errors are messages (a command line): the error in words.
impl From<StudyError> for String {
    fn from(e: StudyError) -> String {
        e.to_string()
    }
}

/// The result of the study layer.
pub type StudyResult<T> = Result<T, StudyError>;
