//! Specimen-level measures of a crack field: the orientation histogram (rose diagram), the
//! tensile fraction, the spanning macrocracks and the shear-band and axial-splitting
//! measures the classification reads, plus local-path diagnostics.

use super::macrocrack::{window, Window};
use super::{tensile_shares, Macrocrack, Microcrack, ModeConfig};
use serde::{Deserialize, Serialize};

/// Orientation histogram of microcrack lines over `[0, 180)` deg from +x (axial data: a line
/// at `theta` is the line at `theta + 180`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rose {
    /// Bin width (deg); bin `k` covers `[k w, (k + 1) w)`.
    pub bin_deg: f64,
    /// Microcracks per bin.
    pub counts: Vec<u64>,
    /// Summed microcrack length per bin (m).
    pub lengths: Vec<f64>,
}

impl Rose {
    /// Histogram of `cracks` in `bins` bins.
    pub fn of(cracks: &[Microcrack], bins: usize) -> Rose {
        let bins = bins.max(1);
        let w = 180.0 / bins as f64;
        let mut counts = vec![0u64; bins];
        let mut lengths = vec![0.0; bins];
        for c in cracks {
            let a = c.orientation.to_degrees().rem_euclid(180.0);
            let k = ((a / w) as usize).min(bins - 1);
            counts[k] += 1;
            lengths[k] += c.length;
        }
        Rose { bin_deg: w, counts, lengths }
    }
}

/// A macrocrack that spans the specimen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpanningCrack {
    /// Index into the analysis' macrocrack list.
    pub index: usize,
    /// Inclination from horizontal, `[0, 90]` deg.
    pub angle_deg: f64,
    /// Signed inclination, `(-90, 90]` deg.
    pub signed_angle_deg: f64,
    /// Spans side to side.
    pub lateral: bool,
    /// Spans platen to platen.
    pub axial: bool,
}

/// Specimen-level features.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenFeatures {
    /// Microcracks in the field.
    pub microcracks: usize,
    /// Share of tensile microcracks by count.
    pub tensile_fraction: f64,
    /// Share of tensile microcracks by length.
    pub tensile_length_fraction: f64,
    /// Orientation histogram of all microcracks.
    pub rose: Rose,
    /// Number of macrocracks.
    pub macrocracks: usize,
    /// Share of the microcracks that belong to a macrocrack.
    pub in_macrocracks: f64,
    /// Summed macrocrack lengths (extent along their axes, m).
    pub macrocrack_length: f64,
    /// Share of tensile microcracks in the macrocracks, by microcrack length.
    pub macro_tensile_length_share: f64,
    /// The spanning macrocracks.
    pub spanning: Vec<SpanningCrack>,
    /// Shear-band measure `S`: share of the macrocrack length (extent) in macrocracks whose
    /// principal axis lies in the shear-band window.
    pub shear_band_share: f64,
    /// Axial-splitting measure `V`: share in macrocracks whose principal axis is axial.
    pub axial_share: f64,
    /// Share in macrocracks flatter than the shear window.
    pub other_share: f64,
    /// `V / (S + V)`, `None` if both are zero: the quantity the classification thresholds.
    pub axial_fraction: Option<f64>,
    /// Diagnostic: the macrocracks' local-path shear shares, averaged with their lengths as
    /// weights (see [`Macrocrack::shear_share`]).
    pub local_shear_share: f64,
    /// Diagnostic: the same average of the local-path axial shares.
    pub local_axial_share: f64,
    /// Diagnostic: the same average of the local-path shares flatter than the shear window.
    pub local_other_share: f64,
    /// Diagnostic: the same average of the diffuse shares.
    pub local_diffuse_share: f64,
}

impl SpecimenFeatures {
    /// Measures the features of `cracks` given their `macrocracks`.
    pub fn measure(
        cracks: &[Microcrack],
        macrocracks: &[Macrocrack],
        config: &ModeConfig,
    ) -> SpecimenFeatures {
        let (tensile_fraction, tensile_length_fraction) = tensile_shares(cracks.iter());
        let in_macro: usize = macrocracks.iter().map(|m| m.count).sum();
        let macrocrack_length: f64 = macrocracks.iter().map(|m| m.length).sum();
        let (_, macro_tensile_length_share) =
            tensile_shares(macrocracks.iter().flat_map(|m| m.members.iter().map(|&i| &cracks[i])));
        // Local-direction shares of each macrocrack, weighted by its length (extent), so that
        // a wide band of many microcracks does not outweigh a slender crack of equal length.
        let share = |f: fn(&Macrocrack) -> f64| -> f64 {
            if macrocrack_length > 0.0 {
                macrocracks.iter().map(|m| f(m) * m.length).sum::<f64>() / macrocrack_length
            } else {
                0.0
            }
        };
        let by_axis = |w: Window| -> f64 {
            if macrocrack_length > 0.0 {
                // fold from +0.0: an empty f64 sum is -0.0
                macrocracks.iter().filter(|m| window(m.angle_deg, config) == w).fold(0.0, |s, m| s + m.length)
                    / macrocrack_length
            } else {
                0.0
            }
        };
        let (shear_band_share, axial_share) = (by_axis(Window::Shear), by_axis(Window::Axial));
        let axial_fraction =
            (shear_band_share + axial_share > 0.0).then(|| axial_share / (shear_band_share + axial_share));
        SpecimenFeatures {
            microcracks: cracks.len(),
            tensile_fraction,
            tensile_length_fraction,
            rose: Rose::of(cracks, config.rose_bins),
            macrocracks: macrocracks.len(),
            in_macrocracks: if cracks.is_empty() { 0.0 } else { in_macro as f64 / cracks.len() as f64 },
            macrocrack_length,
            macro_tensile_length_share,
            spanning: macrocracks
                .iter()
                .enumerate()
                .filter(|(_, m)| m.spans())
                .map(|(index, m)| SpanningCrack {
                    index,
                    angle_deg: m.angle_deg,
                    signed_angle_deg: m.signed_angle_deg,
                    lateral: m.spans_lateral,
                    axial: m.spans_axial,
                })
                .collect(),
            shear_band_share,
            axial_share,
            other_share: by_axis(Window::Other),
            axial_fraction,
            local_shear_share: share(|m| m.shear_share),
            local_axial_share: share(|m| m.axial_share),
            local_other_share: share(|m| m.other_share),
            local_diffuse_share: share(|m| m.diffuse_share),
        }
    }
}
