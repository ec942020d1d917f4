//! Failure-mode analysis of a finished compression test: microcracks (broken bonds) are
//! clustered into macrocracks, each fitted with a principal axis, and the specimen is
//! classified into the paper's three failure modes (Sec. 4.1, Table 5) by rules in `docs/modes.md`.
//!
//! ```
//! use dem_core::{BreakMode, DVec2, Rect};
//! use dem_tests::modes::{analyse_microcracks, FailureMode, Microcrack, ModeConfig};
//!
//! // A straight vertical crack of touching microcracks through a 1 x 2 mm specimen.
//! let r = 10e-6; // mean particle radius (m)
//! let cracks: Vec<Microcrack> = (0..95)
//!     .map(|k| Microcrack {
//!         midpoint: DVec2::new(0.5e-3, 0.05e-3 + k as f64 * 2.0 * r),
//!         orientation: std::f64::consts::FRAC_PI_2,
//!         length: 2.0 * r,
//!         mode: BreakMode::Tensile,
//!         step: k,
//!     })
//!     .collect();
//! let specimen = Rect::from_size(1e-3, 2e-3)?;
//! let a = analyse_microcracks(&cracks, &specimen, &[], r, &ModeConfig::default())?;
//! assert_eq!(a.macrocracks.len(), 1);
//! assert!(a.macrocracks[0].spans_axial);
//! assert_eq!(a.mode, FailureMode::AxialSplitting);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bands;
mod classify;
mod cluster;
mod features;
mod macrocrack;
mod pca;
#[cfg(test)]
mod tests;

pub use bands::{
    failure_increment, read_bands, Band, BandConfig, BandKind, BandMotion, BandReading, MotionKind,
};
pub use classify::{classify, FailureMode};
pub use cluster::{cluster, Clusters};
pub use features::{Rose, SpanningCrack, SpecimenFeatures};
pub use macrocrack::Macrocrack;
pub use pca::{principal_axes, PrincipalAxes};

use crate::error::{check, LabError, Result};
use dem_core::{BreakEvent, BreakMode, DVec2, Rect};
use dem_defects::Ellipse;
use serde::{Deserialize, Serialize};

/// One microcrack as the analysis needs it: the geometric part of a [`BreakEvent`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Microcrack {
    /// Crack midpoint: the broken bond's contact point (m).
    pub midpoint: DVec2,
    /// Angle of the crack line (normal to the bond axis) from +x, in `(-pi/2, pi/2]` (rad).
    pub orientation: f64,
    /// Crack length `2 Rbar` (m).
    pub length: f64,
    /// Tensile or shear bond failure.
    pub mode: BreakMode,
    /// Step at which the bond broke.
    pub step: u64,
}

impl From<&BreakEvent> for Microcrack {
    fn from(e: &BreakEvent) -> Microcrack {
        Microcrack {
            midpoint: e.midpoint,
            orientation: e.orientation,
            length: e.length,
            mode: e.mode,
            step: e.step,
        }
    }
}

/// Settings of the analysis; every length is relative to the particle size or the specimen,
/// so one set serves every resolution. The defaults and their reasons are in `docs/modes.md`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModeConfig {
    /// Two microcracks belong to one macrocrack if their midpoints are at most this many mean
    /// particle diameters apart (default 1.5: neighbouring contacts on a crack path are about
    /// one diameter apart, so one missing bond is bridged).
    pub link_diameters: f64,
    /// Join clusters that touch the same pore (a microcrack touches a pore if its midpoint
    /// lies within the link distance outside the pore's ellipse).
    pub bridge_pores: bool,
    /// A cluster is a macrocrack if its length is at least this fraction of the specimen width
    /// (default 0.2).
    pub min_length_fraction: f64,
    /// Radius of the neighbourhood, in mean particle diameters, whose principal axis gives the
    /// local direction of a macrocrack at each of its microcracks (default 5).
    pub local_diameters: f64,
    /// Neighbourhoods with an anisotropy `(l1 - l2) / (l1 + l2)` below this are "diffuse" and
    /// get no direction (default 0.5, an axis ratio `sqrt(l1 / l2)` of `sqrt(3)`).
    pub min_coherence: f64,
    /// Inclinations from horizontal (deg) of the shear-band window `[lo, hi)`: the
    /// Mohr-Coulomb failure plane lies at `45 + phi / 2` from the minor principal stress
    /// (horizontal in UCS), and `phi` in 10-50 deg gives 50-70 deg (default `(50, 70)`).
    pub shear_window_deg: (f64, f64),
    /// Inclinations from horizontal (deg) at or above which a crack is axial (along the
    /// loading axis); default 70, i.e. within 20 deg of vertical.
    pub axial_from_deg: f64,
    /// A macrocrack spans the specimen if it comes within this fraction of the specimen width
    /// of both lateral sides, or of both platens (default 0.1).
    pub span_margin_fraction: f64,
    /// Bins of the orientation histogram over `[0, 180)` deg (default 18, 10 deg each).
    pub rose_bins: usize,
}

impl Default for ModeConfig {
    fn default() -> Self {
        ModeConfig {
            link_diameters: 1.5,
            bridge_pores: true,
            min_length_fraction: 0.2,
            local_diameters: 5.0,
            min_coherence: 0.5,
            shear_window_deg: (50.0, 70.0),
            axial_from_deg: 70.0,
            span_margin_fraction: 0.1,
            rose_bins: 18,
        }
    }
}

impl ModeConfig {
    /// Checks every field; errors name the field, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let c = self;
        check("link_diameters", c.link_diameters, c.link_diameters > 0.0, "> 0")?;
        check("min_length_fraction", c.min_length_fraction, c.min_length_fraction >= 0.0, ">= 0")?;
        check("local_diameters", c.local_diameters, c.local_diameters > 0.0, "> 0")?;
        check("min_coherence", c.min_coherence, (0.0..1.0).contains(&c.min_coherence), "in [0, 1)")?;
        let (lo, hi) = c.shear_window_deg;
        check("shear_window_deg.0", lo, (0.0..90.0).contains(&lo), "in [0, 90) deg")?;
        check("shear_window_deg.1", hi, hi > lo && hi <= 90.0, "in (shear_window_deg.0, 90] deg")?;
        check(
            "axial_from_deg",
            c.axial_from_deg,
            c.axial_from_deg >= hi && c.axial_from_deg < 90.0,
            "in [shear_window_deg.1, 90) deg",
        )?;
        check(
            "span_margin_fraction",
            c.span_margin_fraction,
            (0.0..0.5).contains(&c.span_margin_fraction),
            "in [0, 0.5)",
        )?;
        check("rose_bins", c.rose_bins as f64, (1..=360).contains(&c.rose_bins), "in 1..=360")?;
        Ok(())
    }
}

/// The whole analysis of one specimen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureAnalysis {
    /// The settings used.
    pub config: ModeConfig,
    /// Mean particle radius given (m).
    pub mean_radius: f64,
    /// Link distance used for clustering (m).
    pub link_distance: f64,
    /// Minimum macrocrack length used (m).
    pub min_length: f64,
    /// Macrocracks, longest first.
    pub macrocracks: Vec<Macrocrack>,
    /// Specimen-level measures.
    pub features: SpecimenFeatures,
    /// The classified failure mode.
    pub mode: FailureMode,
}

/// Analyses the crack list of a finished test (see [`analyse_microcracks`]).
pub fn analyse(
    cracks: &[BreakEvent],
    specimen: &Rect,
    pores: &[Ellipse],
    mean_radius: f64,
    config: &ModeConfig,
) -> Result<FailureAnalysis> {
    let micro: Vec<Microcrack> = cracks.iter().map(Microcrack::from).collect();
    analyse_microcracks(&micro, specimen, pores, mean_radius, config)
}

/// Clusters the microcracks into macrocracks (bridging through `pores` if configured), fits
/// each, measures the specimen-level features and classifies the failure mode.
/// `specimen` is the specimen's rectangle before loading and `mean_radius` the mean particle
/// radius (m), the length scale of the clustering.
pub fn analyse_microcracks(
    cracks: &[Microcrack],
    specimen: &Rect,
    pores: &[Ellipse],
    mean_radius: f64,
    config: &ModeConfig,
) -> Result<FailureAnalysis> {
    config.validate()?;
    check("mean_radius", mean_radius, mean_radius > 0.0, "> 0 m (mean particle radius)")?;
    validate_specimen(specimen)?;
    for c in cracks {
        check("cracks.midpoint.x", c.midpoint.x, true, "finite (m)")?;
        check("cracks.midpoint.y", c.midpoint.y, true, "finite (m)")?;
        check(
            "cracks.orientation",
            c.orientation,
            c.orientation > -std::f64::consts::FRAC_PI_2 - 1e-12
                && c.orientation <= std::f64::consts::FRAC_PI_2 + 1e-12,
            "in (-pi/2, pi/2] rad",
        )?;
        check("cracks.length", c.length, c.length >= 0.0, ">= 0 m")?;
    }
    let diameter = 2.0 * mean_radius;
    let link = config.link_diameters * diameter;
    let min_length = config.min_length_fraction * specimen.width();
    let groups = cluster(cracks, link, if config.bridge_pores { pores } else { &[] });
    let mut macrocracks: Vec<Macrocrack> = groups
        .members
        .iter()
        .zip(&groups.pores)
        .filter_map(|(m, p)| Macrocrack::fit(cracks, m, p, specimen, diameter, config))
        .filter(|m| m.length >= min_length && m.count >= 2)
        .collect();
    macrocracks.sort_by(|a, b| b.length.total_cmp(&a.length).then(a.members[0].cmp(&b.members[0])));
    let features = SpecimenFeatures::measure(cracks, &macrocracks, config);
    let mode = classify(&features);
    Ok(FailureAnalysis {
        config: *config,
        mean_radius,
        link_distance: link,
        min_length,
        macrocracks,
        features,
        mode,
    })
}

fn validate_specimen(r: &Rect) -> Result<()> {
    for (field, v) in [
        ("specimen.min.x", r.min.x),
        ("specimen.min.y", r.min.y),
        ("specimen.max.x", r.max.x),
        ("specimen.max.y", r.max.y),
    ] {
        check(field, v, true, "finite (m)")?;
    }
    if r.width() <= 0.0 {
        return Err(LabError::InvalidParameter {
            field: "specimen.max.x",
            value: r.max.x,
            allowed: "> specimen.min.x",
        });
    }
    if r.height() <= 0.0 {
        return Err(LabError::InvalidParameter {
            field: "specimen.max.y",
            value: r.max.y,
            allowed: "> specimen.min.y",
        });
    }
    Ok(())
}

/// Inclination of a line at `angle` (rad, any branch) from horizontal, folded to `[0, 90]` deg.
pub fn inclination_deg(angle: f64) -> f64 {
    let a = angle.to_degrees().rem_euclid(180.0);
    if a > 90.0 {
        180.0 - a
    } else {
        a
    }
}

/// A line angle (rad, any branch) as a signed inclination in `(-90, 90]` deg from +x
/// (positive: rising to the right).
pub fn signed_deg(angle: f64) -> f64 {
    let a = angle.to_degrees().rem_euclid(180.0);
    if a > 90.0 {
        a - 180.0
    } else {
        a
    }
}

/// Share of tensile microcracks among `cracks` by count and by length, `(0, 0)` when empty
/// (by count if every length is zero).
pub(crate) fn tensile_shares<'a>(cracks: impl Iterator<Item = &'a Microcrack>) -> (f64, f64) {
    let (mut n, mut nt, mut l, mut lt) = (0usize, 0usize, 0.0f64, 0.0f64);
    for c in cracks {
        n += 1;
        l += c.length;
        if c.mode == BreakMode::Tensile {
            nt += 1;
            lt += c.length;
        }
    }
    let count = if n == 0 { 0.0 } else { nt as f64 / n as f64 };
    let length = if l > 0.0 { lt / l } else { count };
    (count, length)
}
