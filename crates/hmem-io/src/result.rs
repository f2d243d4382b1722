//! Result files: the summary object, `result.json` + `fields.csv` of one equilibrium,
//! `curve.json` + `curve.csv` of an equilibrium curve. All numbers are non-dimensional.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use hmem_solver::problem::ERROR_METHOD;
use hmem_solver::{Curve, Fields, LimitPoint, Report};
use serde_json::{Map, Value, json};

use crate::error::IoError;
use crate::scene::Scene;
use crate::units::RESULT_UNITS;

/// Columns of `fields.csv` and keys of `result.json`'s `fields`, in order.
pub const FIELD_COLUMNS: [&str; 11] = [
    "R", "r", "z", "phi", "lambda1", "lambda2", "lambda3", "s1", "s2", "sigma1", "sigma2",
];

/// Columns of `curve.csv` and keys of `curve.json`'s `points`, in order.
pub const CURVE_COLUMNS: [&str; 4] = ["pole_stretch", "pressure", "pole_height", "volume"];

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
/// are the shortest text that reads back to the same f64.
fn csv_number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) || !x.is_finite() {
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
    let mut text = names.join(",");
    text.push('\n');
    for i in 0..rows {
        let row: Vec<String> = columns.iter().map(|(_, v)| csv_number(v[i])).collect();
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
    }
}
