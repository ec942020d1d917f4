//! Runs a small strength study from Rust code with a progress observer of our own: the study
//! library prints nothing; every line below is this example's.
//!
//! ```sh
//! cargo run --release -p dem-study --example custom_observer
//! ```

use dem_study::events::{ObserverHandle, StudyEvent};
use dem_study::StudyOptions;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// A small study: a 0.5 x 1 mm specimen at resolution 4 (a few hundred disks), intact and
/// with four pores of Ar = 0.5, two seeds, UCS to 80 % post-peak.
const STUDY: &str = r#"{
  "kind": "strength",
  "name": "observer-example",
  "title": "UCS of a small specimen, intact and with four pores",
  "plot": "ucs",
  "runs": "observer-example",
  "scales": {
    "quick": {
      "specimen": { "width": 0.0005, "height": 0.001, "resolution": 4.0 },
      "seeds": [1, 2],
      "count_scale": 1.0,
      "counts": [4],
      "b2_um": [30]
    }
  },
  "aspect_ratios": [0.5],
  "pores": { "overlap": "reject", "min_gap_radii": 2.0, "boundary": "centre_inside" },
  "test": { "platen_speed": 0.25, "elastic_factor": 4, "ramp_steps": 200, "sample_every": 20 }
}"#;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("dem-study-observer-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let file = dir.join("observer-example.json");
    std::fs::write(&file, STUDY)?;

    // Our observer: counts the runs and files, and says so in its own words.
    let files = Arc::new(AtomicUsize::new(0));
    let counted = files.clone();
    let observer = ObserverHandle::new(move |event: &StudyEvent| match event {
        StudyEvent::RunsPlanned { total, .. } => println!("[observer] {total} runs to go"),
        StudyEvent::RunFinished { done, total, id, seconds, reused, .. } => {
            let how = if *reused { "reused".to_string() } else { format!("{seconds:.1} s") };
            println!("[observer] run {done}/{total} {id}: {how}");
        }
        StudyEvent::Wrote(_) => {
            counted.fetch_add(1, Ordering::SeqCst);
        }
        // Notices, tables and skipped figures are ours to show or not; this example keeps quiet.
        _ => {}
    });
    let opts = StudyOptions { observer, ..StudyOptions::local("quick", None, 2) };
    dem_study::catalogue::run_file(&file, &opts, &dir.join("out"))?;
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("out/observer-example/summary.json"))?)?;
    let intact = summary["intact_MPa"]["mean"].as_f64().unwrap_or(f64::NAN);
    println!("[observer] {} files written; intact UCS {intact:.0} MPa", files.load(Ordering::SeqCst));
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
