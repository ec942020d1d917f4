//! # dem-tests
//!
//! Virtual laboratory tests on bonded-particle specimens packed by `dem-pack`: uniaxial
//! compression between rigid platens ([`ucs`]), with the measurements of the paper
//! (stress-strain and crack-count curves, Young's modulus, Poisson's ratio, compressive
//! strength, crack-initiation stress) and three-point bending / SENB ([`bending`]) with the
//! bending strength and the ASTM E399 fracture toughness.
//!
//! ```
//! use dem_pack::{pack, PackSpec};
//! use dem_tests::ucs::{run_ucs, ModulusWindow, StopRule, UcsConfig};
//!
//! // A coarse 0.5 x 1 mm specimen, loaded elastically to 0.05 % strain.
//! let spec = PackSpec { width: 0.5e-3, height: 1e-3, resolution: 4.0, ..PackSpec::default() };
//! let specimen = pack(&spec)?;
//! let cfg = UcsConfig {
//!     stop: StopRule::Strain(5e-4),
//!     modulus_window: ModulusWindow::Strain(2e-4, 5e-4),
//!     ramp_steps: 200,
//!     sample_every: 20,
//!     ..UcsConfig::default()
//! };
//! let r = run_ucs(&specimen, &cfg)?;
//! let e = r.properties.youngs_modulus.unwrap();
//! assert!(e > 1e11 && e < 1e12, "E = {e:e} Pa");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod bending;
pub mod brazilian;
pub mod calibrate;
pub mod displacement;
pub mod elastic;
pub mod error;
pub mod fit;
pub mod lab_run;
pub mod loading;
pub mod modes;
pub mod servo;
pub mod session;
pub mod specimen;
pub mod stages;
pub mod tension;
pub mod ucs;

pub use error::{LabError, Result};
pub use lab_run::{LabRun, Tick};
pub use session::{Session, SessionOptions};
