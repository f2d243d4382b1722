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
        "slack",
        "wrinkling",
        "error_estimate",
        "error_method",
        "stats",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}: {s}");
    }
    assert!(s["wrinkled"].is_array());
    // A scene at t = 0 is collocated by default: its work is Newton's, at some degree.
    assert_eq!(s["solver"], "collocation");
    assert!(s["stats"]["newton_iterations"].as_u64().unwrap() > 0, "{s}");
    assert!(
        s["stats"]["collocation_degree"].as_u64().unwrap() >= 6,
        "{s}"
    );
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

/// A creep scene of the paper's material (one branch, fraction 0.5, τ = 1) under `pressure`
/// (a number or a program, as JSON text) with the `time` object `time`.
fn creep_scene(dir: &Path, name: &str, pressure: &str, time: &str) {
    std::fs::write(
        dir.join(name),
        format!(
            r#"{{"pressure": {pressure},
                "material": {{"maxwell": [{{"fraction": 0.5, "relaxation_time": 1}}]}},
                "time": {time}, "tolerance": 1e-6}}"#
        ),
    )
    .unwrap();
}

/// The one JSON line of `hmem run FILE --summary`, which must succeed.
fn run_summary(file: &str, cwd: &Path) -> Value {
    let o = hmem(&["run", file, "--summary"], cwd);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "stderr: {}", stderr(&o));
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert_eq!(stdout.trim_end().lines().count(), 1, "{stdout}");
    serde_json::from_str(&stdout).unwrap()
}

/// Header and rows of a CSV file of numbers (`nan` included); of `history.csv` the numbers
/// only (its last two columns list intervals).
fn read_csv(file: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    // The last two columns of history.csv hold intervals, not numbers.
    let numbers = if header == HISTORY_HEADER {
        header.split(',').count() - 2
    } else {
        usize::MAX
    };
    let rows = lines
        .map(|l| {
            l.split(',')
                .take(numbers)
                .map(|x| x.parse().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

fn read_json(file: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(file).unwrap()).unwrap()
}

/// The columns of a history with one Maxwell branch (its dashpot stretches at the pole).
const HISTORY_HEADER: &str = "time,pressure,pole_stretch,pole_height,volume,limit_pressure,\
                              min_dissipation_rate,pole_xi1_0,pole_xi2_0,wrinkled,slack";
/// The fields of a membrane with one Maxwell branch.
const FIELDS_HEADER: &str = "R,r,z,phi,lambda1,lambda2,lambda3,s1,s2,sigma1,sigma2,xi1_0,xi2_0";

#[test]
fn creep_history_writes_history_csv_and_fields_at_the_output_times() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "creep.json",
        "0.8",
        r#"{"end": 10, "outputs": [5, 10]}"#,
    );
    let o = hmem(&["run", "creep.json", "--out", "res"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    // No progress bar when stderr is not a terminal: only the closing lines.
    let err = stderr(&o);
    assert!(!err.contains('\r') && !err.contains('\x1b'), "{err:?}");
    assert!(err.contains("completed to t = 10"), "{err}");
    let out = dir.path().join("res");
    assert_eq!(
        entries(&out),
        [
            "fields.csv",
            "fields_t10.csv",
            "fields_t5.csv",
            "history.csv",
            "result.json"
        ]
    );

    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HISTORY_HEADER));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert!(rows.len() > 5, "{} steps", rows.len());
    assert!(rows.iter().all(|r| r.len() == 11));
    let col = |j: usize| -> Vec<f64> { rows.iter().map(|r| r[j].parse().unwrap()).collect() };
    let (time, height) = (col(0), col(3));
    assert_eq!((time[0], *time.last().unwrap()), (0.0, 10.0));
    assert!(time.windows(2).all(|w| w[1] > w[0]), "{time:?}");
    assert!(time.contains(&5.0), "the stepper lands on the output time");
    assert!(col(1).iter().all(|&p| p == 0.8));
    // Under constant load the membrane creeps: the pole rises at every step.
    assert!(height.windows(2).all(|w| w[1] > w[0]), "{height:?}");
    assert!(col(5).iter().all(|&l| l > 0.8), "in equilibrium throughout");

    for t in ["5", "10"] {
        let (header, fields) = read_csv(&out.join(format!("fields_t{t}.csv")));
        assert_eq!(header, FIELDS_HEADER);
        assert_eq!(fields.len(), 101, "output_points");
    }
    let (_, f5) = read_csv(&out.join("fields_t5.csv"));
    let (_, f10) = read_csv(&out.join("fields_t10.csv"));
    let i5 = time.iter().position(|&t| t == 5.0).unwrap();
    assert_eq!(f5[0][2], height[i5], "z at the pole is the pole height");
    assert!(f10[0][2] > f5[0][2]);

    let result = read_json(&out.join("result.json"));
    assert_eq!(result["status"], "completed");
    assert_eq!(
        result["history"]["time"].as_array().unwrap().len(),
        rows.len()
    );
    assert_eq!(
        result["history"]["pole_height"][i5].as_f64().unwrap(),
        height[i5]
    );
    let snaps = result["snapshots"].as_array().unwrap();
    let times: Vec<f64> = snaps.iter().map(|s| s["time"].as_f64().unwrap()).collect();
    assert_eq!(times, [5.0, 10.0]);
    assert_eq!(snaps[0]["fields"]["z"][0].as_f64().unwrap(), f5[0][2]);
    assert!(result["instability"].is_null());
    // The t = 0 part is that of the scene without `time`.
    assert_eq!(result["fields"]["R"].as_array().unwrap().len(), 101);
    assert_eq!(result["pole_height"].as_f64().unwrap(), {
        let (_, f0) = read_csv(&out.join("fields.csv"));
        f0[0][2]
    });
}

#[test]
fn creep_summary_reports_completion_and_the_final_state() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "creep.json",
        "0.8",
        r#"{"end": 10, "outputs": [5, 10]}"#,
    );
    let s = run_summary("creep.json", dir.path());
    assert!(s["instability_time"].is_null(), "{s}");
    assert_eq!(s["status"], "completed");
    assert_eq!(s["method"], "adaptive");
    assert_eq!(s["final"]["time"], 10.0);
    let (h0, h) = (
        s["pole_height"].as_f64().unwrap(),
        s["final"]["pole_height"].as_f64().unwrap(),
    );
    assert!(
        h > h0 * 1.2,
        "creep: pole height {h0} at t = 0, {h} at t = 10"
    );
    assert!(s["history_stats"]["steps"].as_u64().unwrap() > 0);
    assert_eq!(s["pressure"], 0.8);
    assert!(s["limit_pressure"].as_f64().unwrap() > 1.8, "{s}");
    assert!(entries(dir.path()) == ["creep.json"]);
}

#[test]
fn creep_at_p_1_loses_equilibrium_at_the_instability_time() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(dir.path(), "p1.json", "1.0", r#"{"end": 40}"#);
    let s = run_summary("p1.json", dir.path());
    assert_eq!(s["status"], "instability", "{s}");
    let tc = s["instability_time"].as_f64().unwrap();
    assert!((tc - 12.7467).abs() < 1e-3, "t_c = {tc}");
    assert_eq!(s["final"]["time"].as_f64().unwrap(), tc);
    assert!(s["final"]["pole_height"].as_f64().unwrap() > s["pole_height"].as_f64().unwrap());

    let o = hmem(&["run", "p1.json", "--out", "o"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("instability at t = 12.74"),
        "{}",
        stderr(&o)
    );
    let out = dir.path().join("o");
    assert_eq!(
        entries(&out),
        [
            "fields.csv",
            "fields_instability.csv",
            "history.csv",
            "result.json"
        ]
    );
    let (header, fold) = read_csv(&out.join("fields_instability.csv"));
    assert_eq!(header, FIELDS_HEADER);
    let result = read_json(&out.join("result.json"));
    assert_eq!(result["instability"]["time"].as_f64().unwrap(), tc);
    assert_eq!(
        result["instability"]["fields"]["z"][0].as_f64().unwrap(),
        fold[0][2]
    );
    // The history's rows end at the fold state, at t_c.
    let times = result["history"]["time"].as_array().unwrap();
    assert_eq!(times.last().unwrap().as_f64().unwrap(), tc);
    assert!(times[times.len() - 2].as_f64().unwrap() < tc);
}

#[test]
fn creep_above_the_limit_pressure_is_unstable_at_once() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "p25.json",
        "2.5",
        r#"{"end": 10, "outputs": [5]}"#,
    );
    let s = run_summary("p25.json", dir.path());
    assert_eq!(s["status"], "instability", "{s}");
    assert_eq!(s["instability_time"], 0.0);
    // No equilibrium at t = 0, but the limit point that explains why.
    assert!(s["pole_height"].is_null(), "{s}");
    assert!(s["limit_pressure"].as_f64().unwrap() < 2.5);
    let o = hmem(&["run", "p25.json", "--out", "o"], dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The summary line says why, with both values.
    let err = stderr(&o);
    assert!(
        err.contains("P(0) = 2.5 is above the limit pressure 1.879")
            && err.contains("no equilibrium exists at t = 0"),
        "{err}"
    );
    assert_eq!(
        entries(&dir.path().join("o")),
        ["fields_instability.csv", "history.csv", "result.json"]
    );
}

#[test]
fn a_ramp_program_is_followed_and_held() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "ramp.json",
        "[[0, 0], [2, 0.8]]",
        r#"{"end": 6, "outputs": [1, 6]}"#,
    );
    let s = run_summary("ramp.json", dir.path());
    assert_eq!(s["status"], "completed", "{s}");
    assert_eq!(s["pressure"], 0.0, "the t = 0 keys are at P(0)");
    assert_eq!(s["final"]["pressure"], 0.8);
    let o = hmem(&["run", "ramp.json", "--out", "o"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("o");
    let (_, rows) = read_csv(&out.join("history.csv"));
    assert!(
        rows.iter().any(|r| r[0] == 2.0),
        "the stepper stops at t = 2"
    );
    for r in &rows {
        let want = 0.4 * r[0].min(2.0);
        assert!((r[1] - want).abs() < 1e-12, "P({}) = {}", r[0], r[1]);
    }
    assert!(out.join("fields_t1.csv").exists() && out.join("fields_t6.csv").exists());
}

#[test]
fn the_papers_method_finds_the_instability_to_a_time_step() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "qu.json",
        "1.0",
        r#"{"end": 40, "outputs": [5], "method": "qu2024", "time_step": 0.1,
            "radial_steps": 50}"#,
    );
    let s = run_summary("qu.json", dir.path());
    assert_eq!(s["method"], "paper");
    assert_eq!(s["status"], "instability", "{s}");
    let tc = s["instability_time"].as_f64().unwrap();
    assert!((tc - 12.75).abs() < 0.2, "t_c = {tc}");
    let o = hmem(&["run", "qu.json", "--out", "o"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("o");
    // The method has no limit pressure and no dissipation: empty cells in CSV, null in JSON.
    let text = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(HISTORY_HEADER));
    for row in lines {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!((cells[5], cells[6]), ("", ""), "{row}");
        assert!(cells[..5].iter().all(|c| c.parse::<f64>().is_ok()), "{row}");
    }
    let result = read_json(&out.join("result.json"));
    assert!(result["history"]["limit_pressure"][0].is_null());
    // Its fields are on its own radial grid.
    let (_, f5) = read_csv(&out.join("fields_t5.csv"));
    assert_eq!(f5.len(), 51);
}

/// Every way a scene can be wrong: exit 2, the JSON path and the reason on stderr,
/// nothing on stdout, and no file or directory written, for `run --out` and `run --summary`.
#[test]
fn every_kind_of_bad_scene_exits_2_with_its_path_and_writes_nothing() {
    let cases: [(&str, &str, &str); 10] = [
        (
            r#"{"pressure": 0.6, "colour": 1}"#,
            "at `colour`",
            "unknown field `colour`",
        ),
        (r#"{"pressure": "high"}"#, "at `pressure`", "invalid type"),
        (r#"{"pressure": NaN}"#, "at `pressure`", "expected value"),
        (
            r#"{"pressure": 0.6, "tolerance": 0}"#,
            "at `tolerance`",
            "tolerance must be in [1e-14, 0.1]",
        ),
        (
            r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.6, "relaxation_time": 1}, {"fraction": 0.6, "relaxation_time": 1}]}}"#,
            "at `material.maxwell`",
            "fractions sum to 1.2",
        ),
        (
            r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -2}]}}"#,
            "at `material.maxwell[0].relaxation_time`",
            "relaxation time must be positive",
        ),
        (
            r#"{"pressure": 0.6, "magnet": {"model": "coulomb", "coupling": 0.1}}"#,
            "at `magnet.model`",
            "unknown magnet model `coulomb`",
        ),
        (
            r#"{"pressure": 0.6, "prestretch": 0.9}"#,
            "at `prestretch`",
            "pre-stretch must be at least 1",
        ),
        (
            r#"{"pressure": 2.5}"#,
            "limit pressure 1.879",
            "above the limit pressure",
        ),
        (
            r#"{"pressure": 0.6, "tolerance": -1e-8}"#,
            "at `tolerance`",
            "tolerance must be in",
        ),
    ];
    for (text, path, reason) in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.json"), text).unwrap();
        for args in [
            vec!["run", "s.json", "--out", "o"],
            vec!["run", "s.json", "--summary"],
        ] {
            let o = hmem(&args, dir.path());
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{text}: {err}");
            assert!(err.contains("s.json"), "{text}: {err}");
            assert!(err.contains(path), "{text}: want {path:?} in {err}");
            assert!(err.contains(reason), "{text}: want {reason:?} in {err}");
            assert!(o.stdout.is_empty(), "{text}");
            assert_eq!(entries(dir.path()), ["s.json"], "{text}: {args:?}");
        }
    }
}

/// `hmem ARGS` in `cwd` with `input` on standard input.
fn hmem_with_stdin(args: &[&str], cwd: &Path, input: &str) -> Output {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_hmem"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("hmem runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

/// Every file under `dir` (recursively) with its contents, sorted: a directory's state.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().display().to_string();
            if p.is_dir() {
                out.push((format!("{rel}/"), Vec::new()));
                stack.push(p);
            } else {
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_failed_write_leaves_the_output_directory_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "creep.json",
        "0.8",
        r#"{"end": 4, "outputs": [2]}"#,
    );
    let cases: [(&[&str], &str); 3] = [
        (
            &["run", &fixture("hyper_p06"), "--out", "res"],
            "fields.csv",
        ),
        // The history's last file is in the way: all the others were written by then.
        (&["run", "creep.json", "--out", "res"], "fields_t2.csv"),
        (
            &["curve", &fixture("hyper_p06"), "--out", "res"],
            "curve.csv",
        ),
    ];
    for (args, blocked) in cases {
        let out = dir.path().join("res");
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(out.join(blocked)).unwrap();
        std::fs::write(out.join("result.json"), "an earlier result").unwrap();
        std::fs::write(out.join("curve.json"), "an earlier curve").unwrap();
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let before = snapshot(&out);
        let o = hmem(args, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(&format!("res/{blocked}: cannot write: is a directory")),
            "{args:?}: {err}"
        );
        assert_eq!(err.matches("is a directory").count(), 1, "{err}");
        assert_eq!(snapshot(&out), before, "{args:?}: res changed");
        assert_eq!(
            entries(dir.path()),
            ["creep.json", "res"],
            "{args:?}: the temporary directory is removed"
        );
    }
}

#[test]
fn a_successful_run_replaces_its_files_and_leaves_the_others() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a/b/res");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("result.json"), "an earlier result").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = hmem(
        &["run", &fixture("hyper_p06"), "--out", "a/b/res"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(entries(&out), ["fields.csv", "notes.txt", "result.json"]);
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(read_json(&out.join("result.json"))["pressure"], 0.6);
    assert_eq!(
        entries(&dir.path().join("a/b")),
        ["res"],
        "no temporary left"
    );
    // A new directory, with parents, is created.
    let o = hmem(
        &["curve", &fixture("hyper_p06"), "--out", "c/d"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        entries(&dir.path().join("c/d")),
        ["curve.csv", "curve.json"]
    );
    assert_eq!(entries(&dir.path().join("c")), ["d"]);
}

#[test]
fn out_naming_a_file_is_refused_before_solving() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("taken"), "a file").unwrap();
    for args in [
        vec!["run", &fixture("hyper_p06"), "--out", "taken"],
        vec!["curve", &fixture("hyper_p06"), "--out", "taken"],
    ] {
        let o = hmem(&args, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("taken is a file, not a directory"), "{err}");
        assert_eq!(entries(dir.path()), ["taken"]);
        assert_eq!(
            std::fs::read_to_string(dir.path().join("taken")).unwrap(),
            "a file"
        );
    }
}

#[test]
fn a_scene_on_standard_input() {
    let dir = tempfile::tempdir().unwrap();
    let scene = std::fs::read_to_string(fixture("hyper_p06")).unwrap();
    let o = hmem_with_stdin(&["run", "-", "--summary"], dir.path(), &scene);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["pressure"], 0.6);
    let o = hmem_with_stdin(&["run", "-"], dir.path(), &scene);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        entries(&dir.path().join("out/stdin")),
        ["fields.csv", "result.json"]
    );
    let o = hmem_with_stdin(&["curve", "-", "--out", "c"], dir.path(), &scene);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(entries(&dir.path().join("c")), ["curve.csv", "curve.json"]);
    // Errors name `<stdin>`, from the parser, the validation and the solver.
    for (text, want) in [
        (
            r#"{"pressure": 0.6, "colour": 1}"#,
            "<stdin>: at `colour`: unknown field",
        ),
        (
            r#"{"pressure": 0.6, "tolerance": 0}"#,
            "<stdin>: at `tolerance`: tolerance must be in",
        ),
        (
            r#"{"pressure": 5}"#,
            "<stdin>: pressure 5: pressure 5 is above the limit",
        ),
        (
            "[1, 2]",
            "<stdin>: at top level: a scene is a JSON object (docs/scene.md), got an array",
        ),
    ] {
        let o = hmem_with_stdin(&["run", "-", "--summary"], dir.path(), text);
        assert_eq!(o.status.code(), Some(2), "{text}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{text}: {}", stderr(&o));
    }
}

#[test]
fn help_describes_the_scene_argument() {
    for command in ["run", "curve"] {
        let o = hmem(&[command, "--help"], Path::new("."));
        assert!(o.status.success());
        let help = String::from_utf8(o.stdout).unwrap();
        assert!(
            help.contains("<SCENE>  A scene file (docs/scene.md); `-` for standard input"),
            "{help}"
        );
    }
}

#[test]
fn an_unreadable_scene_says_why_once() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(&["run", "missing.json", "--summary"], dir.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(
        err.trim_end(),
        "error: missing.json: cannot read the scene: No such file or directory (os error 2)"
    );
}

#[test]
fn a_scene_with_a_byte_order_mark_runs() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bom.json"), "\u{feff}{\"pressure\": 0.6}").unwrap();
    assert_eq!(run_summary("bom.json", dir.path())["pressure"], 0.6);
}

#[test]
fn result_json_has_one_line_per_column_and_reads_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    creep_scene(
        dir.path(),
        "creep.json",
        "0.8",
        r#"{"end": 4, "outputs": [2]}"#,
    );
    let o = hmem(&["run", "creep.json", "--out", "res"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.path().join("res");
    let text = std::fs::read_to_string(out.join("result.json")).unwrap();
    // Each field and each history column is one line: `"name": [x, y, ...]`.
    let (_, fields) = read_csv(&out.join("fields.csv"));
    for (j, name) in FIELDS_HEADER.split(',').enumerate() {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("\"{name}\": [")))
            .unwrap_or_else(|| panic!("no line for {name}"));
        assert!(line.ends_with("],") || line.ends_with(']'), "{line}");
        // The numbers of the line are those of the CSV, bit for bit.
        let json: Vec<f64> =
            serde_json::from_str(line.trim_end_matches(',').split_once(": ").unwrap().1).unwrap();
        let csv: Vec<u64> = fields.iter().map(|r| r[j].to_bits()).collect();
        assert_eq!(
            json.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            csv,
            "{name}"
        );
    }
    let lines = text.lines().count();
    assert!(lines < 200, "{lines} lines");
    let result = read_json(&out.join("result.json"));
    let (_, history) = read_csv(&out.join("history.csv"));
    let column = |name: &str| -> Vec<u64> {
        result["history"][name]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap().to_bits())
            .collect()
    };
    for (j, name) in ["time", "pressure", "pole_stretch", "pole_height", "volume"]
        .into_iter()
        .enumerate()
    {
        let csv: Vec<u64> = history.iter().map(|r| r[j].to_bits()).collect();
        assert_eq!(column(name), csv, "{name}");
    }
    let tabs = text
        .lines()
        .filter(|l| l.trim_start().starts_with("\"time\": ["))
        .count();
    assert_eq!(tabs, 1, "the history's time column");
}

#[test]
fn a_history_that_leaves_the_tensile_domain_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    // An opposing zhao2019 field stronger than the relaxing membrane's tension.
    std::fs::write(
        dir.path().join("stall.json"),
        r#"{"pressure": 0.8, "magnet": {"model": "zhao2019", "coupling": -0.8, "fibre": "normal"},
            "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1}]},
            "time": {"end": 2}}"#,
    )
    .unwrap();
    for args in [
        vec!["run", "stall.json", "--summary"],
        vec!["run", "stall.json", "--out", "o"],
    ] {
        let o = hmem(&args, dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        // Already at t = 0 the shots either leave the tensile domain or miss the ring.
        assert!(
            err.starts_with(
                "error: stall.json: pressure 0.8, zhao2019 coupling -0.8, normal fibre: no \
                 tension equilibrium on the curve at pole stretch"
            ),
            "{err}"
        );
        assert!(err.contains("leave the tensile domain"), "{err}");
        assert!(o.stdout.is_empty());
        assert_eq!(entries(dir.path()), ["stall.json"], "nothing written");
    }
}

/// Sets the permission bits of `path` (Unix).
#[cfg(unix)]
fn chmod(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

#[cfg(unix)]
#[test]
fn a_read_only_output_directory_is_left_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("res");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("result.json"), "an earlier result").unwrap();
    chmod(&out, 0o555);
    chmod(dir.path(), 0o555);
    // A privileged user (root) writes anyway: there is nothing to test then.
    let privileged = std::fs::write(out.join("probe"), "").is_ok();
    if !privileged {
        let before = snapshot(&out);
        let o = hmem(&["run", &fixture("hyper_p06"), "--out", "res"], dir.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("res: cannot write: "), "{err}");
        assert_eq!(err.matches("Permission denied").count(), 1, "{err}");
        assert_eq!(snapshot(&out), before);
        assert_eq!(entries(dir.path()), ["res"]);
    }
    chmod(dir.path(), 0o755);
    chmod(&out, 0o755);
}

#[test]
fn flagged_compression_is_warned_about_and_relaxed_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let o = hmem(
        &["run", &fixture("wrinkled_qu2024_p02"), "--summary"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("membrane theory does not hold")
            && stderr(&o).contains("\"wrinkling\": \"relaxed\""),
        "{}",
        stderr(&o)
    );
    let flagged: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(flagged["wrinkling"], "flagged");

    let mut scene: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("wrinkled_qu2024_p02")).unwrap())
            .unwrap();
    scene["wrinkling"] = "relaxed".into();
    std::fs::write(dir.path().join("relaxed.json"), scene.to_string()).unwrap();
    let o = hmem(&["run", "relaxed.json", "--out", "res"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !stderr(&o).contains("hoop stress is compressive"),
        "{}",
        stderr(&o)
    );
    let csv = std::fs::read_to_string(dir.path().join("res/fields.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some(
            "R,r,z,phi,lambda1,lambda2,lambda3,s1,s2,sigma1,sigma2,tension_state,lambda2_material"
        )
    );
    let result = read_json(&dir.path().join("res/result.json"));
    let s = &result;
    assert_eq!(s["wrinkling"], "relaxed");
    // Both modes find one zone reaching the rim; the relaxed one starts further in.
    let start = |v: &Value| v["wrinkled"][0][0].as_f64().unwrap();
    assert!(start(s) < start(&flagged) && start(s) > 0.5, "{s}");
    assert_eq!(s["slack"], Value::Array(vec![]));
}

/// A sweep over pressures asked only for volumes continues each column from point to point;
/// asked also for the limit pressure, every point is solved alone. Both give the same rows:
/// the same statuses (points above the limit pressure fail alike) and volumes within twice
/// the tolerance (each is within it of the exact one).
#[test]
fn a_continued_sweep_agrees_with_points_solved_alone() {
    let dir = tempfile::tempdir().unwrap();
    let tol = 1e-6;
    std::fs::write(
        dir.path().join("base.json"),
        format!(
            r#"{{"pressure": 0.1, "magnet": {{"model": "qu2024", "coupling": 0.0}}, "tolerance": {tol}}}"#
        ),
    )
    .unwrap();
    let table = |columns: &str, out: &str| {
        let o = hmem(
            &[
                "sweep",
                "base.json",
                "--vary",
                "pressure=0.05:2.0:40",
                "--vary",
                "magnet.coupling=-0.1,0.0,0.1",
                "--columns",
                columns,
                "--out",
                out,
            ],
            dir.path(),
        );
        // Exit 3: some points (above the limit pressure) failed.
        assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
        let text = std::fs::read_to_string(dir.path().join(out).join("sweep.csv")).unwrap();
        text.lines()
            .skip(1)
            .map(|l| {
                // index, pressure, coupling, volume, ..., status, error (quoted if it has
                // commas): an ok row ends in `,ok,`.
                let volume = l.split(',').nth(3).and_then(|v| v.parse::<f64>().ok());
                let status = if l.ends_with(",ok,") { "ok" } else { "failed" };
                (volume, status.to_string())
            })
            .collect::<Vec<_>>()
    };
    let continued = table("volume", "a");
    let alone = table("volume,limit_pressure", "b");
    assert_eq!(continued.len(), 120);
    let failed = continued.iter().filter(|(_, s)| s != "ok").count();
    assert!(failed > 0 && failed < 60, "{failed} failed");
    for (i, ((v, s), (w, t))) in continued.iter().zip(&alone).enumerate() {
        assert_eq!(s, t, "point {i}");
        if let (Some(v), Some(w)) = (v, w) {
            assert!(
                (v - w).abs() <= 2.0 * tol * w.abs(),
                "point {i}: {v} vs {w}"
            );
        }
    }
}
