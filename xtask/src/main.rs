//! `cargo xtask`: studies, benchmarks and single runs.
fn main() {}
