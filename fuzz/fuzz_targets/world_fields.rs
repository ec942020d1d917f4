//! Structure-aware companion of `world_from_json`: the input is a list of edits of a valid
//! checkpoint (a bonded cluster between two walls, `seeds/world_from_json/cluster-walls.json`)
//! that set a number anywhere in it to an extreme or arbitrary value, or shorten or grow an
//! array; the edited checkpoint is read with `World::from_json` and, if accepted, stepped ten
//! times. This reaches the "valid file, absurd value" inputs that byte mutations of JSON
//! rarely produce.
#![no_main]

use dem_core::{Stepper, World};
use libfuzzer_sys::fuzz_target;
use serde_json::Value;
use std::sync::OnceLock;

const BASE: &str = include_str!("../seeds/world_from_json/cluster-walls.json");

/// Values an edit can set a number to (the rest come from the input's bytes).
const EXTREMES: [f64; 14] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    5e-324,
    1e-300,
    1e300,
    f64::MAX,
    -f64::MAX,
    4294967295.0,
    4294967296.0,
    9007199254740993.0,
    18446744073709551615.0,
    1e-12,
];

/// Integers an edit can set a number to.
const INTEGERS: [u64; 8] = [0, 1, 2, u32::MAX as u64 - 1, u32::MAX as u64, 1 << 53, u64::MAX - 1, u64::MAX];

/// The JSON pointers of the base checkpoint's numbers and arrays.
fn leaves() -> &'static (Value, Vec<String>, Vec<String>) {
    static BASE_LEAVES: OnceLock<(Value, Vec<String>, Vec<String>)> = OnceLock::new();
    BASE_LEAVES.get_or_init(|| {
        let v: Value = serde_json::from_str(BASE).expect("the base checkpoint is JSON");
        let (mut numbers, mut arrays) = (Vec::new(), Vec::new());
        fn walk(v: &Value, at: String, numbers: &mut Vec<String>, arrays: &mut Vec<String>) {
            match v {
                Value::Number(_) | Value::Bool(_) => numbers.push(at),
                Value::Array(items) => {
                    for (k, x) in items.iter().enumerate() {
                        walk(x, format!("{at}/{k}"), numbers, arrays);
                    }
                    arrays.push(at);
                }
                Value::Object(map) => {
                    for (k, x) in map {
                        walk(x, format!("{at}/{k}"), numbers, arrays);
                    }
                }
                _ => {}
            }
        }
        walk(&v, String::new(), &mut numbers, &mut arrays);
        (v, numbers, arrays)
    })
}

fuzz_target!(|data: &[u8]| {
    let (base, numbers, arrays) = leaves();
    let mut v = base.clone();
    for edit in data.chunks_exact(11) {
        let at = u16::from_le_bytes([edit[1], edit[2]]) as usize;
        let raw: [u8; 8] = edit[3..11].try_into().expect("eight bytes");
        match edit[0] % 8 {
            // Shorten or grow an array (by repeating its last item).
            0 | 1 => {
                let Some(Value::Array(items)) = v.pointer_mut(&arrays[at % arrays.len()]) else { continue };
                if edit[0] % 8 == 0 {
                    items.truncate(raw[0] as usize % (items.len() + 1));
                } else if let Some(last) = items.last().cloned() {
                    for _ in 0..raw[0] % 4 + 1 {
                        items.push(last.clone());
                    }
                }
            }
            kind => {
                let Some(slot) = v.pointer_mut(&numbers[at % numbers.len()]) else { continue };
                *slot = match kind {
                    2 | 3 => serde_json::json!(EXTREMES[raw[0] as usize % EXTREMES.len()]),
                    4 => serde_json::json!(u64::from_le_bytes(raw)),
                    5 => serde_json::json!(INTEGERS[raw[0] as usize % INTEGERS.len()]),
                    6 => match f64::from_le_bytes(raw) {
                        x if x.is_finite() => serde_json::json!(x),
                        _ => continue,
                    },
                    _ => match slot {
                        Value::Bool(b) => Value::Bool(!*b),
                        Value::Number(n) => serde_json::json!(-n.as_f64().unwrap_or(0.0)),
                        _ => continue,
                    },
                };
            }
        }
    }
    let text = v.to_string();
    let Ok(mut world) = World::from_json(&text) else { return };
    let saved = world.to_json().expect("an accepted world serialises");
    World::from_json(&saved).expect("an accepted world reloads from its own JSON");
    let mut stepper = Stepper::new();
    for _ in 0..10 {
        if stepper.step(&mut world).is_err() {
            break;
        }
    }
    let _ = world.energies();
});
