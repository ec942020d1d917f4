//! `cargo xtask study <name>`: each study reproduces one table or figure of the paper and
//! writes its outputs under `--out` (default `results/`, git-ignored) in `<out>/<name>/`.

mod table4;

use crate::CmdResult;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `cargo xtask study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Study name (`list` shows them).
    name: String,
    /// Output directory; each study writes into `<out>/<name>/`.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

/// The studies available now, with one line each.
const STUDIES: &[(&str, &str)] =
    &[("table4", "Table 4: pore content p2 over pore number N and semi-minor axis b2 (Ar = 0.5)")];

/// Runs a study.
pub fn run(args: StudyArgs) -> CmdResult {
    let out = if args.out.is_absolute() { args.out.clone() } else { crate::project_root().join(&args.out) };
    match args.name.as_str() {
        "list" => {
            for (name, what) in STUDIES {
                println!("{name:<10} {what}");
            }
            Ok(())
        }
        "table4" => table4::run(&out.join("table4")),
        other => Err(format!(
            "unknown study '{other}'; available: {}",
            STUDIES.iter().map(|s| s.0).collect::<Vec<_>>().join(", ")
        )),
    }
}
