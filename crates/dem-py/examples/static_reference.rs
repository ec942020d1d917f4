//! The reference of the Python suite's bit-for-bit check of the static solve: the same
//! specimen as `ceramdem.pack(...)` and the same solve as `ceramdem.static_ucs(specimen)`
//! with its defaults, through the Rust crates only. Prints `{"result": ..., "field": ...}`
//! as JSON, the form of `StaticUcsResult.to_json()`.
//!
//! `cargo run --release -p dem-py --example static_reference -- WIDTH HEIGHT COARSENING SEED`
//! (lengths in m).

use dem_pack::{pack, PackSpec};
use dem_tests::elastic::{run_static_ucs_field, StaticUcsConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() != 4 {
        return Err("usage: static_reference WIDTH HEIGHT COARSENING SEED".into());
    }
    let f = |k: usize| args[k].parse::<f64>();
    let spec = PackSpec {
        width: f(0)?,
        height: f(1)?,
        resolution: f(2)?,
        seed: args[3].parse()?,
        ..PackSpec::default()
    };
    let specimen = pack(&spec)?;
    let (result, field) = run_static_ucs_field(&specimen, &StaticUcsConfig::default())?;
    println!("{}", serde_json::json!({ "result": result, "field": field }));
    Ok(())
}
