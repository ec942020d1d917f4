//! A lab run driven to its end with optional outputs: VTK snapshots every K steps and at the
//! events peak, post-peak (the stop rule's drop) and end, and atomic, checksummed checkpoints
//! every K steps from which [`Session::resume`] continues bit-identically.

use crate::error::{file_error, LabError, Result};
use crate::lab_run::{LabRun, Tick};
use dem_core::files::{read_text, seal, unseal, write_atomic};
use dem_core::vtk::{Encoding, VtkSeries};
use dem_core::{Stepper, World};
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Format name of the checkpoint files.
pub const CHECKPOINT_FORMAT: &str = "ceramdem-lab-checkpoint";
/// Version of the checkpoint format.
pub const CHECKPOINT_VERSION: u32 = 1;

/// Outputs of a session, all inside `dir`.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOptions {
    /// The run's output directory; snapshots go to `<dir>/vtk/`, the checkpoint to
    /// `<dir>/checkpoint.ckpt`.
    pub dir: PathBuf,
    /// Snapshot every this many steps (and at step 0) into `vtk/series.pvd`; 0 = never.
    pub vtk_every: u64,
    /// Snapshots at the events `peak`, `post_peak` and `end` into `vtk/events.pvd`.
    pub vtk_events: bool,
    /// Encoding of the `.vtp` arrays.
    pub encoding: Encoding,
    /// Checkpoint every this many steps; 0 = never.
    pub checkpoint_every: u64,
}

impl SessionOptions {
    /// No snapshots, no checkpoints.
    pub fn none(dir: &Path) -> SessionOptions {
        SessionOptions {
            dir: dir.to_path_buf(),
            vtk_every: 0,
            vtk_events: false,
            encoding: Encoding::Base64,
            checkpoint_every: 0,
        }
    }

    /// The checkpoint file.
    pub fn checkpoint_path(&self) -> PathBuf {
        self.dir.join("checkpoint.ckpt")
    }

    /// The snapshot directory.
    pub fn vtk_dir(&self) -> PathBuf {
        self.dir.join("vtk")
    }
}

/// Everything a checkpoint holds: the run, the caller's metadata (e.g. how the specimen was
/// made), the wall-clock seconds spent so far and the snapshot series written so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint<R, M> {
    /// [`LabRun::KIND`] of the run.
    pub kind: String,
    /// Caller's metadata.
    pub meta: M,
    /// The run.
    pub run: R,
    /// Wall-clock seconds of the sessions before this checkpoint.
    pub seconds: f64,
    /// Periodic snapshots so far.
    pub series: Option<VtkSeries>,
    /// Event snapshots so far.
    pub events: Option<VtkSeries>,
}

/// A lab run with its outputs, fresh or resumed from a checkpoint.
pub struct Session<R, M> {
    state: Checkpoint<R, M>,
    /// The world at the highest peak not yet written as the `peak` event.
    pending_peak: Option<World>,
    resumed: bool,
}

impl<R: LabRun, M: Serialize + DeserializeOwned> Session<R, M> {
    /// A fresh session of `run`.
    pub fn new(run: R, meta: M, opts: &SessionOptions) -> Session<R, M> {
        let vtk = opts.vtk_dir();
        let series = (opts.vtk_every > 0).then(|| VtkSeries::new(&vtk, "series", opts.encoding));
        let events = opts.vtk_events.then(|| VtkSeries::new(&vtk, "events", opts.encoding));
        Session {
            state: Checkpoint { kind: R::KIND.into(), meta, run, seconds: 0.0, series, events },
            pending_peak: None,
            resumed: false,
        }
    }

    /// Resumes from `opts.checkpoint_path()`. A missing, truncated or corrupted file, a
    /// checkpoint of another test kind or an inconsistent state is an error naming the file.
    /// The snapshot settings of the checkpoint are kept (its series continue) but written
    /// into `opts`' directory.
    pub fn resume(opts: &SessionOptions) -> Result<Session<R, M>> {
        let path = opts.checkpoint_path();
        let bad = |reason: String| LabError::File { path: path.display().to_string(), reason };
        let text = read_text(&path).map_err(file_error)?;
        let payload = unseal(&path, &text, CHECKPOINT_FORMAT, CHECKPOINT_VERSION).map_err(file_error)?;
        #[derive(Deserialize)]
        struct Kind {
            kind: String,
        }
        let kind: Kind =
            serde_json::from_str(payload).map_err(|e| bad(format!("unreadable checkpoint: {e}")))?;
        if kind.kind != R::KIND {
            // The bending kind covers both bending commands (`3pb`, `senb`).
            let named =
                |k: &str| if k == "bend" { "bending (3pb or senb)".to_string() } else { format!("'{k}'") };
            return Err(bad(format!(
                "is a checkpoint of a {} test, not of a {} test",
                named(&kind.kind),
                named(R::KIND)
            )));
        }
        let mut state: Checkpoint<R, M> =
            serde_json::from_str(payload).map_err(|e| bad(format!("unreadable checkpoint: {e}")))?;
        state.run.world().check().map_err(|e| bad(format!("inconsistent state: {e}")))?;
        if state.run.reference().len() != state.run.world().particles().len() {
            return Err(bad("inconsistent state: reference positions do not match the particles".into()));
        }
        for s in [&mut state.series, &mut state.events].into_iter().flatten() {
            s.dir = opts.vtk_dir();
        }
        Ok(Session { state, pending_peak: None, resumed: true })
    }

    /// The caller's metadata.
    pub fn meta(&self) -> &M {
        &self.state.meta
    }

    /// The run in its current state.
    pub fn run_state(&self) -> &R {
        &self.state.run
    }

    /// True if this session was resumed from a checkpoint.
    pub fn is_resumed(&self) -> bool {
        self.resumed
    }

    fn snapshot(series: &mut Option<VtkSeries>, run: &R, world: &World, stem: &str) -> Result<()> {
        match series {
            Some(s) => s.write(world, Some(run.reference()), stem).map_err(file_error),
            None => Ok(()),
        }
    }

    fn flush_peak(&mut self) -> Result<()> {
        if let Some(w) = self.pending_peak.take() {
            Self::snapshot(&mut self.state.events, &self.state.run, &w, "peak")?;
        }
        Ok(())
    }

    /// Writes the checkpoint now (atomically), flushing a pending peak snapshot first.
    pub fn save_checkpoint(&mut self, opts: &SessionOptions, seconds_now: f64) -> Result<()> {
        self.flush_peak()?;
        let path = opts.checkpoint_path();
        let bad = |reason: String| LabError::File { path: path.display().to_string(), reason };
        self.state.seconds += seconds_now;
        let payload = serde_json::to_string(&self.state).map_err(|e| bad(e.to_string()));
        self.state.seconds -= seconds_now;
        let text = seal(CHECKPOINT_FORMAT, CHECKPOINT_VERSION, &payload?);
        std::fs::create_dir_all(&opts.dir).map_err(|e| bad(e.to_string()))?;
        write_atomic(&path, text.as_bytes()).map_err(file_error)
    }

    /// Steps the run to its end, writing snapshots and checkpoints as `opts` asks and calling
    /// `on_tick` after every step. Returns the finished run, the metadata and the wall-clock
    /// seconds of all sessions.
    pub fn run_to_end(
        mut self,
        opts: &SessionOptions,
        mut on_tick: impl FnMut(&R, &Tick),
    ) -> Result<(R, M, f64)> {
        let start = Instant::now();
        let mut stepper = Stepper::new();
        if !self.resumed && opts.vtk_every > 0 {
            let run = &self.state.run;
            Self::snapshot(&mut self.state.series, run, run.world(), &stem(run.steps()))?;
        }
        while !self.state.run.is_done() {
            let tick = self.state.run.step(&mut stepper)?;
            let run = &self.state.run;
            let steps = run.steps();
            if tick.new_peak && self.state.events.is_some() {
                match &mut self.pending_peak {
                    Some(w) => w.clone_from(run.world()),
                    None => self.pending_peak = Some(run.world().clone()),
                }
            }
            if tick.post_peak {
                Self::snapshot(&mut self.state.events, run, run.world(), "post_peak")?;
            }
            if opts.vtk_every > 0 && steps % opts.vtk_every == 0 {
                Self::snapshot(&mut self.state.series, run, run.world(), &stem(steps))?;
            }
            on_tick(run, &tick);
            if opts.checkpoint_every > 0 && steps % opts.checkpoint_every == 0 && !tick.done {
                self.save_checkpoint(opts, start.elapsed().as_secs_f64())?;
            }
        }
        self.flush_peak()?;
        let run = &self.state.run;
        Self::snapshot(&mut self.state.events, run, run.world(), "end")?;
        let seconds = self.state.seconds + start.elapsed().as_secs_f64();
        Ok((self.state.run, self.state.meta, seconds))
    }
}

/// Stem of the periodic snapshot at `step`.
fn stem(step: u64) -> String {
    format!("step{step:010}")
}
