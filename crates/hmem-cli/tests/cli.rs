//! The `hmem` binary end to end: files written, summary printed, exit status and no output
//! on a bad scene.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

fn hmem(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hmem"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("hmem runs")
}

fn fixture(stem: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(format!("{stem}.json"));
    p.canonicalize().unwrap().display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Names of the entries of `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn run_writes_result_json_and_fields_csv() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(&["run", &fixture("hyper_p06"), "--out", "res"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("result.json"), "{}", stderr(&o));
    let out = dir.path().join("res");
    assert_eq!(entries(&out), ["fields.csv", "result.json"]);

    let csv = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("R,r,z,phi,lambda1,lambda2,lambda3,s1,s2,sigma1,sigma2")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 101, "default output_points");
    assert!(rows.iter().all(|r| r.len() == 11));
    // Pole first (R = 0, r = 0), rim last (R = 1, r = k = 1, z = 0).
    assert_eq!((rows[0][0], rows[0][1]), (0.0, 0.0));
    assert_eq!(rows[100][0], 1.0);
    assert!((rows[100][1] - 1.0).abs() < 1e-6 && rows[100][2].abs() < 1e-12);

    let result: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["pressure"], 0.6);
    assert!(
        result["units"]
            .as_str()
            .unwrap()
            .contains("non-dimensional")
    );
    assert_eq!(result["fields"]["sigma2"].as_array().unwrap().len(), 101);
    // The CSV and the JSON hold the same numbers.
    assert_eq!(result["fields"]["z"][0].as_f64().unwrap(), rows[0][2]);
    assert_eq!(result["limit"]["pressure"], result["limit_pressure"]);
}

#[test]
fn run_defaults_to_out_slash_scene_stem() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(&["run", &fixture("pole_stretch_1p5")], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        entries(&dir.path().join("out/pole_stretch_1p5")),
        ["fields.csv", "result.json"]
    );
}

#[test]
fn summary_prints_one_json_object_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(&["run", &fixture("qu2024_p06"), "--summary"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert_eq!(stdout.trim_end().lines().count(), 1, "{stdout}");
    let s: Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "title",
        "pressure",
        "pole_height",
        "pole_stretch",
        "volume",
        "limit_pressure",
        "limit_pole_stretch",
        "limit_pole_height",
        "wrinkled",
        "error_estimate",
        "error_method",
        "stats",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}: {s}");
    }
    assert!(s["wrinkled"].is_array());
    assert!(s["stats"]["rhs_evals"].as_u64().unwrap() > 0);
    assert!(entries(dir.path()).is_empty(), "{:?}", entries(dir.path()));
}

#[test]
fn curve_passes_through_the_limit_point() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(
        &[
            "curve",
            &fixture("hyper_p06"),
            "--out",
            "c",
            "--points",
            "41",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("c");
    assert_eq!(entries(&out), ["curve.csv", "curve.json"]);
    let csv = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("pole_stretch,pressure,pole_height,volume")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 41);
    let p: Vec<f64> = rows.iter().map(|r| r[1]).collect();
    let (imax, pmax) = p
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::MIN), |a, (i, x)| if x > a.1 { (i, x) } else { a });
    // The maximum is inside, the pressure rises to it and falls after it.
    assert!(
        imax > 0 && imax < p.len() - 1,
        "max at {imax} of {}",
        p.len()
    );
    assert!(p[..=imax].windows(2).all(|w| w[1] > w[0]), "{p:?}");
    assert!(p[imax..].windows(2).all(|w| w[1] < w[0]), "{p:?}");
    assert!(*p.last().unwrap() < pmax - 1e-3, "{p:?}");
    // The limit point of curve.json lies between the neighbours of the sampled maximum.
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("curve.json")).unwrap()).unwrap();
    let lim = doc["limit"]["pressure"].as_f64().unwrap();
    let lim_l0 = doc["limit"]["pole_stretch"].as_f64().unwrap();
    assert!(lim >= pmax - 1e-9 && lim < pmax * 1.01, "{lim} vs {pmax}");
    assert!(rows[imax - 1][0] < lim_l0 && lim_l0 < rows[imax + 1][0]);
    assert_eq!(doc["points"]["pressure"].as_array().unwrap().len(), 41);
}

#[test]
fn bad_scene_exits_2_names_the_path_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("bad.json");
    std::fs::write(
        &scene,
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -1}]}}"#,
    )
    .unwrap();
    for args in [
        vec!["run", "bad.json"],
        vec!["run", "bad.json", "--out", "o"],
        vec!["curve", "bad.json", "--out", "o"],
    ] {
        let o = hmem(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(
                "bad.json: at `material.maxwell[0].relaxation_time`: \
                 relaxation time must be positive, got -1"
            ),
            "{}",
            stderr(&o)
        );
        assert!(o.stdout.is_empty());
        assert_eq!(entries(dir.path()), ["bad.json"], "{args:?}");
    }
}

#[test]
fn unparsable_scene_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("s.json"),
        r#"{"pressure": 0.6, "magnet": 3}"#,
    )
    .unwrap();
    let o = hmem(&["run", "s.json", "--summary"], dir.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("at `magnet`: invalid type"),
        "{}",
        stderr(&o)
    );
    assert!(o.stdout.is_empty());
    let o = hmem(&["run", "missing.json"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(entries(dir.path()), ["s.json"]);
}

#[test]
fn pressure_above_the_limit_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p5.json"), r#"{"pressure": 5.0}"#).unwrap();
    for args in [vec!["run", "p5.json"], vec!["run", "p5.json", "--summary"]] {
        let o = hmem(&args, dir.path());
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains("p5.json"), "{err}");
        assert!(
            err.contains("pressure 5 is above the limit pressure 1.8"),
            "{err}"
        );
        assert!(o.stdout.is_empty());
        assert_eq!(entries(dir.path()), ["p5.json"]);
    }
}
