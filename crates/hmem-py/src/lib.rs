//! Python bindings of hmem: the extension module `hmem._hmem`, re-exported by the Python
//! package `hmem` (python/hmem/__init__.py). Thin on purpose: scenes are parsed and validated
//! by `hmem_io` exactly as the `hmem` command does, solved by `hmem_io::Job::run` /
//! `hmem_solver::curve`, and summarised by `hmem_io::outcome_summary`; this crate only
//! converts types and errors.
//!
//! Every solve runs on a thread of its own while the calling thread waits with the GIL
//! released and checks for signals every `POLL` (20 ms): Ctrl-C raises `KeyboardInterrupt` within
//! that time, sets the stop flag that a history's progress and a sweep's next point read,
//! and returns without waiting for the solve to notice. Progress callbacks are called from
//! the solving thread (taking the GIL for the call), at most every `CALLBACK_INTERVAL` (0.1 s).
//! Scenes, results, failures and curves pickle (`__reduce__`), so that an executor can send
//! them between processes.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use hmem_io::{IoError, Job, Outcome};
use hmem_solver::{ErrorKind, Fields, Scalar, SolverError as SolveError};
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use rayon::prelude::*;

create_exception!(
    hmem,
    SceneError,
    PyValueError,
    "The scene is wrong (does not parse, wrong type, unknown key, or a value breaks a \
     constraint). `.path` is the JSON path of the field at fault (empty for the top level), \
     `.message` the message without file and path; str() is the `hmem` command's message."
);
create_exception!(
    hmem,
    SolverError,
    PyRuntimeError,
    "The solver failed (or the scene has no solution); str() is the solver's message."
);
create_exception!(
    hmem,
    AboveLimitPressure,
    SolverError,
    "The pressure is above the limit pressure: no equilibrium under load control. \
     `.pressure` and `.limit_pressure` give both."
);

/// A scene error as `SceneError` (with `.path`, `.message`, `.file`); a file that cannot be
/// read as `OSError`.
fn io_error(py: Python<'_>, e: IoError) -> PyErr {
    match &e {
        IoError::Scene {
            file,
            path,
            message,
        } => {
            let err = SceneError::new_err(e.to_string());
            let value = err.value(py);
            let file = file.as_ref().map(|f| f.display().to_string());
            let set = value
                .setattr("path", path.as_str())
                .and_then(|_| value.setattr("message", message.as_str()))
                .and_then(|_| value.setattr("file", file));
            match set {
                Ok(()) => err,
                Err(e) => e,
            }
        }
        IoError::Read { .. } | IoError::Write { .. } => PyOSError::new_err(e.to_string()),
    }
}

/// `AboveLimitPressure` (with `.pressure`, `.limit_pressure`) or `SolverError`.
fn solver_error(py: Python<'_>, e: SolveError) -> PyErr {
    match *e.root() {
        SolveError::AboveLimitPressure {
            pressure,
            limit_pressure,
        } => {
            let err = AboveLimitPressure::new_err(e.to_string());
            let value = err.value(py);
            let set = value
                .setattr("pressure", pressure)
                .and_then(|_| value.setattr("limit_pressure", limit_pressure));
            match set {
                Ok(()) => err,
                Err(e) => e,
            }
        }
        _ if e.kind() == ErrorKind::InvalidInput => PyValueError::new_err(e.to_string()),
        _ => SolverError::new_err(e.to_string()),
    }
}

/// Python's `json.loads(text)`.
fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A validated scene (docs/scene.md).
///
/// `Scene(source)` takes a dict (the JSON object), a JSON text (a str starting with `{`),
/// or a path (str or os.PathLike) to a scene file. It is parsed and validated exactly as by
/// `hmem run`; errors raise `SceneError` with the same message as the command (a file's
/// errors name the file, as the command's do) and `OSError` if the file cannot be read.
#[pyclass(frozen, module = "hmem", name = "Scene")]
struct PyScene {
    scene: hmem_io::Scene,
    job: Job,
    file: Option<PathBuf>,
}

impl PyScene {
    fn from_text(py: Python<'_>, text: &str) -> PyResult<Self> {
        let scene = hmem_io::parse_scene(text).map_err(|e| io_error(py, e))?;
        let job = scene.to_job().map_err(|e| io_error(py, e))?;
        Ok(Self {
            scene,
            job,
            file: None,
        })
    }

    fn from_file(py: Python<'_>, file: PathBuf) -> PyResult<Self> {
        let scene = hmem_io::load_scene(&file).map_err(|e| io_error(py, e))?;
        let job = scene.to_job().map_err(|e| io_error(py, e.in_file(&file)))?;
        Ok(Self {
            scene,
            job,
            file: Some(file),
        })
    }

    /// A `Scene`, or anything `Scene(...)` accepts.
    fn extract(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        let py = source.py();
        if let Ok(s) = source.cast::<PyScene>() {
            let s = s.get();
            return Ok(Self {
                scene: s.scene.clone(),
                job: s.job.clone(),
                file: s.file.clone(),
            });
        }
        if source.is_instance_of::<PyDict>() {
            let text: String = py
                .import("json")?
                .call_method1("dumps", (source,))?
                .extract()?;
            return Self::from_text(py, &text);
        }
        if let Ok(s) = source.cast::<PyString>() {
            let s = s.to_str()?;
            if s.trim_start().starts_with('{') {
                return Self::from_text(py, s);
            }
            return Self::from_file(py, PathBuf::from(s));
        }
        let os = py.import("os")?;
        if source.is_instance(&os.getattr("PathLike")?)? {
            let path: PathBuf = source.extract()?;
            return Self::from_file(py, path);
        }
        Err(PyTypeError::new_err(format!(
            "a scene is a dict, a JSON text or a path, got {}",
            source.get_type().name()?
        )))
    }
}

#[pymethods]
impl PyScene {
    #[new]
    fn new(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::extract(source)
    }

    /// The scene's title, if any.
    #[getter]
    fn title(&self) -> Option<String> {
        self.scene.title.clone()
    }

    /// The file the scene was read from, if it was.
    #[getter]
    fn file(&self) -> Option<String> {
        self.file.as_ref().map(|f| f.display().to_string())
    }

    /// True for a scene with `time` (a creep history).
    #[getter]
    fn is_history(&self) -> bool {
        self.job.history.is_some()
    }

    /// The scene as a dict, defaults filled in (`Scene(scene.to_dict())` is the same scene).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text =
            serde_json::to_string(&self.scene).map_err(|e| PyValueError::new_err(e.to_string()))?;
        json_loads(py, &text)
    }

    /// The scene as JSON text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.scene).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Pickles as its JSON text and file name (validated again when unpickled).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("hmem._hmem")?.getattr("_scene_from_state")?;
        let file = self.file.as_ref().map(|f| f.display().to_string());
        PyTuple::new(
            py,
            [
                restore,
                PyTuple::new(
                    py,
                    [
                        self.to_json()?.into_pyobject(py)?.into_any(),
                        file.into_pyobject(py)?.into_any(),
                    ],
                )?
                .into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        match (&self.file, &self.scene.title) {
            (Some(f), _) => format!("Scene({:?})", f.display().to_string()),
            (None, Some(t)) => format!("Scene(<{t:?}>)"),
            (None, None) => "Scene(<untitled>)".into(),
        }
    }
}

/// Unpickles a `Scene` (its `__reduce__`).
#[pyfunction]
#[pyo3(signature = (json, file = None))]
fn _scene_from_state(py: Python<'_>, json: &str, file: Option<PathBuf>) -> PyResult<PyScene> {
    let mut scene = PyScene::from_text(py, json)?;
    scene.file = file;
    Ok(scene)
}

/// The fields of one equilibrium as a dict of float64 arrays on the reference radii `R`,
/// named as in `fields.csv` (the solver's one list of columns).
fn fields_dict<'py>(py: Python<'py>, f: &Fields) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values) in f.columns() {
        d.set_item(name, PyArray1::from_slice(py, values))?;
    }
    Ok(d)
}

/// The series of a history as a dict named as in `history.csv`: a float64 array per column
/// (`None` for a column the method does not compute), and `wrinkled` and `slack`, a list
/// of intervals per step.
fn history_dict<'py>(py: Python<'py>, h: &hmem_solver::History) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, values) in h.columns() {
        let values: Option<Vec<f64>> = values.into_iter().collect();
        match values {
            Some(v) => d.set_item(name, v.into_pyarray(py))?,
            None => d.set_item(name, py.None())?,
        }
    }
    for (z, name) in hmem_solver::ZONE_NAMES.iter().enumerate() {
        let zones: Vec<Vec<(f64, f64)>> = h
            .points
            .iter()
            .map(|p| p.zones()[z].iter().map(|w| (w[0], w[1])).collect())
            .collect();
        d.set_item(name, zones)?;
    }
    Ok(d)
}

/// The result of `hmem.run`: the summary (the `hmem run --summary` object, `to_dict()`),
/// its values as attributes, the fields, and for a history the series over time.
#[pyclass(frozen, module = "hmem", name = "Result")]
struct PyResult_ {
    summary_json: String,
    summary: Py<PyDict>,
    fields: Option<Py<PyDict>>,
    history: Option<Py<PyDict>>,
    snapshots: Option<Py<PyList>>,
}

impl PyResult_ {
    fn build(py: Python<'_>, scene: &hmem_io::Scene, outcome: &Outcome) -> PyResult<Self> {
        let summary_json = hmem_io::outcome_summary(scene, outcome).to_string();
        let summary = json_loads(py, &summary_json)?
            .cast_into::<PyDict>()?
            .unbind();
        let (fields, history, snapshots) = match outcome {
            Outcome::Equilibrium(report) => (
                Some(fields_dict(py, &report.equilibrium.fields)?.unbind()),
                None,
                None,
            ),
            Outcome::History(h) => {
                let fields = match &h.initial {
                    Some(report) => Some(fields_dict(py, &report.equilibrium.fields)?.unbind()),
                    None => None,
                };
                let series = history_dict(py, &h.history)?;
                let snaps = PyList::empty(py);
                for (t, eq) in h.history.snapshot_times.iter().zip(&h.history.snapshots) {
                    snaps.append((*t, fields_dict(py, &eq.fields)?))?;
                }
                (fields, Some(series.unbind()), Some(snaps.unbind()))
            }
        };
        Ok(Self {
            summary_json,
            summary,
            fields,
            history,
            snapshots,
        })
    }

    /// A result of only the summary `columns` (`hmem.sweep(columns=...)`): no fields.
    fn of_scalars(py: Python<'_>, columns: &[Scalar], values: &[Option<f64>]) -> PyResult<Self> {
        let map: serde_json::Map<String, serde_json::Value> = columns
            .iter()
            .zip(values)
            .map(|(c, v)| (c.name().to_string(), serde_json::json!(v)))
            .collect();
        let summary_json = serde_json::Value::Object(map).to_string();
        // Built directly, not parsed back from the text, with the same values: a float is
        // exact either way, and a missing or non-finite one is None, as JSON null loads.
        let summary = PyDict::new(py);
        for (c, v) in columns.iter().zip(values) {
            summary.set_item(c.name(), v.filter(|x| x.is_finite()))?;
        }
        let summary = summary.unbind();
        Ok(Self {
            summary_json,
            summary,
            fields: None,
            history: None,
            snapshots: None,
        })
    }

    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        Ok(self
            .summary
            .bind(py)
            .get_item(key)?
            .unwrap_or_else(|| py.None().into_bound(py)))
    }
}

#[pymethods]
impl PyResult_ {
    /// The summary: the same object as `hmem run --summary` prints (fresh copy).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.summary_json)
    }

    /// The summary as JSON text, as `hmem run --summary` prints it.
    fn to_json(&self) -> String {
        self.summary_json.clone()
    }

    /// Always True (a `Failure` in a sweep has False).
    #[getter]
    fn ok(&self) -> bool {
        true
    }

    /// The fields of the equilibrium (for a history: at t = 0; None when there is none),
    /// a dict of float64 arrays: radius, r, z, phi, lambda1, lambda2, lambda3, s1, s2,
    /// sigma1, sigma2.
    #[getter]
    fn fields(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.fields.as_ref().map(|f| f.clone_ref(py))
    }

    /// For a history: a dict of arrays over the accepted steps (time, pressure,
    /// pole_stretch, pole_height, volume, limit_pressure, min_dissipation_rate as float64;
    /// wrinkled as a list of interval lists). None for an equilibrium.
    #[getter]
    fn history(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.history.as_ref().map(|f| f.clone_ref(py))
    }

    /// For a history: a list of (time, fields) at the output times. None for an equilibrium.
    #[getter]
    fn snapshots(&self, py: Python<'_>) -> Option<Py<PyList>> {
        self.snapshots.as_ref().map(|f| f.clone_ref(py))
    }

    #[getter]
    fn is_history(&self) -> bool {
        self.history.is_some()
    }

    #[getter]
    fn title<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "title")
    }
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "pressure")
    }
    #[getter]
    fn pole_stretch<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "pole_stretch")
    }
    #[getter]
    fn pole_height<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "pole_height")
    }
    #[getter]
    fn volume<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "volume")
    }
    #[getter]
    fn limit_pressure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "limit_pressure")
    }
    #[getter]
    fn limit_pole_stretch<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "limit_pole_stretch")
    }
    #[getter]
    fn wrinkled<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "wrinkled")
    }
    #[getter]
    fn slack<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "slack")
    }
    #[getter]
    fn error_estimate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "error_estimate")
    }
    /// "completed" or "instability" for a history; None for an equilibrium.
    #[getter]
    fn status<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "status")
    }
    /// The time equilibrium was lost; None if it was not (or for an equilibrium).
    #[getter]
    fn instability_time<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "instability_time")
    }

    /// Pickles as the summary's JSON text and the arrays.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("hmem._hmem")?.getattr("_result_from_state")?;
        let opt = |x: &Option<Py<PyDict>>| -> Bound<'py, PyAny> {
            x.as_ref().map_or_else(
                || py.None().into_bound(py),
                |d| d.bind(py).clone().into_any(),
            )
        };
        let snapshots = self.snapshots.as_ref().map_or_else(
            || py.None().into_bound(py),
            |d| d.bind(py).clone().into_any(),
        );
        // The summary dict travels too: pickle's own dicts load faster than JSON text is
        // parsed, which is most of a scalar result's cost in an executor sweep.
        let args = PyTuple::new(
            py,
            [
                self.summary_json.clone().into_pyobject(py)?.into_any(),
                opt(&self.fields),
                opt(&self.history),
                snapshots,
                self.summary.bind(py).clone().into_any(),
            ],
        )?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let s = self.summary.bind(py);
        let get = |k: &str| -> PyResult<String> {
            Ok(match s.get_item(k)? {
                Some(v) => v.repr()?.to_string(),
                None => "None".into(),
            })
        };
        Ok(format!(
            "Result(pressure={}, pole_stretch={}, pole_height={}, limit_pressure={}{})",
            get("pressure")?,
            get("pole_stretch")?,
            get("pole_height")?,
            get("limit_pressure")?,
            if self.history.is_some() {
                format!(", status={}", get("status")?)
            } else {
                String::new()
            }
        ))
    }
}

/// Unpickles a `Result` (its `__reduce__`).
#[pyfunction]
#[pyo3(signature = (summary_json, fields, history, snapshots, summary = None))]
fn _result_from_state(
    py: Python<'_>,
    summary_json: String,
    fields: Option<Py<PyDict>>,
    history: Option<Py<PyDict>>,
    snapshots: Option<Py<PyList>>,
    summary: Option<Py<PyDict>>,
) -> PyResult<PyResult_> {
    let summary = match summary {
        Some(s) => s,
        None => json_loads(py, &summary_json)?
            .cast_into::<PyDict>()?
            .unbind(),
    };
    Ok(PyResult_ {
        summary_json,
        summary,
        fields,
        history,
        snapshots,
    })
}

/// A failed point of `hmem.sweep`: `.error` is the exception that `hmem.run` would have
/// raised, `.index` the point's position.
#[pyclass(frozen, module = "hmem", name = "Failure")]
struct PyFailure {
    #[pyo3(get)]
    error: Py<PyAny>,
    #[pyo3(get)]
    index: usize,
}

#[pymethods]
impl PyFailure {
    /// `Failure(error, index)`: what a sweep puts in place of a point that failed.
    #[new]
    fn new(error: Py<PyAny>, index: usize) -> Self {
        Self { error, index }
    }

    /// Pickles as `Failure(error, index)` (the exception pickles with its attributes).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(
            py,
            [
                me.error.bind(py).clone(),
                me.index.into_pyobject(py)?.into_any(),
            ],
        )?;
        PyTuple::new(py, [slf.get_type().into_any(), args.into_any()])
    }

    /// Always False (a `Result` has True).
    #[getter]
    fn ok(&self) -> bool {
        false
    }

    /// Raises the error.
    fn raise_error(&self, py: Python<'_>) -> PyResult<()> {
        Err(PyErr::from_value(self.error.bind(py).clone()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Failure(index={}, error={})",
            self.index,
            self.error.bind(py).repr()?
        ))
    }
}

/// An equilibrium curve P(pole stretch) of `hmem.curve`: float64 arrays and the limit point.
#[pyclass(frozen, module = "hmem", name = "Curve")]
struct PyCurve {
    #[pyo3(get)]
    pole_stretch: Py<PyArray1<f64>>,
    #[pyo3(get)]
    pressure: Py<PyArray1<f64>>,
    #[pyo3(get)]
    pole_height: Py<PyArray1<f64>>,
    #[pyo3(get)]
    volume: Py<PyArray1<f64>>,
    /// The limit point: dict with pressure, pole_stretch, pole_height, volume.
    #[pyo3(get)]
    limit: Py<PyDict>,
    #[pyo3(get)]
    limit_pressure: f64,
    #[pyo3(get)]
    limit_pole_stretch: f64,
}

/// Unpickles a `Curve` (its `__reduce__`).
#[pyfunction]
fn _curve_from_state(
    py: Python<'_>,
    pole_stretch: Py<PyArray1<f64>>,
    pressure: Py<PyArray1<f64>>,
    pole_height: Py<PyArray1<f64>>,
    volume: Py<PyArray1<f64>>,
    limit: Py<PyDict>,
) -> PyResult<PyCurve> {
    let l = limit.bind(py);
    let get = |k: &str| -> PyResult<f64> {
        l.get_item(k)?
            .ok_or_else(|| PyValueError::new_err(format!("a curve's limit has no `{k}`")))?
            .extract()
    };
    Ok(PyCurve {
        limit_pressure: get("pressure")?,
        limit_pole_stretch: get("pole_stretch")?,
        pole_stretch,
        pressure,
        pole_height,
        volume,
        limit,
    })
}

#[pymethods]
impl PyCurve {
    /// Pickles as its arrays and limit point.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("hmem._hmem")?.getattr("_curve_from_state")?;
        let args = PyTuple::new(
            py,
            [
                self.pole_stretch.bind(py).clone().into_any(),
                self.pressure.bind(py).clone().into_any(),
                self.pole_height.bind(py).clone().into_any(),
                self.volume.bind(py).clone().into_any(),
                self.limit.bind(py).clone().into_any(),
            ],
        )?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.pressure.bind(py).len().unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Curve({} points, limit_pressure={}, limit_pole_stretch={})",
            self.__len__(py),
            self.limit_pressure,
            self.limit_pole_stretch
        )
    }
}

/// How often the waiting thread checks for signals (Ctrl-C latency).
const POLL: Duration = Duration::from_millis(20);

/// The least time between two calls of a progress callback (the first and the last
/// progress are always reported).
const CALLBACK_INTERVAL: Duration = Duration::from_millis(100);

/// Runs `work` on a thread of its own and waits for it with the GIL released, checking
/// for signals every [`POLL`]. On a signal (Ctrl-C: `KeyboardInterrupt`) `stop` is set, so
/// that the work ends at its next check, and the error is returned at once.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    work: impl FnOnce() -> T + Send + 'static,
) -> PyResult<T> {
    let (send, receive) = mpsc::channel();
    std::thread::Builder::new()
        .name("hmem-solve".into())
        .spawn(move || {
            let _ = send.send(work());
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
    // A receiver is not Sync; the mutex makes a reference to it sendable to `detach`.
    let receive = Mutex::new(receive);
    loop {
        let received = py.detach(|| match receive.lock() {
            Ok(r) => r.recv_timeout(POLL),
            Err(_) => Err(mpsc::RecvTimeoutError::Disconnected),
        });
        match received {
            Ok(value) => return Ok(value),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the solver thread ended without a result",
                ));
            }
        }
    }
}

/// A Python progress callback called from a solving thread: rate-limited, with the first
/// error it raises kept (and the work stopped) to be raised by the caller.
struct Callback {
    function: Option<Py<PyAny>>,
    last: Mutex<Option<Instant>>,
    error: Mutex<Option<PyErr>>,
    stop: Arc<AtomicBool>,
}

impl Callback {
    fn new(function: Option<Py<PyAny>>, stop: &Arc<AtomicBool>) -> Self {
        Self {
            function,
            last: Mutex::new(None),
            error: Mutex::new(None),
            stop: Arc::clone(stop),
        }
    }

    /// Calls `function(a, b)` unless it was called less than [`CALLBACK_INTERVAL`] ago
    /// (`force`: call anyway).
    fn call(&self, a: f64, b: f64, force: bool, as_int: bool) {
        let Some(function) = &self.function else {
            return;
        };
        {
            let Ok(mut last) = self.last.lock() else {
                return;
            };
            let now = Instant::now();
            if !force && last.is_some_and(|l| now.duration_since(l) < CALLBACK_INTERVAL) {
                return;
            }
            *last = Some(now);
        }
        Python::attach(|py| {
            let called = if as_int {
                function.call1(py, (a as usize, b as usize))
            } else {
                function.call1(py, (a, b))
            };
            if let Err(e) = called {
                self.stop.store(true, Ordering::Relaxed);
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
            }
        });
    }

    fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }
}

/// A stop flag read as a history's progress.
fn until(stop: &AtomicBool) -> ControlFlow<()> {
    if stop.load(Ordering::Relaxed) {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

/// The solver's error, or `KeyboardInterrupt` for a solve stopped by the flag.
fn solve_error(py: Python<'_>, e: SolveError) -> PyErr {
    if matches!(e, SolveError::Interrupted { .. }) {
        return PyKeyboardInterrupt::new_err(e.to_string());
    }
    solver_error(py, e)
}

/// Parses summary column names.
fn parse_columns(columns: Option<Vec<String>>) -> PyResult<Option<Vec<Scalar>>> {
    columns
        .map(|names| {
            names
                .iter()
                .map(|n| {
                    Scalar::from_name(n).ok_or_else(|| {
                        let all: Vec<&str> = Scalar::ALL.iter().map(|s| s.name()).collect();
                        PyValueError::new_err(format!(
                            "no column `{n}` (there are {})",
                            all.join(", ")
                        ))
                    })
                })
                .collect()
        })
        .transpose()
}

/// Solves a scene (a `Scene` or anything `Scene(...)` accepts), as `hmem run` does, with
/// the GIL released; Ctrl-C raises `KeyboardInterrupt` (a history stops at its next step).
/// `callback(t, end)` is called from the solving thread as a history goes. Raises
/// `SceneError`, `AboveLimitPressure` or `SolverError`.
#[pyfunction]
#[pyo3(signature = (scene, callback = None))]
fn _run(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    callback: Option<Py<PyAny>>,
) -> PyResult<PyResult_> {
    let scene = PyScene::extract(scene)?;
    let job = scene.job.clone();
    let end = job.history.as_ref().map_or(0.0, |h| h.end);
    let stop = Arc::new(AtomicBool::new(false));
    let cb = Arc::new(Callback::new(callback, &stop));
    let (flag, report) = (Arc::clone(&stop), Arc::clone(&cb));
    let outcome = interruptible(py, &stop, move || {
        let outcome = job.run_until(&mut |t| {
            report.call(t, end, false, false);
            until(&flag)
        });
        if outcome.is_ok() && end > 0.0 {
            report.call(end, end, true, false);
        }
        outcome
    })?;
    if let Some(e) = cb.take_error() {
        return Err(e);
    }
    let outcome = outcome.map_err(|e| solve_error(py, e))?;
    PyResult_::build(py, &scene.scene, &outcome)
}

/// Traces the equilibrium curve through the limit point, as `hmem curve` does (the scene's
/// pressure or pole stretch is ignored): `points` in [2, 100000], the flat state included;
/// `overshoot` > 0 is how far to go as a multiple of the limit point's pole stretch minus
/// the pre-stretch. `callback(done, points)` is called from the solving thread as points
/// are traced. Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scene, points = 81, overshoot = 1.5, callback = None))]
fn curve(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    points: usize,
    overshoot: f64,
    callback: Option<Py<PyAny>>,
) -> PyResult<PyCurve> {
    // `hmem_solver::curve` checks `points` and `overshoot` (a ValueError here).
    let scene = PyScene::extract(scene)?;
    let problem = scene.job.problem.clone();
    let stop = Arc::new(AtomicBool::new(false));
    let cb = Arc::new(Callback::new(callback, &stop));
    let (flag, report) = (Arc::clone(&stop), Arc::clone(&cb));
    let c = interruptible(py, &stop, move || {
        hmem_solver::curve_until(&problem, points, overshoot, &mut |done| {
            report.call(done as f64, points as f64, done == 1, true);
            until(&flag)
        })
    })?;
    if let Some(e) = cb.take_error() {
        return Err(e);
    }
    let c = c.map_err(|e| solve_error(py, e))?;
    let col = |get: fn(&hmem_solver::CurvePoint) -> f64| {
        c.points
            .iter()
            .map(get)
            .collect::<Vec<f64>>()
            .into_pyarray(py)
            .unbind()
    };
    let limit = PyDict::new(py);
    limit.set_item("pressure", c.limit.pressure)?;
    limit.set_item("pole_stretch", c.limit.pole_stretch)?;
    limit.set_item("pole_height", c.limit.pole_height)?;
    limit.set_item("volume", c.limit.volume)?;
    Ok(PyCurve {
        pole_stretch: col(|p| p.pole_stretch),
        pressure: col(|p| p.pressure),
        pole_height: col(|p| p.pole_height),
        volume: col(|p| p.volume),
        limit: limit.unbind(),
        limit_pressure: c.limit.pressure,
        limit_pole_stretch: c.limit.pole_stretch,
    })
}

/// What a sweep computes per point: the full outcome, or only some columns.
// One per point, moved once: the size difference is of no account (as for `Outcome`).
#[allow(clippy::large_enum_variant)]
enum PointResult {
    Full(Outcome),
    Scalars(Vec<Option<f64>>),
}

/// Solves many scenes in parallel on `threads` threads (default: the available cores,
/// at most one per scene) with the GIL released (`hmem.sweep` without an executor).
/// Returns a list in input order holding a `Result` per solved point and a `Failure`
/// (with `.error`) per point that failed: a bad scene or a solver error does not stop the
/// sweep. With `columns`, each `Result` holds only those summary values, and only what
/// they need is computed. `callback(done, total)` is called from a solving thread as
/// points finish. Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenes, threads = None, columns = None, callback = None))]
fn _sweep<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    threads: Option<usize>,
    columns: Option<Vec<String>>,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let columns = parse_columns(columns)?;
    // Parse and validate with the GIL held; a bad scene is a failed point.
    let mut parsed: Vec<std::result::Result<PyScene, PyErr>> = Vec::new();
    for item in scenes.try_iter()? {
        parsed.push(PyScene::extract(&item?));
    }
    let jobs: Arc<Vec<Option<Job>>> = Arc::new(
        parsed
            .iter()
            .map(|p| p.as_ref().ok().map(|s| s.job.clone()))
            .collect(),
    );
    // Solve on rayon's global pool, or on a pool of `threads` threads if given, or on the
    // solver thread alone for one thread (an executor's chunk: no pool to start per chunk);
    // the collect keeps the input order, and an unparsed scene stays `None`.
    let pool = match threads {
        None | Some(1) => None,
        Some(t) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t.min(jobs.len().max(1)))
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?,
        ),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let cb = Arc::new(Callback::new(callback, &stop));
    let total = jobs.len();
    cb.call(0.0, total as f64, true, true);
    let (flag, report, wanted) = (Arc::clone(&stop), Arc::clone(&cb), columns.clone());
    let work = Arc::clone(&jobs);
    let outcomes: Vec<Option<std::result::Result<PointResult, SolveError>>> =
        interruptible(py, &stop, move || {
            let done = AtomicUsize::new(0);
            let point = |job: &Option<Job>| {
                let job = job.as_ref()?;
                if flag.load(Ordering::Relaxed) {
                    return Some(Err(SolveError::Interrupted { time: 0.0 }));
                }
                let result = match &wanted {
                    None => job.run_until(&mut |_| until(&flag)).map(PointResult::Full),
                    Some(c) => job
                        .scalars(c, &mut |_| until(&flag))
                        .map(PointResult::Scalars),
                };
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                report.call(n as f64, total as f64, n == total, true);
                Some(result)
            };
            match (&pool, threads) {
                (_, Some(1)) => work.iter().map(point).collect(),
                (Some(pool), _) => pool.install(|| work.par_iter().map(point).collect()),
                (None, _) => work.par_iter().map(point).collect(),
            }
        })?;
    if let Some(e) = cb.take_error() {
        return Err(e);
    }
    if stop.load(Ordering::Relaxed) {
        return Err(PyKeyboardInterrupt::new_err("the sweep was interrupted"));
    }
    let out = PyList::empty(py);
    for (index, (p, outcome)) in parsed.into_iter().zip(outcomes).enumerate() {
        let item: std::result::Result<PyResult_, PyErr> = match (p, outcome) {
            (Err(e), _) => Err(e),
            (Ok(scene), Some(Ok(PointResult::Full(outcome)))) => {
                PyResult_::build(py, &scene.scene, &outcome)
            }
            (Ok(_), Some(Ok(PointResult::Scalars(values)))) => {
                PyResult_::of_scalars(py, columns.as_deref().unwrap_or_default(), &values)
            }
            (Ok(_), Some(Err(e))) => Err(solve_error(py, e)),
            (Ok(_), None) => Err(PyRuntimeError::new_err("the point was not solved")),
        };
        match item {
            Ok(r) => out.append(Bound::new(py, r)?)?,
            Err(e) => out.append(Bound::new(
                py,
                PyFailure {
                    error: e.into_value(py).into_any(),
                    index,
                },
            )?)?,
        }
    }
    Ok(out)
}

/// The names of the summary columns `hmem.sweep(columns=...)` takes, in order.
#[pyfunction]
fn scalar_columns() -> Vec<&'static str> {
    Scalar::ALL.iter().map(|s| s.name()).collect()
}

#[pymodule]
fn _hmem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    m.add("AboveLimitPressure", py.get_type::<AboveLimitPressure>())?;
    m.add_class::<PyScene>()?;
    m.add_class::<PyResult_>()?;
    m.add_class::<PyFailure>()?;
    m.add_class::<PyCurve>()?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(curve, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(scalar_columns, m)?)?;
    m.add_function(wrap_pyfunction!(_scene_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_result_from_state, m)?)?;
    m.add_function(wrap_pyfunction!(_curve_from_state, m)?)?;
    Ok(())
}
