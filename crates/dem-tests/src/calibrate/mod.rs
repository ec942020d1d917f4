//! Automatic calibration of micro-parameters against macro-property targets (the paper
//! calibrated by trial and error, section 2.2): free variables with bounds ([`params`]),
//! targets with tolerances ([`targets`]) and a bounded Levenberg-Marquardt / Broyden search
//! started from the model's scaling laws ([`solver`]). Measuring a material is the caller's
//! business (the `cargo xtask calibrate` driver runs the lab tests, seed-averaged and cached).

pub mod params;
pub mod solver;
pub mod targets;

pub use params::{FreeVariable, MicroParam};
pub use solver::{calibrate, CalibrationReport, CalibrationStatus, Evaluation, EvaluationKind, Problem};
pub use targets::{targets_from_specs, LabTest, MacroProperty, Target, TargetSpec};
