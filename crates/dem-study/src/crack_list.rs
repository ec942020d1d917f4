//! The microcracks of a run in the compact form a committed record keeps (record version 2
//! on): every crack's midpoint, angle, length, kind and step, quantised to 16 bits where that
//! loses nothing a crack map or a mode reading needs (a midpoint to about 1/15,000 of the
//! specimen, 0.3 um at 2 x 4 mm against disks of 22 um; an angle to 0.003 deg), in base64.

use base64::Engine as _;
use dem_core::{BreakMode, DVec2};
use dem_tests::modes::Microcrack;
use serde::{Deserialize, Serialize};

/// A run's microcracks in the order they formed, stored packed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CrackList(pub Vec<Microcrack>);

/// Bytes per crack in the packed columns: x, y, angle, length (u16 each), kind (u8), step (u32).
const BYTES_PER_CRACK: usize = 13;
const LEVELS: f64 = 65535.0;

/// The serialised form: a frame for the midpoints, a unit for the lengths, and the columns.
#[derive(Serialize, Deserialize)]
struct Packed {
    /// Number of cracks.
    count: usize,
    /// The rectangle the quantised midpoints span, `[x0, y0, x1, y1]` (m).
    frame: [f64; 4],
    /// The largest length the lengths' 16 bits span (m).
    max_length: f64,
    /// Columns, each little-endian: x (u16) for all cracks, then y, angle, length (u16),
    /// kind (u8, 0 tensile, 1 shear), step (u32).
    columns: String,
}

fn quantise(value: f64, lo: f64, hi: f64) -> u16 {
    if hi <= lo {
        return 0;
    }
    ((value - lo) / (hi - lo) * LEVELS).round().clamp(0.0, LEVELS) as u16
}

fn level(q: u16, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * q as f64 / LEVELS
}

impl Serialize for CrackList {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let c = &self.0;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for m in c {
            lo = lo.min(m.midpoint);
            hi = hi.max(m.midpoint);
        }
        if c.is_empty() {
            (lo, hi) = (DVec2::ZERO, DVec2::ZERO);
        }
        let max_length = c.iter().map(|m| m.length).fold(0.0, f64::max);
        let mut bytes = Vec::with_capacity(BYTES_PER_CRACK * c.len());
        let half_pi = std::f64::consts::FRAC_PI_2;
        let columns: [&dyn Fn(&Microcrack) -> u16; 4] = [
            &|m| quantise(m.midpoint.x, lo.x, hi.x),
            &|m| quantise(m.midpoint.y, lo.y, hi.y),
            &|m| quantise(m.orientation, -half_pi, half_pi),
            &|m| quantise(m.length, 0.0, max_length),
        ];
        for column in columns {
            c.iter().for_each(|m| bytes.extend_from_slice(&column(m).to_le_bytes()));
        }
        c.iter().for_each(|m| bytes.push(u8::from(m.mode == BreakMode::Shear)));
        for m in c {
            let step = u32::try_from(m.step)
                .map_err(|_| serde::ser::Error::custom(format!("step {} over u32", m.step)))?;
            bytes.extend_from_slice(&step.to_le_bytes());
        }
        Packed {
            count: c.len(),
            frame: [lo.x, lo.y, hi.x, hi.y],
            max_length,
            columns: base64::engine::general_purpose::STANDARD.encode(bytes),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for CrackList {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let p = Packed::deserialize(d)?;
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(&p.columns)
            .map_err(|e| D::Error::custom(format!("columns: {e}")))?;
        let n = p.count;
        if bytes.len() != BYTES_PER_CRACK * n {
            return Err(D::Error::custom(format!(
                "columns: {} bytes for {n} cracks (expected {})",
                bytes.len(),
                BYTES_PER_CRACK * n
            )));
        }
        let u16_at = |column: usize, k: usize| {
            let i = 2 * (column * n + k);
            u16::from_le_bytes([bytes[i], bytes[i + 1]])
        };
        let (kinds, steps) = (8 * n, 9 * n);
        let [x0, y0, x1, y1] = p.frame;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let cracks = (0..n)
            .map(|k| {
                let s = steps + 4 * k;
                // The angle convention is (-pi/2, pi/2]: the lower end is the upper one.
                let angle = level(u16_at(2, k), -half_pi, half_pi);
                Microcrack {
                    midpoint: DVec2::new(level(u16_at(0, k), x0, x1), level(u16_at(1, k), y0, y1)),
                    orientation: if angle <= -half_pi { half_pi } else { angle },
                    length: level(u16_at(3, k), 0.0, p.max_length),
                    mode: if bytes[kinds + k] == 0 { BreakMode::Tensile } else { BreakMode::Shear },
                    step: u32::from_le_bytes([bytes[s], bytes[s + 1], bytes[s + 2], bytes[s + 3]]) as u64,
                }
            })
            .collect();
        Ok(CrackList(cracks))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crack_list_round_trips_within_its_quanta() {
        let cracks: Vec<Microcrack> = (0..500)
            .map(|k| {
                let t = k as f64;
                Microcrack {
                    midpoint: DVec2::new(2e-3 * (t * 0.618).fract(), 4e-3 * (t * 0.377).fract()),
                    orientation: std::f64::consts::PI * ((t * 0.123).fract() - 0.5) + 1e-9,
                    length: 15e-6 + 10e-6 * (t * 0.71).fract(),
                    mode: if k % 7 == 0 { BreakMode::Shear } else { BreakMode::Tensile },
                    step: 1000 + 37 * k,
                }
            })
            .collect();
        let text = serde_json::to_string(&CrackList(cracks.clone())).unwrap();
        // 13 bytes per crack, base64: well under 20 characters a crack with the frame.
        assert!(text.len() < 20 * cracks.len(), "{} characters", text.len());
        let back: CrackList = serde_json::from_str(&text).unwrap();
        assert_eq!(back.0.len(), cracks.len());
        for (a, b) in cracks.iter().zip(&back.0) {
            assert!((a.midpoint - b.midpoint).abs().max_element() < 4e-3 / 65535.0, "{a:?} {b:?}");
            // Line angles: -pi/2 and pi/2 are the same line.
            let turn = (a.orientation - b.orientation).rem_euclid(std::f64::consts::PI);
            assert!(turn.min(std::f64::consts::PI - turn) < 3e-5, "{a:?} {b:?}");
            assert!((a.length - b.length).abs() < 25e-6 / 65535.0, "{a:?} {b:?}");
            assert_eq!((a.mode, a.step), (b.mode, b.step));
        }
        let empty: CrackList =
            serde_json::from_str(&serde_json::to_string(&CrackList::default()).unwrap()).unwrap();
        assert!(empty.0.is_empty());
    }

    #[test]
    fn a_damaged_crack_list_is_an_error_naming_the_columns() {
        let e = serde_json::from_str::<CrackList>(
            r#"{"count":3,"frame":[0,0,1,1],"max_length":1,"columns":"AAAA"}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.to_string().contains("columns"), "{e}");
    }
}
