//! From a catalog [`Figure`] to plain series: every scene the figure needs is run through
//! [`hmem_io::Job`], all of them in one parallel batch (rayon), and each curve is read off
//! its outcome.
//!
//! What is read where:
//! - λ1 and z* at the pole against t*: every accepted step of the history, then the fold
//!   state at t_c (the adaptive method; the paper's method has no fold state);
//! - σ1* and ξ at the pole against t*: the full fields at `Resolution::time_samples` output
//!   times added to the scene's own (σ1 = `sigma1` at R = 0); ξ is not among the fields, so
//!   it is found from the pole's nominal stress s1 by inverting the energy of
//!   `hmem-physics` in ξ (at the pole λ1 = λ2 = λ0 and ξ1 = ξ2 = ξ; s1 decreases with ξ).
//!   That needs exactly one Maxwell branch, as in the paper; otherwise the ξ curve is empty;
//! - profiles: the fields at t = 0, at an output time, or at the fold;
//! - sweeps: the scene at t = 0 with the pressure (and field) replaced, one equilibrium per
//!   point (no limit point or error estimate: a sweep plots neither).

use crate::scenes::Scenes;

use hmem_io::{Job, Loading, Outcome, Scene};
use hmem_solver::{Equilibrium, ErrorKind, Fields, HistorySpec, Method, SolverError};
use rayon::prelude::*;

use crate::catalog::{
    At, Content, Curve, Figure, MapSpec, Quantity, Range, SceneRef, Series, Variation,
};
use crate::error::FigureError;

/// How finely the figures are computed. [`Resolution::full`] for the committed figures,
/// [`Resolution::quick`] for the tests (fewer points, looser tolerance, same code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    /// A scene's tolerance is raised to this if it is tighter (`None`: the scene's own).
    pub loosest_tolerance: Option<f64>,
    /// Replaces the scenes' `output_points` (`None`: the scene's own).
    pub output_points: Option<usize>,
    /// Output times added to a history whose pole σ1* and ξ are plotted (uniform on [0, end]).
    pub time_samples: usize,
    /// At most this many points per sweep (a pressure sweep, an axis of the volume map);
    /// `None`: the catalog's.
    pub sweep_points: Option<usize>,
    /// The histories computed by the paper's method (`time.method = "qu2024"`, Fig. 5) end
    /// at this t* if it is before their own end (`None`: their own end). They cost a full
    /// shooting per step on a fixed grid.
    pub paper_method_end: Option<f64>,
}

impl Resolution {
    /// The figures as committed: the scenes' own tolerances and grids.
    pub fn full() -> Self {
        Self {
            loosest_tolerance: None,
            output_points: None,
            time_samples: 161,
            sweep_points: None,
            paper_method_end: None,
        }
    }

    /// For tests: tolerance at most 1e-6, 41 output points, 41 time samples, sweeps of at
    /// most 7 points, the paper's method to t* = 4.
    pub fn quick() -> Self {
        Self {
            loosest_tolerance: Some(1e-6),
            output_points: Some(41),
            time_samples: 41,
            sweep_points: Some(7),
            paper_method_end: Some(4.0),
        }
    }
}

/// A computed figure: what [`mod@crate::render`] draws.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureValues {
    pub id: String,
    pub caption: String,
    pub columns: usize,
    pub panels: Vec<PanelValues>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PanelValues {
    pub label: String,
    pub title: String,
    pub x: Quantity,
    pub y: Quantity,
    pub content: Plotted,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Plotted {
    Lines(Vec<Line>),
    Map(VolumeMap),
}

/// One drawn curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub label: String,
    /// (x, y) in drawing order.
    pub points: Vec<(f64, f64)>,
    /// t_c when the curve ends because equilibrium was lost there (its last point is then
    /// marked); `None` for a history in equilibrium to its end, and for other curves.
    pub instability: Option<f64>,
}

/// The volume on a grid: `volume[j][i]` at `(pressures[i], fields[j])`, NaN where there is
/// no equilibrium (above the limit pressure) or the solver failed.
#[derive(Clone, Debug, PartialEq)]
pub struct VolumeMap {
    pub pressures: Vec<f64>,
    pub fields: Vec<f64>,
    pub volume: Vec<Vec<f64>>,
    /// The points where the solver failed, and why: empty cells of the map, not an error of
    /// the figure (one failed point should not hide the other equilibria), but counted in the
    /// summary and on the figure.
    pub failed: Vec<(f64, f64, SolverError)>,
}

impl FigureValues {
    /// The lines of panel `index`, empty for a map or a panel that does not exist.
    pub fn lines(&self, index: usize) -> &[Line] {
        match self.panels.get(index).map(|p| &p.content) {
            Some(Plotted::Lines(lines)) => lines,
            _ => &[],
        }
    }

    /// One line about the figure: panels, curves, and the histories that lost equilibrium.
    pub fn summary(&self) -> String {
        let mut curves = 0;
        let mut unstable: Vec<String> = Vec::new();
        let mut maps = 0;
        let mut failures = Vec::new();
        for p in &self.panels {
            match &p.content {
                Plotted::Lines(lines) => {
                    curves += lines.len();
                    for l in lines {
                        if let Some(tc) = l.instability {
                            let s = format!("{} at t* = {}", l.label, short(tc));
                            if !unstable.contains(&s) && p.x == Quantity::Time {
                                unstable.push(s);
                            }
                        }
                    }
                }
                Plotted::Map(m) => {
                    maps += m.pressures.len() * m.fields.len();
                    if let Some((p, b, e)) = m.failed.first() {
                        failures.push(format!(
                            "{} point(s) of the map failed, e.g. p* = {}, B_applied = {} T: {e}",
                            m.failed.len(),
                            short(*p),
                            short(*b)
                        ));
                    }
                }
            }
        }
        let mut s = format!("{} panel(s), {curves} curve(s)", self.panels.len());
        if maps > 0 {
            s.push_str(&format!(", a map of {maps} equilibria"));
        }
        if !unstable.is_empty() {
            s.push_str(&format!("; equilibrium lost: {}", unstable.join("; ")));
        }
        for f in failures {
            s.push_str(&format!("; {f}"));
        }
        s
    }

    /// The line with this label in panel `index`.
    pub fn line(&self, index: usize, label: &str) -> Option<&Line> {
        self.lines(index).iter().find(|l| l.label == label)
    }
}

/// One run: a scene with its variation, and what is read from it.
struct Run {
    scene: SceneRef,
    /// Extra output times (profiles at a time).
    times: Vec<f64>,
    /// Dense output times for the pole σ1 and ξ.
    dense: bool,
}

/// The runs of a figure, de-duplicated; curves refer to them by index.
#[derive(Default)]
struct Plan {
    runs: Vec<Run>,
}

impl Plan {
    fn add(&mut self, scene: &SceneRef) -> usize {
        if let Some(i) = self.runs.iter().position(|r| &r.scene == scene) {
            return i;
        }
        self.runs.push(Run {
            scene: scene.clone(),
            times: Vec::new(),
            dense: false,
        });
        self.runs.len() - 1
    }

    /// Appends without looking for a duplicate (the points of a map are distinct).
    fn push(&mut self, scene: SceneRef) -> usize {
        self.runs.push(Run {
            scene,
            times: Vec::new(),
            dense: false,
        });
        self.runs.len() - 1
    }
}

/// What a run produced: the scene's outcome, or for a sweep point its equilibrium alone.
enum Solved {
    Full(Box<Outcome>),
    Point(Box<Equilibrium>),
}

impl Solved {
    /// The equilibrium of a sweep point or of an equilibrium scene (`None` for a history).
    fn equilibrium(&self) -> Option<&Equilibrium> {
        match self {
            Solved::Point(eq) => Some(eq),
            Solved::Full(outcome) => match outcome.as_ref() {
                Outcome::Equilibrium(report) => Some(&report.equilibrium),
                Outcome::History(_) => None,
            },
        }
    }
}

/// Where each panel's curves find their runs.
enum Wiring {
    Lines(Vec<CurveRuns>),
    Map(Vec<usize>),
}

enum CurveRuns {
    One(usize),
    /// A sweep: (pressure, run) per point.
    Sweep(Vec<(f64, usize)>),
}

/// The values of the points of a range, at most `max` of them.
pub fn grid(range: Range, max: Option<usize>) -> Vec<f64> {
    let n = max.map_or(range.points, |m| range.points.min(m)).max(2);
    (0..n)
        .map(|i| range.start + (range.end - range.start) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Computes the figure: loads and validates every scene (errors before any solving), runs
/// them all in parallel, and reads the curves off the outcomes.
pub fn compute(
    figure: &Figure,
    scene_dir: &Scenes,
    res: &Resolution,
) -> Result<FigureValues, FigureError> {
    let mut plan = Plan::default();
    let mut wiring = Vec::new();
    for panel in &figure.panels {
        wiring.push(match &panel.content {
            Content::Lines(curves) => Wiring::Lines(
                curves
                    .iter()
                    .map(|c| wire_curve(&mut plan, c, res))
                    .collect(),
            ),
            Content::VolumeMap(m) => Wiring::Map(wire_map(&mut plan, m, res)),
        });
    }

    let scenes = load_scenes(figure, scene_dir)?;
    let jobs: Vec<Job> = plan
        .runs
        .iter()
        .map(|run| prepare(figure, scene_dir, &scenes, run, res))
        .collect::<Result<_, _>>()?;
    // A sweep point needs its equilibrium alone: no limit point, no error estimate.
    let outcomes: Vec<Result<Solved, SolverError>> = jobs
        .par_iter()
        .zip(&plan.runs)
        .map(|(job, run)| {
            if run.scene.vary.equilibrium_only {
                hmem_solver::equilibrium(&job.problem, None).map(|e| Solved::Point(Box::new(e)))
            } else {
                job.run(&mut |_| {}).map(|o| Solved::Full(Box::new(o)))
            }
        })
        .collect();

    let mut panels = Vec::new();
    for (panel, wires) in figure.panels.iter().zip(&wiring) {
        let content = match (&panel.content, wires) {
            (Content::Lines(curves), Wiring::Lines(w)) => {
                let mut lines = Vec::new();
                for (curve, runs) in curves.iter().zip(w) {
                    lines.extend(read_curve(figure, scene_dir, curve, runs, &outcomes)?);
                }
                Plotted::Lines(lines)
            }
            (Content::VolumeMap(m), Wiring::Map(runs)) => {
                Plotted::Map(read_map(m, runs, &outcomes, res))
            }
            // `wiring` was built from the same panels.
            _ => Plotted::Lines(Vec::new()),
        };
        panels.push(PanelValues {
            label: panel.label.to_string(),
            title: panel.title.clone(),
            x: panel.x,
            y: panel.y,
            content,
        });
    }
    Ok(FigureValues {
        id: figure.id.to_string(),
        caption: figure.caption.to_string(),
        columns: figure.columns,
        panels,
    })
}

fn wire_curve(plan: &mut Plan, curve: &Curve, res: &Resolution) -> CurveRuns {
    match &curve.series {
        Series::PoleHistory(q) => {
            let i = plan.add(&curve.scene);
            if matches!(q, Quantity::Sigma1 | Quantity::Xi) {
                plan.runs[i].dense = true;
            }
            CurveRuns::One(i)
        }
        Series::Profile { at, .. } => {
            let i = plan.add(&curve.scene);
            if let At::Time(t) = at {
                plan.runs[i].times.push(*t);
            }
            CurveRuns::One(i)
        }
        Series::PressureSweep { pressures, .. } => CurveRuns::Sweep(
            grid(*pressures, res.sweep_points)
                .into_iter()
                .map(|p| {
                    let scene = SceneRef::with(
                        curve.scene.file,
                        Variation {
                            pressure: Some(p),
                            equilibrium_only: true,
                            ..curve.scene.vary.clone()
                        },
                    );
                    (p, plan.add(&scene))
                })
                .collect(),
        ),
    }
}

fn wire_map(plan: &mut Plan, m: &MapSpec, res: &Resolution) -> Vec<usize> {
    let mut runs = Vec::new();
    for b in grid(m.fields, res.sweep_points) {
        for p in grid(m.pressures, res.sweep_points) {
            runs.push(plan.push(SceneRef::with(
                m.scene_for(b),
                Variation {
                    applied_field: Some(b),
                    pressure: Some(p),
                    equilibrium_only: true,
                    ..Variation::default()
                },
            )));
        }
    }
    runs
}

fn load_scenes(figure: &Figure, dir: &Scenes) -> Result<Vec<(&'static str, Scene)>, FigureError> {
    figure
        .scene_files()
        .into_iter()
        .map(|file| {
            dir.load(file)
                .map(|s| (file, s))
                .map_err(|error| FigureError::Scene {
                    figure: figure.id.to_string(),
                    error,
                })
        })
        .collect()
}

/// The scene of a run with its variation and the resolution applied, as a validated job.
fn prepare(
    figure: &Figure,
    dir: &Scenes,
    scenes: &[(&'static str, Scene)],
    run: &Run,
    res: &Resolution,
) -> Result<Job, FigureError> {
    let file = dir.path(run.scene.file);
    let unsuitable = |message: String| FigureError::Unsuitable {
        figure: figure.id.to_string(),
        scene: file.clone(),
        message,
    };
    let mut scene = scenes
        .iter()
        .find(|(f, _)| *f == run.scene.file)
        .map(|(_, s)| s.clone())
        .ok_or_else(|| unsuitable("not loaded".into()))?;
    let vary = &run.scene.vary;
    if let Some(model) = vary.model {
        let magnet = scene.magnet.as_mut().ok_or_else(|| {
            unsuitable("a magnet model is varied but the scene has no magnet".into())
        })?;
        magnet.model = model.name().to_string();
    }
    if let Some(fibre) = vary.fibre {
        let magnet = scene.magnet.as_mut().ok_or_else(|| {
            unsuitable("a magnet's fibre is varied but the scene has no magnet".into())
        })?;
        magnet.fibre = Some(fibre.name().to_string());
    }
    if let Some(w) = vary.wrinkling {
        scene.wrinkling = Some(w.name().to_string());
    }
    if let Some(b) = vary.applied_field {
        let magnet = scene
            .magnet
            .as_mut()
            .filter(|m| m.remanence.is_some())
            .ok_or_else(|| {
                unsuitable(
                    "the applied field is varied but the scene has no magnet in tesla \
                     (`magnet.remanence`, `magnet.applied_field`)"
                        .into(),
                )
            })?;
        magnet.applied_field = Some(b);
    }
    if let Some(p) = vary.pressure {
        scene.pressure = Some(Loading::Constant(p));
        scene.pole_stretch = None;
    }
    if vary.equilibrium_only {
        scene.time = None;
    }
    if let Some(tol) = res.loosest_tolerance {
        scene.tolerance = scene.tolerance.max(tol);
    }
    if let Some(n) = res.output_points {
        scene.output_points = n;
    }
    if let Some(time) = scene.time.as_mut() {
        if let Some(end) = res.paper_method_end
            && time.method == "qu2024"
        {
            time.end = time.end.min(end);
        }
        let end = time.end;
        let mut outputs: Vec<f64> = time.outputs.iter().copied().filter(|&t| t <= end).collect();
        outputs.extend(run.times.iter().copied().filter(|&t| t <= end));
        if run.dense {
            outputs.extend(grid(
                Range {
                    start: 0.0,
                    end,
                    points: res.time_samples,
                },
                None,
            ));
        }
        outputs.sort_by(f64::total_cmp);
        outputs.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * end);
        time.outputs = outputs;
    } else if run.dense || !run.times.is_empty() {
        return Err(unsuitable(
            "a history is plotted but the scene has no `time`".into(),
        ));
    }
    scene.to_job().map_err(|e| FigureError::Scene {
        figure: figure.id.to_string(),
        error: e.in_file(&file),
    })
}

/// Failures that only say there is no equilibrium at this point of a sweep.
fn no_equilibrium(e: &SolverError) -> bool {
    matches!(
        e.kind(),
        ErrorKind::NoEquilibrium | ErrorKind::NoTensionState
    )
}

fn read_curve(
    figure: &Figure,
    dir: &Scenes,
    curve: &Curve,
    runs: &CurveRuns,
    outcomes: &[Result<Solved, SolverError>],
) -> Result<Vec<Line>, FigureError> {
    let failed = |error: SolverError| FigureError::Solver {
        figure: figure.id.to_string(),
        scene: dir.path(curve.scene.file),
        curve: curve.label.clone(),
        error,
    };
    let unsuitable = |message: &str| FigureError::Unsuitable {
        figure: figure.id.to_string(),
        scene: dir.path(curve.scene.file),
        message: message.to_string(),
    };
    match (&curve.series, runs) {
        (Series::PressureSweep { y, .. }, CurveRuns::Sweep(points)) => {
            let mut line = Line {
                label: curve.label.clone(),
                points: Vec::new(),
                instability: None,
            };
            for &(p, i) in points {
                match &outcomes[i] {
                    Ok(solved) => match solved.equilibrium() {
                        Some(eq) => line.points.push((p, pole_value(eq, *y))),
                        None => return Err(unsuitable("a sweep ran a history")),
                    },
                    // Past the limit pressure: the curve ends.
                    Err(e) if no_equilibrium(e) => break,
                    Err(e) => return Err(failed(e.clone())),
                }
            }
            Ok(vec![line])
        }
        (series, CurveRuns::One(i)) => {
            let outcome = match outcomes[*i].as_ref().map_err(|e| failed(e.clone()))? {
                Solved::Full(outcome) => outcome.as_ref(),
                Solved::Point(_) => return Err(unsuitable("a curve read a sweep point")),
            };
            match series {
                Series::PoleHistory(q) => {
                    let Outcome::History(h) = outcome else {
                        return Err(unsuitable(
                            "a pole history is plotted but the scene has no `time`",
                        ));
                    };
                    Ok(vec![pole_history(&curve.label, h, *q, &h.spec)])
                }
                Series::Profile { x, y, at } => Ok(profiles(&curve.label, outcome, *x, *y, *at)),
                Series::PressureSweep { .. } => Ok(Vec::new()),
            }
        }
        _ => Ok(Vec::new()),
    }
}

fn read_map(
    m: &MapSpec,
    runs: &[usize],
    outcomes: &[Result<Solved, SolverError>],
    res: &Resolution,
) -> VolumeMap {
    let pressures = grid(m.pressures, res.sweep_points);
    let fields = grid(m.fields, res.sweep_points);
    let mut volume = vec![vec![f64::NAN; pressures.len()]; fields.len()];
    let mut failed = Vec::new();
    for (k, &i) in runs.iter().enumerate() {
        let (j, l) = (k / pressures.len(), k % pressures.len());
        match &outcomes[i] {
            Ok(solved) => {
                if let Some(eq) = solved.equilibrium() {
                    volume[j][l] = eq.volume;
                }
            }
            Err(e) if no_equilibrium(e) => {}
            Err(e) => failed.push((pressures[l], fields[j], e.clone())),
        }
    }
    VolumeMap {
        pressures,
        fields,
        volume,
        failed,
    }
}

/// A quantity at the pole of an equilibrium (R = 0, the first point of the fields).
fn pole_value(eq: &Equilibrium, q: Quantity) -> f64 {
    match q {
        Quantity::Lambda1 | Quantity::Lambda2 => eq.pole_stretch,
        Quantity::Height => eq.pole_height,
        Quantity::Volume => eq.volume,
        Quantity::Pressure => eq.pressure,
        Quantity::Sigma1 => eq.fields.sigma1.first().copied().unwrap_or(f64::NAN),
        Quantity::Sigma2 => eq.fields.sigma2.first().copied().unwrap_or(f64::NAN),
        _ => f64::NAN,
    }
}

/// A pole quantity against t* (module docs).
fn pole_history(label: &str, h: &hmem_io::HistoryOutcome, q: Quantity, spec: &HistorySpec) -> Line {
    let hist = &h.history;
    // The adaptive method's fold state (the paper's method has none).
    let fold = hist
        .instability
        .as_ref()
        .filter(|_| matches!(spec.method, Method::Adaptive))
        .and_then(|i| Some((i.time, i.state.as_ref()?)));
    let mut points: Vec<(f64, f64)> = match q {
        Quantity::Lambda1 => hist
            .points
            .iter()
            .map(|p| (p.time, p.pole_stretch))
            .collect(),
        Quantity::Height => hist
            .points
            .iter()
            .map(|p| (p.time, p.pole_height))
            .collect(),
        // The front: the inner end of the first zone, at every step that has one.
        Quantity::WrinkleFront => hist
            .points
            .iter()
            .filter_map(|p| Some((p.time, p.wrinkled.first()?[0])))
            .collect(),
        Quantity::Sigma1 | Quantity::Xi => hist
            .snapshot_times
            .iter()
            .zip(&hist.snapshots)
            .filter_map(|(&t, eq)| pole_field(eq, q).map(|v| (t, v)))
            .collect(),
        _ => Vec::new(),
    };
    if let Some((time, state)) = fold {
        let v = match q {
            Quantity::Lambda1 => Some(state.pole_stretch),
            Quantity::Height => Some(state.pole_height),
            _ => pole_field(state, q),
        };
        if let Some(v) = v {
            points.push((time, v));
        }
    }
    points.retain(|p| p.1.is_finite());
    Line {
        label: label.to_string(),
        points,
        instability: hist.instability.as_ref().map(|i| i.time),
    }
}

/// σ1* or ξ (of the first branch; ξ1 = ξ2 at the pole) at the pole of a state.
fn pole_field(eq: &Equilibrium, q: Quantity) -> Option<f64> {
    match q {
        Quantity::Sigma1 => eq.fields.sigma1.first().copied(),
        Quantity::Xi => eq.fields.xi.first()?.first().copied(),
        _ => None,
    }
}

/// Profiles of a scene's states (module docs).
fn profiles(label: &str, outcome: &Outcome, x: Quantity, y: Quantity, at: At) -> Vec<Line> {
    let line = |label: String, f: &Fields, instability: Option<f64>| Line {
        label,
        points: profile(f, x, y),
        instability,
    };
    match (outcome, at) {
        (Outcome::Equilibrium(r), _) => vec![line(label.to_string(), &r.equilibrium.fields, None)],
        (Outcome::History(h), At::Initial) => h
            .initial
            .iter()
            .map(|r| line(label.to_string(), &r.equilibrium.fields, None))
            .collect(),
        (Outcome::History(h), At::Time(t)) => h
            .history
            .snapshot_times
            .iter()
            .zip(&h.history.snapshots)
            .filter(|(s, _)| (**s - t).abs() <= 1e-6 * t.abs().max(1.0))
            .take(1)
            .map(|(_, eq)| line(label.to_string(), &eq.fields, None))
            .collect(),
        (Outcome::History(h), At::Outputs) => {
            let hist = &h.history;
            let mut lines: Vec<Line> = h
                .spec
                .outputs
                .iter()
                .filter_map(|&t| {
                    let k = hist.snapshot_times.iter().position(|&s| {
                        (s - t).abs() <= 0.5 * step_of(&h.spec).max(1e-9 * t.max(1.0))
                    })?;
                    Some(line(
                        prefixed(label, &format!("t* = {}", short(t))),
                        &hist.snapshots[k].fields,
                        None,
                    ))
                })
                .collect();
            if let Some(i) = &hist.instability
                && let Some(state) = &i.state
            {
                lines.push(line(
                    prefixed(label, &format!("t* = {} (equilibrium lost)", short(i.time))),
                    &state.fields,
                    Some(i.time),
                ));
            }
            lines
        }
    }
}

/// The fixed time step of the paper's method (an output is served by the nearest step), 0
/// for the adaptive method (which lands on the outputs).
fn step_of(spec: &HistorySpec) -> f64 {
    match spec.method {
        Method::Adaptive => 0.0,
        Method::Paper { time_step, .. } => time_step,
    }
}

fn prefixed(label: &str, rest: &str) -> String {
    if label.is_empty() {
        rest.to_string()
    } else {
        format!("{label}, {rest}")
    }
}

/// A number as a legend shows it: up to 4 significant decimals, no trailing zeros.
pub fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

fn column(f: &Fields, q: Quantity) -> Vec<f64> {
    match q {
        Quantity::ReferenceRadius => f.radius.clone(),
        Quantity::Radius => f.r.clone(),
        Quantity::Height => f.z.clone(),
        Quantity::Angle => f.phi.iter().map(|p| p.to_degrees()).collect(),
        Quantity::Lambda1 => f.lambda1.clone(),
        Quantity::Lambda2 => f.lambda2.clone(),
        // Where wrinkles are flagged the material stretch is the geometric one.
        Quantity::Lambda2Material if f.lambda2_material.is_empty() => f.lambda2.clone(),
        Quantity::Lambda2Material => f.lambda2_material.clone(),
        Quantity::Sigma1 => f.sigma1.clone(),
        Quantity::Sigma2 => f.sigma2.clone(),
        _ => vec![f64::NAN; f.radius.len()],
    }
}

fn profile(f: &Fields, x: Quantity, y: Quantity) -> Vec<(f64, f64)> {
    column(f, x)
        .into_iter()
        .zip(column(f, y))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect()
}
