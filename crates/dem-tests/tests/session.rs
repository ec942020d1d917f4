//! Resumable lab sessions: a run interrupted after a checkpoint and resumed ends
//! bit-identical to an uninterrupted run (UCS and SENB), VTK event and series snapshots are
//! written, and damaged checkpoints are refused with an error naming the file.

use dem_pack::{pack, Assembly, PackSpec};
use dem_tests::bending::{run_bend, BendConfig, BendRun};
use dem_tests::session::{Session, SessionOptions};
use dem_tests::ucs::{run_ucs_with_progress, UcsConfig, UcsRun, UcsStop};
use dem_tests::{LabError, LabRun};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// 0.5 x 1 mm at resolution 4 (~260 disks): a UCS to 80 % post-peak takes ~10,000 steps.
fn specimen() -> &'static Assembly {
    static A: OnceLock<Assembly> = OnceLock::new();
    A.get_or_init(|| {
        pack(&PackSpec { width: 0.5e-3, height: 1e-3, resolution: 4.0, ..Default::default() }).unwrap()
    })
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("session-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn opts(dir: &Path) -> SessionOptions {
    SessionOptions { vtk_every: 2000, vtk_events: true, checkpoint_every: 1500, ..SessionOptions::none(dir) }
}

/// Runs a session in which `on_tick` panics at `kill_at` steps (a crash between checkpoints),
/// then resumes it from the last checkpoint and runs it to its end.
fn crash_and_resume<R: LabRun + std::panic::UnwindSafe>(run: R, dir: &Path, kill_at: u64) -> (R, f64) {
    let o = opts(dir);
    let crashed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        Session::new(run, "meta".to_string(), &o)
            .run_to_end(&o, |r, _| assert!(r.steps() < kill_at, "simulated crash"))
            .map(|_| ())
    }));
    assert!(crashed.is_err(), "the first session must crash");
    let s: Session<R, String> = Session::resume(&o).unwrap();
    assert!(s.is_resumed() && s.run_state().steps() < kill_at && s.run_state().steps() > 0);
    assert_eq!(s.meta(), "meta");
    let (run, meta, seconds) = s.run_to_end(&o, |_, _| {}).unwrap();
    assert_eq!(meta, "meta");
    (run, seconds)
}

#[test]
fn an_interrupted_ucs_resumes_bit_identical() {
    let cfg = UcsConfig::default();
    let (mut plain, world) = run_ucs_with_progress(specimen(), &cfg, |_| {}).unwrap();
    assert_eq!(plain.stop, UcsStop::PostPeak);
    assert!(plain.steps > 5000, "the crash must fall after a checkpoint: {} steps", plain.steps);
    let dir = scratch("ucs");
    let (run, seconds) = crash_and_resume(UcsRun::new(specimen(), &cfg).unwrap(), &dir, 4000);
    assert!(seconds > 0.0);
    let (mut resumed, world2) = run.finish(0.0);
    plain.seconds = 0.0;
    resumed.seconds = 0.0;
    assert_eq!(serde_json::to_string(&resumed).unwrap(), serde_json::to_string(&plain).unwrap());
    assert_eq!(world2.to_json().unwrap(), world.to_json().unwrap(), "final worlds bit-identical");

    // Snapshots: step 0 and every 2000 steps, plus the three events.
    let vtk = dir.join("vtk");
    let series = std::fs::read_to_string(vtk.join("series.pvd")).unwrap();
    let expected = 1 + plain.steps / 2000;
    assert_eq!(series.matches("part=\"0\"").count() as u64, expected, "{series}");
    let events = std::fs::read_to_string(vtk.join("events.pvd")).unwrap();
    for stem in ["peak", "post_peak", "end"] {
        assert!(vtk.join(format!("{stem}_particles.vtp")).is_file(), "{stem}");
        assert!(events.contains(&format!("group=\"{stem}\"")), "{events}");
    }
    // The peak snapshot is the state at the peak sample.
    let ipeak = plain.samples.iter().position(|s| s.axial_stress == plain.properties.peak_stress).unwrap();
    let t_peak = plain.samples[ipeak].time;
    assert!(events.contains(&format!("timestep=\"{t_peak:?}\" group=\"peak\"")), "{events}");
}

#[test]
fn an_interrupted_senb_resumes_bit_identical() {
    let beam =
        pack(&PackSpec { width: 1.8e-3, height: 0.375e-3, resolution: 4.0, ..Default::default() }).unwrap();
    let cfg = BendConfig { span: 1.5e-3, notch_depth: 0.15e-3, pin_speed: 0.2, ..BendConfig::default() };
    let mut plain = run_bend(&beam, &cfg).unwrap();
    assert!(plain.post_peak_stop && plain.steps > 5000, "{} steps", plain.steps);
    let dir = scratch("senb");
    let (run, _) = crash_and_resume(BendRun::new(&beam, &cfg).unwrap(), &dir, 5000);
    let mut resumed = run.finish(0.0);
    plain.seconds = 0.0;
    resumed.seconds = 0.0;
    assert_eq!(serde_json::to_string(&resumed).unwrap(), serde_json::to_string(&plain).unwrap());
}

fn resume_error(dir: &Path) -> String {
    match Session::<UcsRun, String>::resume(&opts(dir)) {
        Ok(_) => panic!("a damaged checkpoint was accepted"),
        Err(e @ LabError::File { .. }) => e.to_string(),
        Err(e) => panic!("wrong error kind: {e}"),
    }
}

#[test]
fn damaged_checkpoints_are_refused_naming_the_file_and_the_problem() {
    let dir = scratch("damaged");
    let o = opts(&dir);
    let mut s = Session::new(UcsRun::new(specimen(), &UcsConfig::default()).unwrap(), "m".to_string(), &o);
    s.save_checkpoint(&o, 0.0).unwrap();
    let path = o.checkpoint_path();
    let good = std::fs::read(&path).unwrap();
    let name = path.display().to_string();

    let e = resume_error(&scratch("missing"));
    assert!(e.contains("checkpoint.ckpt"), "{e}");

    std::fs::write(&path, &good[..good.len() * 2 / 3]).unwrap();
    let e = resume_error(&dir);
    assert!(e.contains(&name) && e.contains("truncated"), "{e}");

    // One digit changed deep inside the world: valid JSON, but the checksum catches it.
    let mut bad = good.clone();
    let k = (bad.len() / 2..bad.len()).find(|&k| bad[k].is_ascii_digit() && bad[k] != b'7').unwrap();
    bad[k] = b'7';
    std::fs::write(&path, &bad).unwrap();
    let e = resume_error(&dir);
    assert!(e.contains(&name) && e.contains("checksum"), "{e}");

    std::fs::write(&path, b"\x00\xff garbage").unwrap();
    let e = resume_error(&dir);
    assert!(e.contains(&name) && e.contains("corrupted"), "{e}");

    std::fs::write(&path, &good).unwrap();
    let e = match Session::<BendRun, String>::resume(&o) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a UCS checkpoint resumed as a bending test"),
    };
    assert!(e.contains(&name) && e.contains("'ucs' test"), "{e}");
    assert!(Session::<UcsRun, String>::resume(&o).is_ok(), "the intact file still loads");
}
