//! Result files: the summary object, `result.json` + `fields.csv` of one equilibrium,
//! `result.json` + `history.csv` + `fields_t<time>.csv` of a creep history, `curve.json` +
//! `curve.csv` of an equilibrium curve. All numbers are non-dimensional. The names of the
//! columns come from the solver ([`Fields::columns`], [`History::columns`]); a value that a
//! method does not compute is `null` in JSON and an empty cell in CSV.
//!
//! The files of one run are written all or none (see `crate::output`): into a temporary
//! directory beside the output directory first, then moved in.

use std::path::{Path, PathBuf};

use hmem_solver::ERROR_METHOD;
use hmem_solver::{
    Curve, Equilibrium, Fields, History, HistoryOutcome, LimitPoint, Method, Outcome, Report,
};
use hmem_solver::{Discretisation, Wrinkling, ZONE_NAMES};
use serde::Serialize;
use serde_json::{Map, Value, json};

use crate::error::IoError;
use crate::output::Staging;
use crate::scene::Scene;
use crate::units::RESULT_UNITS;
use crate::vtk::{MEMBRANE_PVD, Mesh, SEGMENTS, pvd};

/// Columns of `curve.csv` and keys of `curve.json`'s `points`, in order.
pub const CURVE_COLUMNS: [&str; 4] = ["pole_stretch", "pressure", "pole_height", "volume"];

/// The scalars of a solved scene (docs/scene.md, "Results"). The t = 0 state's keys are
/// `null` for a history with no equilibrium at t = 0; the history's keys are present for a
/// history only.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub title: Option<String>,
    pub prestretch: f64,
    pub control: &'static str,
    pub pressure: f64,
    pub pole_stretch: Option<f64>,
    pub pole_height: Option<f64>,
    pub volume: Option<f64>,
    pub limit_pressure: f64,
    pub limit_pole_stretch: f64,
    pub limit_pole_height: f64,
    pub limit_volume: f64,
    pub wrinkled: Option<Vec<[f64; 2]>>,
    pub slack: Option<Vec<[f64; 2]>>,
    /// `flagged` or `relaxed` (docs/model.md §6).
    pub wrinkling: &'static str,
    /// `shooting` or `collocation`: the scene's `solver`, or its default.
    pub solver: &'static str,
    pub error_estimate: Option<f64>,
    /// Whether the error estimate is within the scene's tolerance (`null` without an
    /// estimate): `false` says that the tolerance was not reached.
    pub within_tolerance: Option<bool>,
    pub error_method: &'static str,
    pub stats: Option<SolveStats>,
    #[serde(flatten)]
    pub history: Option<HistorySummary>,
}

/// Work counters of the t = 0 solve: the shots' integrator, and collocation's Newton.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SolveStats {
    pub accepted: usize,
    pub rejected: usize,
    pub rhs_evals: usize,
    pub newton_iterations: usize,
    pub collocation_residuals: usize,
    /// The largest polynomial degree of the collocation solves (0 if none).
    pub collocation_degree: usize,
}

/// The keys a history adds to the [`Summary`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HistorySummary {
    pub method: &'static str,
    /// `completed` or `instability`.
    pub status: &'static str,
    pub instability_time: Option<f64>,
    /// The last state: the fold state at t_c, or the last accepted step.
    #[serde(rename = "final")]
    pub final_state: Option<StateSummary>,
    pub history_stats: HistoryStatsSummary,
}

/// The scalars of one state of a history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StateSummary {
    pub time: f64,
    pub pressure: f64,
    pub pole_stretch: f64,
    pub pole_height: f64,
    pub volume: f64,
}

/// Work counters of a history.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HistoryStatsSummary {
    pub steps: usize,
    pub rejected: usize,
    pub equilibria: usize,
    /// Of the `equilibria`, those collocated (the others shot).
    pub collocated: usize,
    pub radial_nodes: usize,
    /// Accepted steps of the stiff method (0 when the scene never tested stiff).
    pub implicit_steps: usize,
    /// Linear models (approximate Jacobians) the stiff method computed.
    pub linear_models: usize,
}

impl Summary {
    /// The summary of a scene's outcome.
    pub fn new(scene: &Scene, outcome: &Outcome) -> Self {
        match outcome {
            Outcome::Equilibrium(report) => Self::of_report(scene, report),
            Outcome::History(h) => Self::of_history(scene, h),
        }
    }

    fn of_report(scene: &Scene, report: &Report) -> Self {
        let eq = &report.equilibrium;
        let lim = &report.limit;
        Self {
            title: scene.title.clone(),
            prestretch: scene.prestretch,
            control: if scene.pressure.is_some() {
                "pressure"
            } else {
                "pole_stretch"
            },
            pressure: eq.pressure,
            pole_stretch: Some(eq.pole_stretch),
            pole_height: Some(eq.pole_height),
            volume: Some(eq.volume),
            limit_pressure: lim.pressure,
            limit_pole_stretch: lim.pole_stretch,
            limit_pole_height: lim.pole_height,
            limit_volume: lim.volume,
            wrinkled: Some(report.wrinkled.clone()),
            slack: Some(report.slack.clone()),
            wrinkling: wrinkling_name(scene),
            solver: solver_name(scene),
            error_estimate: Some(report.error_estimate),
            within_tolerance: Some(report.error_estimate <= scene.tolerance),
            error_method: ERROR_METHOD,
            stats: Some(SolveStats {
                accepted: report.stats.accepted,
                rejected: report.stats.rejected,
                rhs_evals: report.stats.rhs_evals,
                newton_iterations: report.collocation.iterations,
                collocation_residuals: report.collocation.residuals,
                collocation_degree: report.collocation.degree,
            }),
            history: None,
        }
    }

    fn of_history(scene: &Scene, outcome: &HistoryOutcome) -> Self {
        let h = &outcome.history;
        let mut s = match &outcome.initial {
            Some(report) => Self::of_report(scene, report),
            None => {
                let lim = &outcome.initial_limit;
                Self {
                    title: scene.title.clone(),
                    prestretch: scene.prestretch,
                    control: "pressure",
                    pressure: outcome.spec.pressure.value(0.0),
                    pole_stretch: None,
                    pole_height: None,
                    volume: None,
                    limit_pressure: lim.pressure,
                    limit_pole_stretch: lim.pole_stretch,
                    limit_pole_height: lim.pole_height,
                    limit_volume: lim.volume,
                    wrinkled: None,
                    slack: None,
                    wrinkling: wrinkling_name(scene),
                    solver: solver_name(scene),
                    error_estimate: None,
                    within_tolerance: None,
                    error_method: ERROR_METHOD,
                    stats: None,
                    history: None,
                }
            }
        };
        let fixed_steps = matches!(outcome.spec.method, Method::Paper { .. });
        let point = |p: &hmem_solver::HistoryPoint| StateSummary {
            time: p.time,
            pressure: p.pressure,
            pole_stretch: p.pole_stretch,
            pole_height: p.pole_height,
            volume: p.volume,
        };
        let final_state = match (&h.instability, h.final_point()) {
            // The paper's method has no fold state: its instability state is the last
            // step's, one time step before t_c, and is reported at its own time.
            (Some(_), Some(p)) if fixed_steps => Some(point(p)),
            (Some(i), _) => i.state.as_ref().map(|st| state_summary(i.time, st)),
            (None, Some(p)) => Some(point(p)),
            (None, None) => None,
        };
        s.history = Some(HistorySummary {
            method: outcome.spec.method.name(),
            status: if outcome.is_unstable() {
                "instability"
            } else {
                "completed"
            },
            instability_time: h.instability.as_ref().map(|i| i.time),
            final_state,
            history_stats: HistoryStatsSummary {
                steps: h.stats.steps,
                rejected: h.stats.rejected,
                equilibria: h.stats.equilibria,
                collocated: h.stats.collocated,
                radial_nodes: h.stats.radial_nodes,
                implicit_steps: h.stats.implicit_steps,
                linear_models: h.stats.linear_models,
            },
        });
        s
    }

    /// The summary as a JSON object.
    pub fn to_json(&self) -> Value {
        // A struct of numbers, strings and options always serialises.
        serde_json::to_value(self).unwrap_or(Value::Null)
    }
}

fn state_summary(time: f64, eq: &Equilibrium) -> StateSummary {
    StateSummary {
        time,
        pressure: eq.pressure,
        pole_stretch: eq.pole_stretch,
        pole_height: eq.pole_height,
        volume: eq.volume,
    }
}

/// The summary of a scene's outcome as JSON (what `hmem run --summary` prints).
pub fn outcome_summary(scene: &Scene, outcome: &Outcome) -> Value {
    Summary::new(scene, outcome).to_json()
}

/// Writes `dir/result.json` (summary, units, limit point, fields) and `dir/fields.csv`,
/// and with `vtk` the deformed membrane `dir/membrane.vtu` ([`crate::vtk`]), creating `dir`
/// if needed; on an error `dir` is left as it was.
pub fn write_result(dir: &Path, scene: &Scene, report: &Report, vtk: bool) -> Result<(), IoError> {
    let fields = &report.equilibrium.fields;
    let mut result = Summary::of_report(scene, report).to_json();
    if let Value::Object(map) = &mut result {
        map.insert("units".into(), RESULT_UNITS.into());
        map.insert("limit".into(), limit_json(&report.limit));
        map.insert("fields".into(), fields_json(fields));
    }
    let mut out = Staging::new(dir)?;
    out.write("result.json", json_text(&result).as_bytes())?;
    out.write("fields.csv", fields_csv(fields).as_bytes())?;
    if vtk {
        out.write(
            "membrane.vtu",
            Mesh::revolve(fields, SEGMENTS).to_vtu().as_bytes(),
        )?;
    }
    out.commit().map(|_| ())
}

/// Writes the files of a history to `dir` (created if needed) and returns their paths:
/// `result.json` (the history summary, `units`, `limit` and `fields` of t = 0, `history`,
/// `snapshots`, `instability`), `fields.csv` (t = 0, if there is an equilibrium then),
/// `history.csv`, `fields_t<time>.csv` per output time reached and `fields_instability.csv`;
/// with `vtk` also `membrane_t<time>.vtu` for t = 0 and each of those states
/// (`membrane_instability.vtu` at t_c) and [`MEMBRANE_PVD`] listing them with their times.
/// On an error `dir` is left as it was.
pub fn write_history(
    dir: &Path,
    scene: &Scene,
    outcome: &HistoryOutcome,
    vtk: bool,
) -> Result<Vec<PathBuf>, IoError> {
    let h = &outcome.history;
    let mut result = Summary::of_history(scene, outcome).to_json();
    let initial = outcome.initial.as_ref().map(|r| &r.equilibrium.fields);
    let snapshots: Vec<(String, f64, &Equilibrium)> = h
        .snapshot_times
        .iter()
        .zip(&h.snapshots)
        .map(|(&t, eq)| (snapshot_name(&outcome.spec.outputs, t), t, eq))
        .collect();
    if let Value::Object(map) = &mut result {
        map.insert("units".into(), RESULT_UNITS.into());
        map.insert("limit".into(), limit_json(&outcome.initial_limit));
        map.insert("fields".into(), initial.map_or(Value::Null, fields_json));
        map.insert("history".into(), history_json(h));
        let snaps = snapshots.iter().map(|(_, t, eq)| snapshot_json(*t, eq));
        map.insert("snapshots".into(), Value::Array(snaps.collect()));
        map.insert(
            "instability".into(),
            h.instability
                .as_ref()
                .map_or(Value::Null, |i| match &i.state {
                    Some(st) => snapshot_json(i.time, st),
                    // The paper's method found no state at all (no equilibrium at t = 0).
                    None => json!({ "time": i.time, "fields": null }),
                }),
        );
    }
    let mut out = Staging::new(dir)?;
    out.write("result.json", json_text(&result).as_bytes())?;
    if let Some(fields) = initial {
        out.write("fields.csv", fields_csv(fields).as_bytes())?;
    }
    out.write("history.csv", history_csv(h).as_bytes())?;
    for (name, _, eq) in &snapshots {
        let file = format!("fields_t{name}.csv");
        out.write(&file, fields_csv(&eq.fields).as_bytes())?;
    }
    if let Some(state) = h.instability.as_ref().and_then(|i| i.state.as_ref()) {
        out.write(
            "fields_instability.csv",
            fields_csv(&state.fields).as_bytes(),
        )?;
    }
    if vtk {
        let mut entries: Vec<(f64, String, &Fields)> = Vec::new();
        if let Some(fields) = initial
            && !h.snapshot_times.contains(&0.0)
        {
            entries.push((0.0, format!("membrane_t{}.vtu", csv_number(0.0)), fields));
        }
        for (name, t, eq) in &snapshots {
            entries.push((*t, format!("membrane_t{name}.vtu"), &eq.fields));
        }
        if let Some(i) = &h.instability
            && let Some(state) = &i.state
        {
            entries.push((i.time, "membrane_instability.vtu".into(), &state.fields));
        }
        for (_, file, fields) in &entries {
            out.write(file, Mesh::revolve(fields, SEGMENTS).to_vtu().as_bytes())?;
        }
        let list: Vec<(f64, String)> = entries.iter().map(|(t, f, _)| (*t, f.clone())).collect();
        out.write(MEMBRANE_PVD, pvd(&list).as_bytes())?;
    }
    out.commit()
}

/// The `<time>` of `fields_t<time>.csv`: the requested output time nearest to the snapshot's
/// (the paper's method keeps the step nearest to each output), written as in CSV.
fn snapshot_name(outputs: &[f64], t: f64) -> String {
    let nearest = outputs
        .iter()
        .copied()
        .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
        .unwrap_or(t);
    csv_number(nearest)
}

/// The name of the scene's (validated) treatment of compression.
fn solver_name(scene: &Scene) -> &'static str {
    scene
        .solver
        .as_deref()
        .and_then(Discretisation::from_name)
        .unwrap_or_else(crate::validate::default_solver)
        .name()
}

fn wrinkling_name(scene: &Scene) -> &'static str {
    scene
        .wrinkling
        .as_deref()
        .and_then(Wrinkling::from_name)
        .unwrap_or_default()
        .name()
}

/// `result.json`'s `history`: one array per column of [`History::columns`], then the
/// wrinkled and slack intervals of each step.
fn history_json(h: &History) -> Value {
    let mut map: Map<String, Value> = h
        .columns()
        .into_iter()
        .map(|(name, values)| (name, json!(values)))
        .collect();
    for (z, name) in ZONE_NAMES.iter().enumerate() {
        let zones: Vec<_> = h.points.iter().map(|q| q.zones()[z]).collect();
        map.insert(name.to_string(), json!(zones));
    }
    Value::Object(map)
}

/// Time, scalars and fields of one state (a snapshot, or the fold state).
fn snapshot_json(time: f64, eq: &Equilibrium) -> Value {
    let mut v = json!(state_summary(time, eq));
    if let Value::Object(map) = &mut v {
        map.insert(ZONE_NAMES[0].into(), json!(eq.fields.wrinkled()));
        map.insert(ZONE_NAMES[1].into(), json!(eq.fields.slack()));
        map.insert("fields".into(), fields_json(&eq.fields));
    }
    v
}

/// `history.csv`: one row per accepted step with the columns of [`History::columns`] (an
/// empty cell where the method computes no value), then the wrinkled and slack intervals,
/// each as `R0:R1` joined by `;` (empty when there are none).
fn history_csv(h: &History) -> String {
    let columns = h.columns();
    let mut header: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
    header.extend(ZONE_NAMES);
    let rows = h.points.iter().enumerate().map(|(i, q)| {
        let mut row: Vec<String> = columns
            .iter()
            .map(|(_, v)| v[i].map_or(String::new(), csv_number))
            .collect();
        for zones in q.zones() {
            let intervals: Vec<String> = zones
                .iter()
                .map(|[a, b]| format!("{}:{}", csv_number(*a), csv_number(*b)))
                .collect();
            row.push(intervals.join(";"));
        }
        row
    });
    rows_text(&header, rows)
}

/// Writes `dir/curve.json` (title, units, limit point, columns) and `dir/curve.csv`,
/// creating `dir` if needed, and for `states` (the equilibria of the curve's points, with
/// their fields) `membrane_<i>.vtu` per point and [`MEMBRANE_PVD`] listing them with the
/// pole stretch as their time; on an error `dir` is left as it was.
pub fn write_curve(
    dir: &Path,
    scene: &Scene,
    curve: &Curve,
    states: Option<&[Equilibrium]>,
) -> Result<(), IoError> {
    let p = &curve.points;
    let columns: Vec<(String, Vec<f64>)> = vec![
        (
            CURVE_COLUMNS[0].into(),
            p.iter().map(|c| c.pole_stretch).collect(),
        ),
        (
            CURVE_COLUMNS[1].into(),
            p.iter().map(|c| c.pressure).collect(),
        ),
        (
            CURVE_COLUMNS[2].into(),
            p.iter().map(|c| c.pole_height).collect(),
        ),
        (
            CURVE_COLUMNS[3].into(),
            p.iter().map(|c| c.volume).collect(),
        ),
    ];
    let borrowed: Vec<(String, &[f64])> =
        columns.iter().map(|(n, v)| (n.clone(), &v[..])).collect();
    let doc = json!({
        "title": scene.title,
        "prestretch": scene.prestretch,
        "units": RESULT_UNITS,
        "limit": limit_json(&curve.limit),
        "points": columns_json(&borrowed),
    });
    let mut out = Staging::new(dir)?;
    out.write("curve.json", json_text(&doc).as_bytes())?;
    out.write("curve.csv", csv_text(&borrowed).as_bytes())?;
    if let Some(states) = states {
        let mut list = Vec::new();
        for (i, eq) in states.iter().enumerate() {
            let file = format!("membrane_{i}.vtu");
            out.write(
                &file,
                Mesh::revolve(&eq.fields, SEGMENTS).to_vtu().as_bytes(),
            )?;
            list.push((eq.pole_stretch, file));
        }
        out.write(MEMBRANE_PVD, pvd(&list).as_bytes())?;
    }
    out.commit().map(|_| ())
}

fn limit_json(l: &LimitPoint) -> Value {
    json!({
        "pressure": l.pressure,
        "pole_stretch": l.pole_stretch,
        "pole_height": l.pole_height,
        "volume": l.volume,
    })
}

/// The fields as a JSON object of arrays, named by [`Fields::columns`].
fn fields_json(f: &Fields) -> Value {
    columns_json(&f.columns())
}

fn columns_json(columns: &[(String, &[f64])]) -> Value {
    let map: Map<String, Value> = columns
        .iter()
        .map(|(name, values)| (name.clone(), json!(values)))
        .collect();
    Value::Object(map)
}

fn fields_csv(f: &Fields) -> String {
    csv_text(&f.columns())
}

/// A number as CSV text: plain decimal where that is short, exponent form otherwise; both
/// are the shortest text that reads back to the same f64. NaN is `nan`.
fn csv_number(x: f64) -> String {
    let a = x.abs();
    if x.is_nan() {
        "nan".into()
    } else if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// JSON text as in the result files: objects pretty-printed (two spaces of indent, one key
/// a line), arrays that hold no object on one line (a field, a history column, the
/// wrinkled intervals), so that a column of numbers is one line. Numbers are written as by
/// `serde_json` (the shortest text that reads back to the same double); ends with a newline.
pub fn json_text(value: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, value, 0);
    out.push('\n');
    out
}

fn write_value(out: &mut String, value: &Value, indent: usize) {
    let pad = |out: &mut String, n: usize| out.extend(std::iter::repeat_n("  ", n));
    match value {
        Value::Object(map) if !map.is_empty() => {
            out.push('{');
            for (i, (key, v)) in map.iter().enumerate() {
                out.push_str(if i == 0 { "\n" } else { ",\n" });
                pad(out, indent + 1);
                out.push_str(&Value::String(key.clone()).to_string());
                out.push_str(": ");
                write_value(out, v, indent + 1);
            }
            out.push('\n');
            pad(out, indent);
            out.push('}');
        }
        Value::Array(items) if items.iter().any(holds_object) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                out.push_str(if i == 0 { "\n" } else { ",\n" });
                pad(out, indent + 1);
                write_value(out, v, indent + 1);
            }
            out.push('\n');
            pad(out, indent);
            out.push(']');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, v) in items.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_value(out, v, indent);
            }
            out.push(']');
        }
        // Scalars and the empty object, compact.
        other => out.push_str(&other.to_string()),
    }
}

/// True for an object, or an array with an object in it (which is pretty-printed).
fn holds_object(value: &Value) -> bool {
    match value {
        Value::Object(map) => !map.is_empty(),
        Value::Array(items) => items.iter().any(holds_object),
        _ => false,
    }
}

fn csv_text(columns: &[(String, &[f64])]) -> String {
    let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
    let rows = columns.iter().map(|(_, v)| v.len()).min().unwrap_or(0);
    let rows = (0..rows).map(|i| columns.iter().map(|(_, v)| csv_number(v[i])).collect());
    rows_text(&names, rows)
}

/// A header line and one line per row, the cells joined by commas (none holds a comma).
fn rows_text(header: &[&str], rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut text = header.join(",");
    text.push('\n');
    for row in rows {
        text.push_str(&row.join(","));
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_read_back_exactly() {
        for x in [
            0.0,
            -0.0,
            0.6,
            1.0,
            -1.25e-7,
            1.0 / 3.0,
            6.02e23,
            1e-4,
            9.99e-5,
        ] {
            let t = csv_number(x);
            assert_eq!(
                t.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {t}"
            );
        }
        assert_eq!(csv_number(0.6), "0.6");
        assert_eq!(csv_number(-1.25e-7), "-1.25e-7");
        assert_eq!(csv_number(f64::NAN), "nan");
        assert!(csv_number(f64::NAN).parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn json_text_keeps_arrays_of_numbers_on_one_line() {
        let v = json!({
            "a": [1.0, -0.0, 1.0 / 3.0],
            "b": {"c": [[0.1, 0.2]], "d": null, "e": {}},
            "f": [{"g": [1, 2]}, []],
            "h": "x\"y",
        });
        let text = json_text(&v);
        let want = r#"{
  "a": [1.0, -0.0, 0.3333333333333333],
  "b": {
    "c": [[0.1, 0.2]],
    "d": null,
    "e": {}
  },
  "f": [
    {
      "g": [1, 2]
    },
    []
  ],
  "h": "x\"y"
}
"#;
        assert_eq!(text, want);
        let back: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
    }

    #[test]
    fn snapshot_files_are_named_by_the_output_time() {
        let outputs = [0.0, 5.0, 10.0, 0.25];
        assert_eq!(snapshot_name(&outputs, 5.0), "5");
        // A fixed step lands near, not on, the output time.
        assert_eq!(snapshot_name(&outputs, 9.999999999999998), "10");
        assert_eq!(snapshot_name(&outputs, 0.26), "0.25");
        assert_eq!(snapshot_name(&outputs, 0.0), "0");
    }
}
