//! Result files: the summary object, `result.json` + `fields.csv` of one equilibrium,
//! `result.json` + `history.csv` + `fields_t<time>.csv` of a creep history, `curve.json` +
//! `curve.csv` of an equilibrium curve. All numbers are non-dimensional; a number that is
//! not defined (NaN) is `null` in JSON and `nan` in CSV.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use hmem_solver::problem::ERROR_METHOD;
use hmem_solver::{Curve, Equilibrium, Fields, History, LimitPoint, Method, Report};
use serde_json::{Map, Value, json};

use crate::error::IoError;
use crate::job::{HistoryOutcome, Outcome};
use crate::scene::Scene;
use crate::units::RESULT_UNITS;

/// Columns of `fields.csv` and keys of `result.json`'s `fields`, in order.
pub const FIELD_COLUMNS: [&str; 11] = [
    "R", "r", "z", "phi", "lambda1", "lambda2", "lambda3", "s1", "s2", "sigma1", "sigma2",
];

/// Columns of `curve.csv` and keys of `curve.json`'s `points`, in order.
pub const CURVE_COLUMNS: [&str; 4] = ["pole_stretch", "pressure", "pole_height", "volume"];

/// Columns of `history.csv`, in order (`result.json`'s `history` has the same keys, with
/// `wrinkled` for `wrinkled_intervals`, and `min_dissipation_rate`).
pub const HISTORY_COLUMNS: [&str; 7] = [
    "time",
    "pressure",
    "pole_stretch",
    "pole_height",
    "volume",
    "limit_pressure",
    "wrinkled_intervals",
];

/// The scalars of a solved scene (docs/scene.md, "Results").
pub fn summary(scene: &Scene, report: &Report) -> Value {
    let eq = &report.equilibrium;
    let lim = &report.limit;
    json!({
        "title": scene.title,
        "prestretch": scene.prestretch,
        "control": if scene.pressure.is_some() { "pressure" } else { "pole_stretch" },
        "pressure": eq.pressure,
        "pole_stretch": eq.pole_stretch,
        "pole_height": eq.pole_height,
        "volume": eq.volume,
        "limit_pressure": lim.pressure,
        "limit_pole_stretch": lim.pole_stretch,
        "limit_pole_height": lim.pole_height,
        "limit_volume": lim.volume,
        "wrinkled": report.wrinkled,
        "error_estimate": report.error_estimate,
        "error_method": ERROR_METHOD,
        "stats": {
            "accepted": report.stats.accepted,
            "rejected": report.stats.rejected,
            "rhs_evals": report.stats.rhs_evals,
        },
    })
}

/// The summary of a history (docs/scene.md, "Results"): the t = 0 keys of [`summary`], then
/// `method`, `status`, `instability_time`, `final` and `history_stats`. Without an
/// equilibrium at t = 0 (P(0) above the limit pressure) the t = 0 state's keys are `null`.
pub fn history_summary(scene: &Scene, outcome: &HistoryOutcome) -> Value {
    let h = &outcome.history;
    let mut s = match &outcome.initial {
        Some(report) => summary(scene, report),
        None => {
            let lim = &outcome.initial_limit;
            json!({
                "title": scene.title,
                "prestretch": scene.prestretch,
                "control": "pressure",
                "pressure": outcome.spec.pressure.value(0.0),
                "pole_stretch": null,
                "pole_height": null,
                "volume": null,
                "limit_pressure": lim.pressure,
                "limit_pole_stretch": lim.pole_stretch,
                "limit_pole_height": lim.pole_height,
                "limit_volume": lim.volume,
                "wrinkled": null,
                "error_estimate": null,
                "error_method": ERROR_METHOD,
                "stats": null,
            })
        }
    };
    let fixed_steps = matches!(outcome.spec.method, Method::Paper { .. });
    let last = match (&h.instability, h.final_point()) {
        // The qu2024 method has no fold state: its instability state is the last step's,
        // one time step before t_c, and is reported at its own time.
        (Some(_), Some(p)) if fixed_steps => point_json(p),
        (Some(i), _) => state_json(i.time, &i.state),
        (None, Some(p)) => point_json(p),
        (None, None) => Value::Null,
    };
    if let Value::Object(map) = &mut s {
        map.insert("method".into(), outcome.spec.method.name().into());
        let status = if outcome.is_unstable() {
            "instability"
        } else {
            "completed"
        };
        map.insert("status".into(), status.into());
        map.insert(
            "instability_time".into(),
            json!(h.instability.as_ref().map(|i| i.time)),
        );
        map.insert("final".into(), last);
        map.insert(
            "history_stats".into(),
            json!({
                "steps": h.stats.steps,
                "rejected": h.stats.rejected,
                "equilibria": h.stats.equilibria,
                "radial_nodes": h.stats.radial_nodes,
            }),
        );
    }
    s
}

/// [`summary`] or [`history_summary`], whichever the outcome is.
pub fn outcome_summary(scene: &Scene, outcome: &Outcome) -> Value {
    match outcome {
        Outcome::Equilibrium(report) => summary(scene, report),
        Outcome::History(h) => history_summary(scene, h),
    }
}

/// The scalars of one accepted step (`final` of the summary).
fn point_json(p: &hmem_solver::HistoryPoint) -> Value {
    json!({
        "time": p.time,
        "pressure": p.pressure,
        "pole_stretch": p.pole_stretch,
        "pole_height": p.pole_height,
        "volume": p.volume,
    })
}

/// The scalars of one state at `time` (`final` of the summary).
fn state_json(time: f64, eq: &Equilibrium) -> Value {
    json!({
        "time": time,
        "pressure": eq.pressure,
        "pole_stretch": eq.pole_stretch,
        "pole_height": eq.pole_height,
        "volume": eq.volume,
    })
}

/// Writes `dir/result.json` (summary, units, limit point, fields) and `dir/fields.csv`,
/// creating `dir` if needed.
pub fn write_result(dir: &Path, scene: &Scene, report: &Report) -> Result<(), IoError> {
    let columns = field_columns(&report.equilibrium.fields);
    let mut result = summary(scene, report);
    if let Value::Object(map) = &mut result {
        map.insert("units".into(), RESULT_UNITS.into());
        map.insert("limit".into(), limit_json(&report.limit));
        map.insert("fields".into(), columns_json(&columns));
    }
    create_dir(dir)?;
    write_json(&dir.join("result.json"), &result)?;
    write_csv(&dir.join("fields.csv"), &columns)
}

/// Writes the files of a history to `dir` (created if needed) and returns their paths:
/// `result.json` (the history summary, `units`, `limit` and `fields` of t = 0, `history`,
/// `snapshots`, `instability`), `fields.csv` (t = 0, if there is an equilibrium then),
/// `history.csv`, `fields_t<time>.csv` per output time reached and `fields_instability.csv`.
pub fn write_history(
    dir: &Path,
    scene: &Scene,
    outcome: &HistoryOutcome,
) -> Result<Vec<PathBuf>, IoError> {
    let h = &outcome.history;
    let mut result = history_summary(scene, outcome);
    let initial = outcome
        .initial
        .as_ref()
        .map(|r| field_columns(&r.equilibrium.fields));
    let snapshots: Vec<(String, f64, &Equilibrium)> = h
        .snapshot_times
        .iter()
        .zip(&h.snapshots)
        .map(|(&t, eq)| (snapshot_name(&outcome.spec.outputs, t), t, eq))
        .collect();
    if let Value::Object(map) = &mut result {
        map.insert("units".into(), RESULT_UNITS.into());
        map.insert("limit".into(), limit_json(&outcome.initial_limit));
        map.insert(
            "fields".into(),
            initial.as_ref().map_or(Value::Null, |c| columns_json(c)),
        );
        map.insert("history".into(), history_json(h));
        map.insert(
            "snapshots".into(),
            Value::Array(
                snapshots
                    .iter()
                    .map(|(_, t, eq)| snapshot_json(*t, eq))
                    .collect(),
            ),
        );
        map.insert(
            "instability".into(),
            h.instability
                .as_ref()
                .map_or(Value::Null, |i| snapshot_json(i.time, &i.state)),
        );
    }
    create_dir(dir)?;
    let mut written = Vec::new();
    let file = dir.join("result.json");
    write_json(&file, &result)?;
    written.push(file);
    if let Some(columns) = &initial {
        let file = dir.join("fields.csv");
        write_csv(&file, columns)?;
        written.push(file);
    }
    let file = dir.join("history.csv");
    write_history_csv(&file, h)?;
    written.push(file);
    for (name, _, eq) in &snapshots {
        let file = dir.join(format!("fields_t{name}.csv"));
        write_csv(&file, &field_columns(&eq.fields))?;
        written.push(file);
    }
    if let Some(i) = &h.instability {
        // The qu2024 method has no fold state when there is no equilibrium at t = 0.
        if !i.state.fields.radius.is_empty() {
            let file = dir.join("fields_instability.csv");
            write_csv(&file, &field_columns(&i.state.fields))?;
            written.push(file);
        }
    }
    Ok(written)
}

/// The `<time>` of `fields_t<time>.csv`: the requested output time nearest to the snapshot's
/// (the `qu2024` method keeps the step nearest to each output), written as in CSV.
fn snapshot_name(outputs: &[f64], t: f64) -> String {
    let nearest = outputs
        .iter()
        .copied()
        .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
        .unwrap_or(t);
    csv_number(nearest)
}

fn history_json(h: &History) -> Value {
    let p = &h.points;
    let column = |f: fn(&hmem_solver::HistoryPoint) -> f64| -> Value {
        json!(p.iter().map(f).collect::<Vec<f64>>())
    };
    json!({
        "time": column(|q| q.time),
        "pressure": column(|q| q.pressure),
        "pole_stretch": column(|q| q.pole_stretch),
        "pole_height": column(|q| q.pole_height),
        "volume": column(|q| q.volume),
        "limit_pressure": column(|q| q.limit_pressure),
        "wrinkled": p.iter().map(|q| q.wrinkled.clone()).collect::<Vec<_>>(),
        "min_dissipation_rate": column(|q| q.min_dissipation_rate),
    })
}

/// Time, scalars and fields of one state (a snapshot, or the fold state).
fn snapshot_json(time: f64, eq: &Equilibrium) -> Value {
    let mut v = state_json(time, eq);
    if let Value::Object(map) = &mut v {
        let fields = if eq.fields.radius.is_empty() {
            Value::Null
        } else {
            columns_json(&field_columns(&eq.fields))
        };
        map.insert("wrinkled".into(), json!(eq.fields.wrinkled()));
        map.insert("fields".into(), fields);
    }
    v
}

/// `history.csv`: one row per accepted step; the wrinkled intervals as `R0:R1` joined by `;`
/// (empty when there are none).
fn write_history_csv(file: &Path, h: &History) -> Result<(), IoError> {
    let rows = h.points.iter().map(|q| {
        let intervals: Vec<String> = q
            .wrinkled
            .iter()
            .map(|[a, b]| format!("{}:{}", csv_number(*a), csv_number(*b)))
            .collect();
        vec![
            csv_number(q.time),
            csv_number(q.pressure),
            csv_number(q.pole_stretch),
            csv_number(q.pole_height),
            csv_number(q.volume),
            csv_number(q.limit_pressure),
            intervals.join(";"),
        ]
    });
    write_rows(file, &HISTORY_COLUMNS, rows)
}

/// Writes `dir/curve.json` (title, units, limit point, columns) and `dir/curve.csv`,
/// creating `dir` if needed.
pub fn write_curve(dir: &Path, scene: &Scene, curve: &Curve) -> Result<(), IoError> {
    let p = &curve.points;
    let columns: Vec<(&str, Vec<f64>)> = vec![
        (CURVE_COLUMNS[0], p.iter().map(|c| c.pole_stretch).collect()),
        (CURVE_COLUMNS[1], p.iter().map(|c| c.pressure).collect()),
        (CURVE_COLUMNS[2], p.iter().map(|c| c.pole_height).collect()),
        (CURVE_COLUMNS[3], p.iter().map(|c| c.volume).collect()),
    ];
    let borrowed: Vec<(&str, &[f64])> = columns.iter().map(|(n, v)| (*n, &v[..])).collect();
    let doc = json!({
        "title": scene.title,
        "prestretch": scene.prestretch,
        "units": RESULT_UNITS,
        "limit": limit_json(&curve.limit),
        "points": columns_json(&borrowed),
    });
    create_dir(dir)?;
    write_json(&dir.join("curve.json"), &doc)?;
    write_csv(&dir.join("curve.csv"), &borrowed)
}

fn field_columns(f: &Fields) -> Vec<(&'static str, &[f64])> {
    let arrays: [&[f64]; 11] = [
        &f.radius, &f.r, &f.z, &f.phi, &f.lambda1, &f.lambda2, &f.lambda3, &f.s1, &f.s2, &f.sigma1,
        &f.sigma2,
    ];
    FIELD_COLUMNS.into_iter().zip(arrays).collect()
}

fn limit_json(l: &LimitPoint) -> Value {
    json!({
        "pressure": l.pressure,
        "pole_stretch": l.pole_stretch,
        "pole_height": l.pole_height,
        "volume": l.volume,
    })
}

fn columns_json(columns: &[(&str, &[f64])]) -> Value {
    let map: Map<String, Value> = columns
        .iter()
        .map(|(name, values)| (name.to_string(), json!(values)))
        .collect();
    Value::Object(map)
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

fn create_dir(dir: &Path) -> Result<(), IoError> {
    fs::create_dir_all(dir).map_err(|source| IoError::Write {
        file: dir.to_path_buf(),
        source,
    })
}

fn write_json(file: &Path, value: &Value) -> Result<(), IoError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| IoError::Write {
        file: file.to_path_buf(),
        source: e.into(),
    })?;
    text.push('\n');
    fs::write(file, text).map_err(|source| write_error(file, source))
}

fn write_csv(file: &Path, columns: &[(&str, &[f64])]) -> Result<(), IoError> {
    let names: Vec<&str> = columns.iter().map(|(n, _)| *n).collect();
    let rows = columns.iter().map(|(_, v)| v.len()).min().unwrap_or(0);
    let rows = (0..rows).map(|i| columns.iter().map(|(_, v)| csv_number(v[i])).collect());
    write_rows(file, &names, rows)
}

/// A header line and one line per row, the cells joined by commas (none holds a comma).
fn write_rows(
    file: &Path,
    header: &[&str],
    rows: impl Iterator<Item = Vec<String>>,
) -> Result<(), IoError> {
    let mut text = header.join(",");
    text.push('\n');
    for row in rows {
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let mut out = fs::File::create(file).map_err(|source| write_error(file, source))?;
    out.write_all(text.as_bytes())
        .map_err(|source| write_error(file, source))
}

fn write_error(file: &Path, source: std::io::Error) -> IoError {
    IoError::Write {
        file: PathBuf::from(file),
        source,
    }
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
    fn snapshot_files_are_named_by_the_output_time() {
        let outputs = [0.0, 5.0, 10.0, 0.25];
        assert_eq!(snapshot_name(&outputs, 5.0), "5");
        // A fixed step lands near, not on, the output time.
        assert_eq!(snapshot_name(&outputs, 9.999999999999998), "10");
        assert_eq!(snapshot_name(&outputs, 0.26), "0.25");
        assert_eq!(snapshot_name(&outputs, 0.0), "0");
    }
}
