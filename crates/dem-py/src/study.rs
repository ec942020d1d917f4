//! Running the studies from Python: a shipped study by name or a study file, with the GIL
//! released and the study's events (progress, files written, tables, notes) handed to a
//! Python callback as dicts; the files written and the tables are returned.

use crate::arrays::to_python;
use crate::errors::{invalid, ToPyErr};
use crate::material::PyMaterial;
use dem_study::events::{line, Observer, ObserverHandle, StudyEvent};
use dem_study::{StudyError, StudyOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// A study error as a Python exception: the crates' errors as everywhere, runs that failed
/// `RuntimeError`, the rest (options, study files) `ValueError`.
fn study_error(e: StudyError) -> PyErr {
    match e {
        StudyError::Lab(e) => e.to_py_err(),
        StudyError::Pack(e) => e.to_py_err(),
        StudyError::Defects(e) => e.to_py_err(),
        StudyError::Core(e) => e.to_py_err(),
        StudyError::Failed(m) => pyo3::exceptions::PyRuntimeError::new_err(m),
        other => pyo3::exceptions::PyValueError::new_err(other.to_string()),
    }
}

/// What a run of a study gathered for its caller.
#[derive(Default)]
struct Gathered {
    files: Vec<PathBuf>,
    tables: Vec<String>,
}

/// Hands each event to the Python callback (taking the GIL in the study's worker thread) and
/// keeps the files and tables.
struct PyObserver {
    callback: Option<Py<PyAny>>,
    verbose: bool,
    gathered: Arc<Mutex<Gathered>>,
}

/// An event as a dict: `kind` and the event's fields (seconds in s).
fn event_dict<'py>(py: Python<'py>, e: &StudyEvent) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match e {
        StudyEvent::Study { name, scale } => {
            d.set_item("kind", "study")?;
            d.set_item("name", name)?;
            d.set_item("scale", scale)?;
        }
        StudyEvent::RunsPlanned { kind, total, jobs } => {
            d.set_item("kind", "runs_planned")?;
            d.set_item("runs", kind)?;
            d.set_item("total", total)?;
            d.set_item("jobs", jobs)?;
        }
        StudyEvent::RunFinished { done, total, id, ok, reused, seconds, elapsed, eta } => {
            d.set_item("kind", "run_finished")?;
            d.set_item("done", done)?;
            d.set_item("total", total)?;
            d.set_item("id", id)?;
            d.set_item("ok", ok)?;
            d.set_item("reused", reused)?;
            d.set_item("seconds", seconds)?;
            d.set_item("elapsed", elapsed)?;
            d.set_item("eta", eta)?;
        }
        StudyEvent::Wrote(path) => {
            d.set_item("kind", "wrote")?;
            d.set_item("path", path)?;
        }
        StudyEvent::FigureSkipped(reason) => {
            d.set_item("kind", "figure_skipped")?;
            d.set_item("reason", reason)?;
        }
        StudyEvent::Table(text) => {
            d.set_item("kind", "table")?;
            d.set_item("text", text)?;
        }
        StudyEvent::Note(text) => {
            d.set_item("kind", "note")?;
            d.set_item("text", text)?;
        }
        other => {
            d.set_item("kind", "other")?;
            d.set_item("text", format!("{other:?}"))?;
        }
    }
    if let Some(text) = line(e) {
        d.set_item("line", text)?;
    }
    Ok(d)
}

impl Observer for PyObserver {
    fn event(&self, e: &StudyEvent) {
        {
            let mut g = self.gathered.lock().unwrap_or_else(|p| p.into_inner());
            match e {
                StudyEvent::Wrote(path) => g.files.push(path.clone()),
                StudyEvent::Table(text) => g.tables.push(text.clone()),
                _ => {}
            }
        }
        let text = if self.verbose { line(e) } else { None };
        if text.is_none() && self.callback.is_none() {
            return;
        }
        Python::attach(|py| {
            // Python's own stderr, so that a notebook shows the lines.
            if let Some(text) = text {
                let r = py
                    .import("sys")
                    .and_then(|sys| sys.getattr("stderr")?.call_method1("write", (text + "\n",)));
                if let Err(err) = r {
                    err.write_unraisable(py, None);
                }
            }
            if let Some(cb) = &self.callback {
                let r = event_dict(py, e).and_then(|d| cb.call1(py, (d,)).map(|_| ()));
                // A callback's exception cannot stop the worker threads: it is reported
                // (sys.unraisablehook) and the study goes on.
                if let Err(err) = r {
                    err.write_unraisable(py, None);
                }
            }
        });
    }
}

/// The data root: `root`, else the current directory if it holds `studies/`, else the
/// checkout the package was built in (or `CERAMDEM_ROOT`).
fn data_root(root: Option<PathBuf>) -> PyResult<PathBuf> {
    let root = match root {
        Some(r) => r,
        None => {
            let cwd =
                std::env::current_dir().map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
            if cwd.join("studies").is_dir() {
                cwd
            } else {
                dem_study::project_root()
            }
        }
    };
    if !root.join("studies").is_dir() {
        return Err(invalid(
            "root",
            root.display(),
            "a folder holding studies/ (a ceramdem checkout; run from it or pass root=)",
        ));
    }
    Ok(root)
}

/// Runs a study and returns `{"files": [...], "tables": [...]}` (the files written, the
/// tables a terminal would print). `study` is a shipped study's name (`"fig11"`, ...; the
/// file `studies/<name>.json` under `root`) or the path of a study file. `scale` is
/// `"quick"`, `"full"` or `"paper"`; `seeds` (the first K seeds) overrides the scale's;
/// `jobs` runs in parallel. Runs are cached under `out` (default `<root>/studies/out`) and
/// the committed records under `records` (default `<root>/studies/results`) are read
/// first, so a study whose runs are all recorded redraws in seconds. `levels` picks
/// sensitivity levels. `progress(event)` is called with a dict per event (`kind`:
/// "study", "runs_planned", "run_finished" with `done`, `total`, `id`, `seconds` (s),
/// `eta` (s); "wrote" with `path`; "table", "note" with `text`; each with the terminal's
/// `line`); `verbose=True` writes those lines to `sys.stderr`. `root` (default: the current
/// directory if it holds `studies/`, else the checkout the package was built in) is the
/// folder holding `studies/`. The GIL is released while the study runs; an interrupted
/// study keeps its finished runs and resumes when run again. Raises `ValueError` for a bad
/// option or study file, `RuntimeError` when runs fail.
#[pyfunction]
#[pyo3(signature = (study, *, scale="quick", seeds=None, jobs=1, out=None, records=None, levels=None, allow_dirty=false, root=None, progress=None, verbose=false))]
#[allow(clippy::too_many_arguments)]
pub fn run_study<'py>(
    py: Python<'py>,
    study: &str,
    scale: &str,
    seeds: Option<usize>,
    jobs: usize,
    out: Option<PathBuf>,
    records: Option<PathBuf>,
    levels: Option<Vec<String>>,
    allow_dirty: bool,
    root: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !matches!(scale, "quick" | "full" | "paper") {
        return Err(invalid("scale", scale, "\"quick\", \"full\" or \"paper\""));
    }
    if jobs == 0 {
        return Err(invalid("jobs", jobs, ">= 1"));
    }
    if seeds == Some(0) {
        return Err(invalid("seeds", 0, ">= 1 (the first K seeds)"));
    }
    let root = data_root(root)?;
    let file = if Path::new(study).is_file() {
        PathBuf::from(study)
    } else {
        let named = root.join("studies").join(format!("{study}.json"));
        if !dem_study::spec::file_name_safe(study) || !named.is_file() {
            return Err(invalid(
                "study",
                study,
                &format!("a study file, or a study name with a file in {}", root.join("studies").display()),
            ));
        }
        named
    };
    let gathered = Arc::new(Mutex::new(Gathered::default()));
    let observer = PyObserver { callback: progress, verbose, gathered: gathered.clone() };
    let opts = StudyOptions {
        levels,
        records: records.unwrap_or_else(|| root.join(dem_study::records::DEFAULT_DIR)),
        allow_dirty,
        observer: ObserverHandle(Arc::new(observer)),
        ..StudyOptions::local(scale, seeds, jobs)
    };
    let out = out.unwrap_or_else(|| root.join("studies/out"));
    let result = py.detach(|| dem_study::catalogue::run_file(&file, &opts, &out));
    result.map_err(study_error)?;
    let g = gathered.lock().unwrap_or_else(|p| p.into_inner());
    let d = PyDict::new(py);
    d.set_item("files", g.files.clone())?;
    d.set_item("tables", g.tables.clone())?;
    Ok(d)
}

/// Calibrates micro-parameters against target macro-properties (the search of `cargo xtask
/// calibrate`): `targets` is a targets file (`studies/targets/table1.json` and its kind),
/// `scale` one of its scales, `seeds` (the first K seeds) overrides the scale's, `budget`
/// (evaluations at most) the file's, `jobs` lab runs run in parallel. Lab runs are cached
/// under `<out>/calibrate-<name>/<scale>/` (default `out`: `<root>/studies/out`), so a killed
/// calibration run again replays its finished runs. `progress(event)` gets the study events
/// as `run_study` does, plus one dict per evaluation (`kind` "evaluation", `index`,
/// `variables`, `measured` (SI), `residuals` (in tolerance units), `cost`, `error`).
/// Returns a dict: `name`, `status`, `material` (a `Material` with its genesis material,
/// ready for `pack`), `best` (the index of the best evaluation), `unmet` (targets missed),
/// `evaluations` (dicts as above), `seeds`, `seconds` (s), `dir` (the outputs). The GIL is
/// released while it runs. Raises `ValueError` for a bad option or targets file.
#[pyfunction]
#[pyo3(signature = (targets, *, scale="quick", seeds=None, budget=None, jobs=1, out=None, root=None, progress=None, verbose=false))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    targets: PathBuf,
    scale: &str,
    seeds: Option<usize>,
    budget: Option<usize>,
    jobs: usize,
    out: Option<PathBuf>,
    root: Option<PathBuf>,
    progress: Option<Py<PyAny>>,
    verbose: bool,
) -> PyResult<Bound<'py, PyDict>> {
    crate::errors::must_exist(&targets)?;
    let root = data_root(root).unwrap_or_else(|_| dem_study::project_root());
    let callback = progress.as_ref().map(|p| p.clone_ref(py));
    let observer = PyObserver { callback: progress, verbose, gathered: Arc::default() };
    let opts = StudyOptions {
        observer: ObserverHandle(Arc::new(observer)),
        ..StudyOptions::local(scale, seeds, jobs)
    };
    let out = out.unwrap_or_else(|| root.join("studies/out"));
    let mut on_evaluation = |e: &dem_tests::calibrate::Evaluation| {
        if let Some(cb) = &callback {
            Python::attach(|py| {
                let r = to_python(py, e).and_then(|d| {
                    d.set_item("kind", "evaluation")?;
                    cb.call1(py, (d,)).map(|_| ())
                });
                if let Err(err) = r {
                    err.write_unraisable(py, None);
                }
            });
        }
    };
    let done = py
        .detach(|| {
            dem_study::calibration::run(&targets, scale, seeds, budget, &out, &opts, &mut on_evaluation)
        })
        .map_err(study_error)?;
    let r = &done.report;
    let d = PyDict::new(py);
    d.set_item("name", &done.name)?;
    d.set_item("status", to_python(py, &r.status)?)?;
    let set: dem_study::specimen_material::MaterialSet =
        serde_json::from_str(&std::fs::read_to_string(done.dir.join("set.json")).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", done.dir.join("set.json").display()))
        })?)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    d.set_item(
        "material",
        PyMaterial {
            material: set.material,
            genesis: set.genesis,
            name: Some(set.name),
            note: Some(set.note),
        },
    )?;
    d.set_item("best", r.best)?;
    d.set_item("unmet", r.unmet.clone())?;
    d.set_item("evaluations", to_python(py, &r.evaluations)?)?;
    d.set_item("seeds", done.seeds.clone())?;
    d.set_item("seconds", done.seconds)?;
    d.set_item("dir", &done.dir)?;
    Ok(d)
}
