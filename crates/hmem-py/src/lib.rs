//! Python bindings of hmem: the extension module `hmem._hmem`, re-exported by the Python
//! package `hmem` (python/hmem/__init__.py). Thin on purpose: scenes are parsed and validated
//! by `hmem_io` exactly as the `hmem` command does, solved by `hmem_io::Job::run` /
//! `hmem_solver::curve`, and summarised by `hmem_io::outcome_summary`; this crate only
//! converts types and errors.

use std::path::PathBuf;

use hmem_io::{IoError, Job, Outcome};
use hmem_solver::{ErrorKind, Fields, SolverError as SolveError};
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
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
    match e {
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
        other if other.kind() == ErrorKind::InvalidInput => {
            PyValueError::new_err(other.to_string())
        }
        other => SolverError::new_err(other.to_string()),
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

    fn __repr__(&self) -> String {
        match (&self.file, &self.scene.title) {
            (Some(f), _) => format!("Scene({:?})", f.display().to_string()),
            (None, Some(t)) => format!("Scene(<{t:?}>)"),
            (None, None) => "Scene(<untitled>)".into(),
        }
    }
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

#[pymethods]
impl PyCurve {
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

/// Solves a scene (a `Scene` or anything `Scene(...)` accepts), as `hmem run` does, with
/// the GIL released. Raises `SceneError`, `AboveLimitPressure` or `SolverError`.
#[pyfunction]
fn run(py: Python<'_>, scene: &Bound<'_, PyAny>) -> PyResult<PyResult_> {
    let scene = PyScene::extract(scene)?;
    let job = &scene.job;
    let outcome = py
        .detach(|| job.run(&mut |_| {}))
        .map_err(|e| solver_error(py, e))?;
    PyResult_::build(py, &scene.scene, &outcome)
}

/// Traces the equilibrium curve through the limit point, as `hmem curve` does (the scene's
/// pressure or pole stretch is ignored): `points` in [2, 100000], the flat state included;
/// `overshoot` > 0 is how far to go as a multiple of the limit point's pole stretch minus
/// the pre-stretch.
#[pyfunction]
#[pyo3(signature = (scene, points = 81, overshoot = 1.5))]
fn curve(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    points: usize,
    overshoot: f64,
) -> PyResult<PyCurve> {
    // `hmem_solver::curve` checks `points` and `overshoot` (a ValueError here).
    let scene = PyScene::extract(scene)?;
    let problem = &scene.job.problem;
    let c = py
        .detach(|| hmem_solver::curve(problem, points, overshoot))
        .map_err(|e| solver_error(py, e))?;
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

/// Solves many scenes in parallel on `threads` threads (default: the available cores,
/// at most one per scene) with the GIL released. Returns a list in input order holding a
/// `Result` per solved point and a `Failure` (with `.error`) per point that failed: a bad
/// scene or a solver error does not stop the sweep.
#[pyfunction]
#[pyo3(signature = (scenes, threads = None))]
fn sweep<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    // Parse and validate with the GIL held; a bad scene is a failed point.
    let mut parsed: Vec<std::result::Result<PyScene, PyErr>> = Vec::new();
    for item in scenes.try_iter()? {
        parsed.push(PyScene::extract(&item?));
    }
    let jobs: Vec<Option<&Job>> = parsed
        .iter()
        .map(|p| p.as_ref().ok().map(|s| &s.job))
        .collect();
    // Solve on rayon's global pool, or on a pool of `threads` threads if given; the
    // indexed parallel collect keeps the input order, and an unparsed scene stays `None`.
    let pool = match threads {
        None => None,
        Some(t) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(t.min(jobs.len().max(1)))
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?,
        ),
    };
    let outcomes: Vec<Option<std::result::Result<Outcome, SolveError>>> = py.detach(|| {
        let solve = || {
            jobs.par_iter()
                .map(|job| job.map(|job| job.run(&mut |_| {})))
                .collect()
        };
        match &pool {
            Some(pool) => pool.install(solve),
            None => solve(),
        }
    });
    let out = PyList::empty(py);
    for (index, (p, outcome)) in parsed.into_iter().zip(outcomes).enumerate() {
        let item: std::result::Result<PyResult_, PyErr> = match (p, outcome) {
            (Err(e), _) => Err(e),
            (Ok(scene), Some(Ok(outcome))) => PyResult_::build(py, &scene.scene, &outcome),
            (Ok(_), Some(Err(e))) => Err(solver_error(py, e)),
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
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(curve, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    Ok(())
}
