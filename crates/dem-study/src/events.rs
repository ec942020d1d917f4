//! What a study tells its caller while it works: progress, files written, tables and
//! notices go out as [`StudyEvent`]s to the [`Observer`] of [`crate::StudyOptions`]; the
//! library itself prints nothing. `xtask` renders them on the terminal (with a progress bar),
//! `dem-py` hands them to Python, a program of your own does what it likes with them.

use std::path::PathBuf;
use std::sync::Arc;

/// Something a study reports.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StudyEvent {
    /// A study begins (one of several, for `all`, or the reference scale of another).
    Study {
        /// Its name.
        name: String,
        /// Its scale.
        scale: String,
    },
    /// The runs of a study are about to be run or read.
    RunsPlanned {
        /// What they are (`"UCS"`, `"elastic"`, ...).
        kind: String,
        /// How many.
        total: usize,
        /// Runs in parallel.
        jobs: usize,
    },
    /// A run is finished: computed now, or found in the cache or the records (`reused`).
    RunFinished {
        /// Runs finished so far, this one included.
        done: usize,
        /// Runs in all.
        total: usize,
        /// The run's id.
        id: String,
        /// Whether it succeeded.
        ok: bool,
        /// Found, not computed.
        reused: bool,
        /// Wall-clock seconds of this run (0 when reused).
        seconds: f64,
        /// Seconds since the runs began.
        elapsed: f64,
        /// Seconds still to go, from the cost of the runs still to come at the rate of the
        /// runs computed so far; `None` before the first computed run.
        eta: Option<f64>,
    },
    /// A file was written.
    Wrote(PathBuf),
    /// A figure was not drawn (no font, a drawing error); the numbers are still written.
    FigureSkipped(String),
    /// A table for the reader (what a command line prints on standard output).
    Table(String),
    /// A line of progress or a notice, in words.
    Note(String),
}

/// Receives a study's events. Called from the study's worker threads, so it must be
/// `Send + Sync`; a slow observer slows the study.
pub trait Observer: Send + Sync {
    /// One event.
    fn event(&self, event: &StudyEvent);
}

/// An observer that drops every event: the default of [`crate::StudyOptions`].
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {
    fn event(&self, _: &StudyEvent) {}
}

/// Any closure over an event is an observer.
impl<F: Fn(&StudyEvent) + Send + Sync> Observer for F {
    fn event(&self, event: &StudyEvent) {
        self(event)
    }
}

/// The observer a [`crate::StudyOptions`] carries: shared, cheap to clone.
#[derive(Clone)]
pub struct ObserverHandle(pub Arc<dyn Observer>);

impl ObserverHandle {
    /// Wraps an observer.
    pub fn new(observer: impl Observer + 'static) -> Self {
        ObserverHandle(Arc::new(observer))
    }

    /// Sends one event.
    pub fn send(&self, event: StudyEvent) {
        self.0.event(&event);
    }

    /// Sends a [`StudyEvent::Note`].
    pub fn note(&self, text: impl Into<String>) {
        self.send(StudyEvent::Note(text.into()));
    }

    /// Sends a [`StudyEvent::Wrote`].
    pub fn wrote(&self, path: impl Into<PathBuf>) {
        self.send(StudyEvent::Wrote(path.into()));
    }

    /// Sends [`StudyEvent::Wrote`] for each file a figure wrote, or
    /// [`StudyEvent::FigureSkipped`] with the reason it was not drawn.
    pub fn figure(&self, result: Result<Vec<PathBuf>, dem_plot::PlotError>) {
        match result {
            Ok(files) => files.into_iter().for_each(|f| self.wrote(f)),
            Err(e) => self.send(StudyEvent::FigureSkipped(e.to_string())),
        }
    }
}

impl Default for ObserverHandle {
    fn default() -> Self {
        ObserverHandle::new(Silent)
    }
}

impl std::fmt::Debug for ObserverHandle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ObserverHandle(..)")
    }
}

/// The plain-text line of an event, as a terminal shows it (tables as they are); `None` for
/// [`StudyEvent::RunFinished`] of a reused run, which is counted but not listed.
pub fn line(event: &StudyEvent) -> Option<String> {
    Some(match event {
        StudyEvent::Study { name, scale } => format!("== study {name} ({scale})"),
        StudyEvent::RunsPlanned { kind, total, jobs } => {
            format!("{total} {kind} runs on {jobs} job thread(s); finished runs are reused")
        }
        StudyEvent::RunFinished { reused: true, .. } => return None,
        StudyEvent::RunFinished { done, total, id, ok, seconds, elapsed, eta, .. } => {
            let status = if *ok { "done" } else { "FAILED" };
            let eta = eta.map_or(String::new(), |e| format!("   eta {e:>6.0} s"));
            format!(
                "  [{done:>3}/{total}] {id:<28} {status} in {seconds:>6.1} s   elapsed {elapsed:>6.0} s{eta}"
            )
        }
        StudyEvent::Wrote(path) => format!("wrote {}", path.display()),
        StudyEvent::FigureSkipped(reason) => format!("figure skipped: {reason}"),
        StudyEvent::Table(text) => text.trim_end().to_string(),
        StudyEvent::Note(text) => text.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn a_closure_observes_and_lines_read_as_a_terminal_shows_them() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let sink = seen.clone();
        let handle = ObserverHandle::new(move |e: &StudyEvent| sink.lock().unwrap().push(e.clone()));
        handle.note("hello");
        handle.figure(Err(dem_plot::PlotError::Font("no font".into())));
        handle.figure(Ok(vec![PathBuf::from("a.png")]));
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len(), 3);
        let lines: Vec<String> = seen.iter().filter_map(line).collect();
        assert_eq!(lines, vec!["hello", "figure skipped: no font", "wrote a.png"]);
        let reused = StudyEvent::RunFinished {
            done: 1,
            total: 2,
            id: "s1-intact".into(),
            ok: true,
            reused: true,
            seconds: 0.0,
            elapsed: 0.0,
            eta: None,
        };
        assert_eq!(line(&reused), None);
    }
}
