//! Fuzzes the calibration targets-file checks: the `targets` table (property key to
//! value and tolerance) through `targets_from_specs`, and the `free` variables through
//! `FreeVariable::validate` against the starting material (Table 2, or an inline one), as
//! the targets-file loader of the xtask binary applies them. Accepted targets and variables
//! must give finite residuals and coordinates.
#![no_main]

use dem_core::Material;
use dem_tests::calibrate::{targets_from_specs, FreeVariable, MacroProperty, TargetSpec};
use libfuzzer_sys::fuzz_target;
use serde::Deserialize;
use std::collections::BTreeMap;

/// The parts of a targets file that the library checks (the rest of the file's form lives in
/// the xtask binary, which has no library target to call).
#[derive(Deserialize)]
struct TargetsPart {
    #[serde(default)]
    start: Option<serde_json::Value>,
    #[serde(default)]
    targets: BTreeMap<MacroProperty, TargetSpec>,
    #[serde(default)]
    free: Vec<FreeVariable>,
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(file) = serde_json::from_str::<TargetsPart>(text) else { return };
    let start = match file.start {
        Some(v) if v.is_object() => match serde_json::from_value::<Material>(v) {
            Ok(m) if m.validate().is_ok() => m,
            _ => return,
        },
        _ => Material::table2(),
    };
    if let Ok(targets) = targets_from_specs(&file.targets) {
        for t in &targets {
            assert!(t.value.is_finite() && t.tolerance.is_finite() && t.tolerance > 0.0);
            let r = t.residual(t.value);
            assert!(r.is_finite(), "residual at the target itself is finite");
            let _ = t.met(t.value * 1.01);
        }
    }
    for v in &file.free {
        if v.validate(&start).is_ok() {
            let (lo, hi) = v.coordinate_bounds();
            assert!(lo.is_finite() && hi.is_finite(), "coordinate bounds of a valid variable are finite");
            let x = v.value(&start);
            let z = v.to_coordinate(x);
            let _ = v.from_coordinate(z);
            let mut m = start;
            v.apply(&mut m, &start, v.from_coordinate(0.5 * (lo + hi)));
            assert!(m.validate().is_ok(), "a value between valid bounds gives a valid material");
        }
    }
});
