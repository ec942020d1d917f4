//! The paper's Table 4: pore content `p2 = 2 N pi b2^2 / A` of `N` pores with `Ar = 0.5` in
//! the `A = 8 mm^2` specimen, for `N = 10..50` and `b2 = 20..50 um`, and its CSV form.

use crate::error::Result;
use crate::poreset::PoreSpec;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Specimen area of Table 4, `A = 2 mm x 4 mm = 8e-6 m^2`.
pub const AREA: f64 = 8e-6;

/// Aspect ratio of Table 4, `Ar = 0.5`.
pub const ASPECT_RATIO: f64 = 0.5;

/// Pore counts `N` of Table 4 (rows).
pub const COUNTS: [usize; 5] = [10, 20, 30, 40, 50];

/// Semi-minor axes `b2` of Table 4 in micrometres (columns).
pub const SEMI_MINOR_UM: [u32; 4] = [20, 30, 40, 50];

/// Table 4 as printed in the paper (4 decimals), `PRINTED[row of N][column of b2]`.
pub const PRINTED: [[f64; 4]; 5] = [
    [0.0031, 0.0071, 0.0126, 0.0196],
    [0.0063, 0.0141, 0.0251, 0.0393],
    [0.0094, 0.0212, 0.0377, 0.0589],
    [0.0126, 0.0283, 0.0503, 0.0785],
    [0.0157, 0.0353, 0.0628, 0.0982],
];

/// One row of Table 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Table4Row {
    /// Number of pores `N`.
    pub count: usize,
    /// Semi-minor axis `b2` (um).
    pub semi_minor_um: u32,
    /// Pore content `p2 = 2 N pi b2^2 / A` (unrounded).
    pub p2: f64,
}

impl Table4Row {
    /// The pore set of this row (`Ar = 0.5`, `b = b2`); errors only for a hand-made row with
    /// `semi_minor_um = 0`.
    pub fn spec(&self) -> Result<PoreSpec> {
        PoreSpec::new(self.count, ASPECT_RATIO, self.semi_minor_um as f64 * 1e-6)
    }
}

/// The 20 rows of Table 4, `N`-major (`N = 10` with `b2 = 20, 30, 40, 50 um` first), with
/// `p2` computed from Table 3 in floating point.
pub fn table4() -> Vec<Table4Row> {
    let mut rows = Vec::with_capacity(COUNTS.len() * SEMI_MINOR_UM.len());
    for &count in &COUNTS {
        for &semi_minor_um in &SEMI_MINOR_UM {
            let b = semi_minor_um as f64 * 1e-6;
            let p2 = 2.0 * count as f64 * std::f64::consts::PI * b * b / AREA;
            rows.push(Table4Row { count, semi_minor_um, p2 });
        }
    }
    rows
}

/// CSV text of `rows` with header `N,b2_um,p2` and one line per row. `decimals` rounds `p2`
/// (`Some(4)` reproduces the paper's printing); `None` writes the shortest round-trip form.
pub fn to_csv(rows: &[Table4Row], decimals: Option<usize>) -> String {
    let mut out = String::from("N,b2_um,p2\n");
    for r in rows {
        // Writing to a String cannot fail.
        let _ = match decimals {
            Some(d) => writeln!(out, "{},{},{:.*}", r.count, r.semi_minor_um, d, r.p2),
            None => writeln!(out, "{},{},{}", r.count, r.semi_minor_um, r.p2),
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_printed_table_to_4_decimals() {
        let rows = table4();
        assert_eq!(rows.len(), 20);
        for (k, r) in rows.iter().enumerate() {
            let printed = PRINTED[k / 4][k % 4];
            assert_eq!((r.count, r.semi_minor_um), (COUNTS[k / 4], SEMI_MINOR_UM[k % 4]));
            // Round half away from zero to 4 decimals; no entry is near a tie.
            let rounded = (r.p2 * 1e4).round() / 1e4;
            assert_eq!(rounded, printed, "N = {}, b2 = {} um: p2 = {}", r.count, r.semi_minor_um, r.p2);
            assert_eq!(format!("{:.4}", r.p2), format!("{printed:.4}"));
            let frac = (r.p2 * 1e4).fract();
            assert!(
                (frac - 0.5).abs() > 0.01,
                "N = {}, b2 = {}: near a rounding tie",
                r.count,
                r.semi_minor_um
            );
        }
        // The paper rounds to nearest, not truncates: 0.07854 (N = 40, b2 = 50 um) -> 0.0785
        // either way, but 0.0070686 (N = 10, b2 = 30 um) -> 0.0071, not 0.0070.
        assert!((rows[1].p2 - 0.0070686).abs() < 1e-7);
        assert!((rows[15].p2 - 0.0785398).abs() < 1e-7);
    }

    #[test]
    fn rows_agree_with_pore_specs() {
        for r in table4() {
            let p = r.spec().unwrap().content(AREA).unwrap();
            assert!((p - r.p2).abs() <= 1e-15 * r.p2, "{p} vs {}", r.p2);
        }
        // The physics brief's spot check: N = 30, b2 = 30 um -> 0.0212.
        let r = table4().into_iter().find(|r| r.count == 30 && r.semi_minor_um == 30).unwrap();
        assert_eq!(format!("{:.4}", r.p2), "0.0212");
    }

    #[test]
    fn csv_text() {
        let text = to_csv(&table4(), Some(4));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 21);
        assert_eq!(lines[0], "N,b2_um,p2");
        assert_eq!(lines[1], "10,20,0.0031");
        assert_eq!(lines[20], "50,50,0.0982");
        let full = to_csv(&table4()[..1], None);
        let p: f64 = full.lines().nth(1).unwrap().split(',').nth(2).unwrap().parse().unwrap();
        assert_eq!(p, table4()[0].p2);
    }
}
