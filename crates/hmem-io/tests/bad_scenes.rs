//! Every way a scene can be wrong gives an error at the JSON path of the field at fault,
//! with a message that says what is wrong.

use hmem_io::{IoError, parse_scene};
use hmem_physics::MagnetModel;
use hmem_solver::{Control, Method, Program};

/// The error for `json`, parsing and validating; panics if the scene is accepted.
fn error(json: &str) -> IoError {
    match parse_scene(json).and_then(|s| s.to_problem()) {
        Ok(p) => panic!("scene accepted: {json}\n{p:?}"),
        Err(e) => e,
    }
}

#[track_caller]
fn assert_error(json: &str, path: &str, message: &str) {
    let e = error(json);
    assert_eq!(e.json_path(), Some(path), "path of: {e}");
    let text = e.message().unwrap_or_default();
    assert!(text.contains(message), "message {text:?} lacks {message:?}");
    // The displayed error names the path too.
    let shown = e.to_string();
    let want = if path.is_empty() {
        "at top level: ".to_string()
    } else {
        format!("at `{path}`: ")
    };
    assert!(shown.starts_with(&want), "{shown}");
}

#[test]
fn a_scene_with_every_key_is_accepted() {
    // The bad scenes below each break one thing of scenes like this one.
    let scene = parse_scene(
        r#"{
            "title": "all keys", "prestretch": 1.1, "pressure": -0.3,
            "material": { "maxwell": [ { "fraction": 0.25, "relaxation_time": 2.0 },
                                       { "fraction": 0.75, "relaxation_time": 0.5 } ],
                          "shear_modulus": 3e5 },
            "magnet": { "model": "yan2023", "remanence": 0.143, "applied_field": -0.1 },
            "tolerance": 1e-6, "output_points": 11
        }"#,
    )
    .unwrap();
    let p = scene.to_problem().unwrap();
    assert_eq!(p.control, Control::Pressure(-0.3));
    assert_eq!(p.prestretch, 1.1);
    assert_eq!(p.material.branches().len(), 2);
    assert_eq!(p.output_points, 11);
    let m = p.magnet.unwrap();
    assert_eq!(m.model, MagnetModel::Yan2023);
    let want = 0.143 * -0.1 / (4e-7 * std::f64::consts::PI * 3e5);
    assert!(
        (m.coupling - want).abs() < 1e-12 * want.abs(),
        "{}",
        m.coupling
    );
}

#[test]
fn defaults_fill_what_is_left_out() {
    let p = parse_scene(r#"{"pole_stretch": 1.2}"#)
        .unwrap()
        .to_problem()
        .unwrap();
    assert_eq!(p.prestretch, 1.0);
    assert_eq!(p.control, Control::PoleStretch(1.2));
    assert_eq!(p.tolerance, 1e-8);
    assert_eq!(p.output_points, 101);
    assert_eq!(p.magnet, None);
    assert_eq!(p.material, hmem_physics::Material::hyperelastic());
}

#[test]
fn unknown_key_at_top_level() {
    assert_error(
        r#"{"pressure": 0.6, "presure": 0.7}"#,
        "presure",
        "unknown field `presure`, expected one of `title`, `prestretch`, `pressure`",
    );
}

#[test]
fn unknown_key_nested() {
    assert_error(
        r#"{"pressure": 0.6,
            "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1, "tau": 2}]}}"#,
        "material.maxwell[0].tau",
        "unknown field `tau`, expected `fraction` or `relaxation_time`",
    );
    assert_error(
        r#"{"pressure": 0.6, "magnet": {"model": "qu2024", "coupling": 0.1, "B": 1}}"#,
        "magnet.B",
        "unknown field `B`",
    );
}

#[test]
fn wrong_type() {
    assert_error(
        r#"{"pressure": "0.6"}"#,
        "pressure",
        "invalid type: string \"0.6\", expected f64",
    );
    assert_error(
        r#"{"pressure": 0.6, "output_points": 10.5}"#,
        "output_points",
        "invalid type: floating point `10.5`, expected usize",
    );
}

#[test]
fn missing_required_key() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5}]}}"#,
        "material.maxwell[0]",
        "missing field `relaxation_time`",
    );
}

#[test]
fn nan_literal() {
    // JSON has no NaN: the parser stops at it, at the key it was meant for.
    assert_error(
        r#"{"pressure": NaN}"#,
        "pressure",
        "expected value at line 1",
    );
}

#[test]
fn non_finite_value() {
    // Too large for f64: serde_json refuses it rather than reading infinity.
    assert_error(
        r#"{"pressure": 0.6, "prestretch": 1e400}"#,
        "prestretch",
        "number out of range",
    );
    assert_error(r#"{"pressure": -1e999}"#, "pressure", "number out of range");
}

#[test]
fn non_positive_tolerance() {
    assert_error(
        r#"{"pressure": 0.6, "tolerance": 0}"#,
        "tolerance",
        "tolerance must be in [1e-14, 0.1], got 0",
    );
    assert_error(
        r#"{"pressure": 0.6, "tolerance": -1e-8}"#,
        "tolerance",
        "tolerance must be in [1e-14, 0.1], got -1e-8",
    );
    assert_error(
        r#"{"pressure": 0.6, "tolerance": 0.5}"#,
        "tolerance",
        "tolerance must be in [1e-14, 0.1], got 0.5",
    );
}

#[test]
fn tolerances_too_tight_to_reach() {
    assert_error(
        r#"{"pressure": 0.6, "tolerance": 1e-16}"#,
        "tolerance",
        "tolerance must be in [1e-14, 0.1], got 1e-16",
    );
    assert_error(
        r#"{"pressure": 0.6, "tolerance": 1e-300}"#,
        "tolerance",
        "got 1e-300",
    );
    assert_error(
        r#"{"pressure": 0.6, "tolerance": 1e-13,
            "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1}]},
            "time": {"end": 1}}"#,
        "tolerance",
        "a creep history needs a tolerance of at least 1e-12, got 1e-13",
    );
}

#[test]
fn histories_too_close_to_the_flat_membrane_to_resolve() {
    // The unit neo-Hookean at k = 1 without a field is slack when flat: its strains under
    // P = 1e-9 are 1e-7, below what a creeping state can be resolved to.
    let history = |pressure: &str| {
        format!(
            r#"{{"pressure": {pressure}, "time": {{"end": 1}},
                "material": {{"maxwell": [{{"fraction": 0.5, "relaxation_time": 1}}]}}}}"#
        )
    };
    assert_error(&history("1e-9"), "pressure", "got 1e-9");
    assert_error(
        &history("[[0, 0], [1, 1e-8]]"),
        "pressure[1][1]",
        "pressures of 0 or at least 1e-6",
    );
    // A ramp from 0 and a tensioned membrane are resolved.
    for scene in [
        history("[[0, 0], [1, 0.5]]"),
        r#"{"prestretch": 1.1, "pressure": 1e-9, "time": {"end": 1},
            "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1}]}}"#
            .to_string(),
    ] {
        assert!(parse_scene(&scene).unwrap().to_job().is_ok(), "{scene}");
    }
}

#[test]
fn fractions_summing_to_more_than_one() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [
            {"fraction": 0.6, "relaxation_time": 1}, {"fraction": 0.5, "relaxation_time": 2}]}}"#,
        "material.maxwell",
        "fractions sum to 1.1, more than 1",
    );
}

#[test]
fn fraction_out_of_range() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [
            {"fraction": 0.5, "relaxation_time": 1}, {"fraction": -0.1, "relaxation_time": 2}]}}"#,
        "material.maxwell[1].fraction",
        "fraction must be in [0, 1], got -0.1",
    );
}

#[test]
fn negative_relaxation_time() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -1}]}}"#,
        "material.maxwell[0].relaxation_time",
        "relaxation time must be positive, got -1",
    );
}

#[test]
fn unknown_magnet_model() {
    assert_error(
        r#"{"pressure": 0.6, "magnet": {"model": "dorfmann", "coupling": 0.1}}"#,
        "magnet.model",
        "unknown magnet model `dorfmann`; expected one of `qu2024`, `zhao2019`, `yan2023`",
    );
}

#[test]
fn prestretch_below_one() {
    assert_error(
        r#"{"pressure": 0.6, "prestretch": 0.9}"#,
        "prestretch",
        "pre-stretch must be at least 1, got 0.9",
    );
}

#[test]
fn both_pressure_and_pole_stretch() {
    assert_error(
        r#"{"pressure": 0.6, "pole_stretch": 1.5}"#,
        "pole_stretch",
        "give either `pressure` (load control) or `pole_stretch` (displacement control), not both",
    );
}

#[test]
fn neither_pressure_nor_pole_stretch() {
    assert_error(
        r#"{"prestretch": 1.1}"#,
        "",
        "missing the load: give `pressure` (load control) or `pole_stretch`",
    );
}

#[test]
fn pole_stretch_not_above_prestretch() {
    assert_error(
        r#"{"prestretch": 1.1, "pole_stretch": 1.05}"#,
        "pole_stretch",
        "pole stretch must exceed the pre-stretch 1.1, got 1.05",
    );
}

#[test]
fn physical_magnet_without_shear_modulus() {
    assert_error(
        r#"{"pressure": 0.6, "magnet": {"model": "zhao2019", "remanence": 0.143, "applied_field": 0.05}}"#,
        "material.shear_modulus",
        "needs `material.shear_modulus` (Pa)",
    );
}

#[test]
fn physical_magnet_with_half_the_fields() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"shear_modulus": 3e5},
            "magnet": {"model": "zhao2019", "remanence": 0.143}}"#,
        "magnet",
        "missing field `applied_field` (T)",
    );
}

#[test]
fn coupling_and_physical_magnet_together() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"shear_modulus": 3e5},
            "magnet": {"model": "zhao2019", "coupling": 0.1, "remanence": 0.143, "applied_field": 0.05}}"#,
        "magnet.coupling",
        "give either `coupling` or `remanence` and `applied_field`, not both",
    );
}

#[test]
fn magnet_without_strength() {
    assert_error(
        r#"{"pressure": 0.6, "magnet": {"model": "qu2024"}}"#,
        "magnet",
        "missing the field strength",
    );
}

#[test]
fn non_positive_shear_modulus() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"shear_modulus": 0}}"#,
        "material.shear_modulus",
        "shear modulus must be positive, got 0",
    );
}

#[test]
fn too_few_output_points() {
    assert_error(
        r#"{"pressure": 0.6, "output_points": 1}"#,
        "output_points",
        "output points must be between 2 and 100000, got 1",
    );
}

#[test]
fn a_history_scene_with_every_key_is_accepted() {
    let job = parse_scene(
        r#"{
            "pressure": [[0, 0], [2, 0.8], [5, 1.0]],
            "material": { "maxwell": [ { "fraction": 0.5, "relaxation_time": 1.0 } ] },
            "magnet": { "model": "qu2024", "coupling": [[1, 0.1], [3, -0.2]] },
            "time": { "end": 40, "outputs": [0, 2, 5, 10, 40], "method": "qu2024",
                      "time_step": 0.1, "radial_steps": 50 },
            "tolerance": 1e-6
        }"#,
    )
    .unwrap()
    .to_job()
    .unwrap();
    // The problem is the state at t = 0: programs at their value then (held before t0).
    assert_eq!(job.problem.control, Control::Pressure(0.0));
    assert_eq!(job.problem.magnet.unwrap().coupling, 0.1);
    let h = job.history.expect("a history");
    assert_eq!(h.end, 40.0);
    assert_eq!(h.outputs, [0.0, 2.0, 5.0, 10.0, 40.0]);
    assert_eq!(h.pressure.value(1.0), 0.4);
    assert_eq!(h.pressure.value(9.0), 1.0);
    let coupling = h.coupling.as_ref().unwrap();
    assert_eq!(coupling.value(0.0), 0.1);
    assert!((coupling.value(2.0) + 0.05).abs() < 1e-15);
    assert_eq!(coupling.value(9.0), -0.2);
    assert_eq!(
        h.method,
        Method::Paper {
            time_step: 0.1,
            radial_steps: 50
        }
    );
}

#[test]
fn a_history_defaults_to_the_adaptive_method_and_constant_loads() {
    let scene = parse_scene(
        r#"{"pressure": 0.8, "magnet": {"model": "zhao2019", "coupling": 0.2},
            "time": {"end": 10}}"#,
    )
    .unwrap();
    let job = scene.to_job().unwrap();
    assert_eq!(job.problem.control, Control::Pressure(0.8));
    let h = job.history.unwrap();
    assert_eq!(h.method, Method::Adaptive);
    assert!(h.outputs.is_empty());
    assert_eq!(h.pressure, Program::constant(0.8));
    // A constant coupling is the magnet's own.
    assert_eq!(h.coupling, None);
    assert_eq!(job.problem.magnet.unwrap().coupling, 0.2);
    // `to_problem` is the t = 0 problem of the job; a scene without `time` has no history.
    assert_eq!(scene.to_problem().unwrap(), job.problem);
    let job = parse_scene(r#"{"pressure": 0.8}"#)
        .unwrap()
        .to_job()
        .unwrap();
    assert!(job.history.is_none());
}

#[test]
fn a_program_without_time() {
    assert_error(
        r#"{"pressure": [[0, 0], [2, 0.8]]}"#,
        "pressure",
        "a loading program `[[t, value], ...]` needs `time`",
    );
    assert_error(
        r#"{"pressure": 0.6, "magnet": {"model": "qu2024", "coupling": [[0, 0.1]]}}"#,
        "magnet.coupling",
        "a loading program `[[t, value], ...]` needs `time`",
    );
}

#[test]
fn program_times_not_increasing() {
    assert_error(
        r#"{"pressure": [[0, 0], [2, 0.8], [1, 1]], "time": {"end": 10}}"#,
        "pressure[2]",
        "the times of a loading program must increase: t = 1 does not follow t = 2",
    );
    assert_error(
        r#"{"pressure": [[0, 0], [0, 0.8]], "time": {"end": 10}}"#,
        "pressure[1]",
        "t = 0 does not follow t = 0",
    );
    assert_error(
        r#"{"pressure": 0.5, "magnet": {"model": "yan2023", "coupling": [[1, 0], [0.5, 0.1]]},
            "time": {"end": 10}}"#,
        "magnet.coupling[1]",
        "t = 0.5 does not follow t = 1",
    );
}

#[test]
fn malformed_program() {
    assert_error(
        r#"{"pressure": [], "time": {"end": 10}}"#,
        "pressure",
        "a loading program needs at least one point",
    );
    assert_error(
        r#"{"pressure": [[0, 0], [1, 0.5, 2]], "time": {"end": 10}}"#,
        "pressure[1]",
        "invalid length 3, expected a point [t, value]",
    );
    assert_error(
        r#"{"pressure": [[0, 0], 0.5], "time": {"end": 10}}"#,
        "pressure[1]",
        "invalid type: floating point `0.5`, expected a point [t, value]",
    );
    assert_error(
        r#"{"pressure": [[0, "0.5"]], "time": {"end": 10}}"#,
        "pressure[0][1]",
        "invalid type: string \"0.5\", expected f64",
    );
    assert_error(
        r#"{"pressure": [[0, 0], [1e400, 1]], "time": {"end": 10}}"#,
        "pressure[1][0]",
        "number out of range",
    );
    assert_error(
        r#"{"pressure": {"t": 0}}"#,
        "pressure",
        "expected f64 or a loading program [[t, value], ...]",
    );
}

#[test]
fn negative_pressure_in_a_history() {
    assert_error(
        r#"{"pressure": -0.5, "time": {"end": 10}}"#,
        "pressure",
        "a creep history needs P >= 0 at all times",
    );
    assert_error(
        r#"{"pressure": [[0, 0], [1, 0.5], [2, -0.1]], "time": {"end": 10}}"#,
        "pressure[2][1]",
        "a creep history needs P >= 0 at all times",
    );
}

#[test]
fn paper_method_without_its_steps() {
    // `qu2024` is the documented alias of `paper`.
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "method": "qu2024", "radial_steps": 50}}"#,
        "time",
        "missing field `time_step`, needed by the `paper` method",
    );
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "method": "paper", "time_step": 0.1}}"#,
        "time",
        "missing field `radial_steps`, needed by the `paper` method",
    );
}

#[test]
fn paper_steps_out_of_range() {
    assert_error(
        r#"{"pressure": 0.6,
            "time": {"end": 10, "method": "qu2024", "time_step": 0, "radial_steps": 50}}"#,
        "time.time_step",
        "time step must be positive, got 0",
    );
    assert_error(
        r#"{"pressure": 0.6,
            "time": {"end": 10, "method": "qu2024", "time_step": 1e-6, "radial_steps": 50}}"#,
        "time.time_step",
        "gives more than 1e6 steps",
    );
    assert_error(
        r#"{"pressure": 0.6,
            "time": {"end": 10, "method": "qu2024", "time_step": 0.1, "radial_steps": 1}}"#,
        "time.radial_steps",
        "radial steps must be between 2 and 100000, got 1",
    );
    assert_error(
        r#"{"pressure": 0.6,
            "time": {"end": 10, "method": "qu2024", "time_step": 0.1, "radial_steps": 2.5}}"#,
        "time.radial_steps",
        "invalid type: floating point `2.5`, expected usize",
    );
}

#[test]
fn paper_steps_with_the_adaptive_method() {
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "time_step": 0.1}}"#,
        "time.time_step",
        "`time_step` is a setting of the `paper` method",
    );
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "method": "adaptive", "radial_steps": 50}}"#,
        "time.radial_steps",
        "`radial_steps` is a setting of the `paper` method",
    );
}

#[test]
fn unknown_method() {
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "method": "euler"}}"#,
        "time.method",
        "unknown method `euler`; expected one of `adaptive`, `paper`, `qu2024`",
    );
    // `method` has a default, so null is a type error (docs/scene.md).
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 10, "method": null}}"#,
        "time.method",
        "invalid type: null, expected a string",
    );
}

#[test]
fn pole_stretch_with_time() {
    assert_error(
        r#"{"pole_stretch": 1.5, "time": {"end": 10}}"#,
        "pole_stretch",
        "a time history is load-controlled: give `pressure`, not `pole_stretch`",
    );
}

#[test]
fn time_outputs_outside_the_history() {
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 40, "outputs": [0, 50]}}"#,
        "time.outputs[1]",
        "output time must be in [0, 40] (the end time), got 50",
    );
    assert_error(
        r#"{"pressure": 0.6, "time": {"end": 0, "outputs": []}}"#,
        "time.end",
        "end time must be positive, got 0",
    );
}

#[test]
fn syntax_error_and_trailing_text() {
    assert_error(r#"{"pressure": 0.6,}"#, "", "trailing comma");
    assert_error(r#"{"pressure": 0.6} {}"#, "", "trailing characters");
}

#[test]
fn a_file_error_names_the_file_then_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("scene.json");
    std::fs::write(
        &file,
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -1}]}}"#,
    )
    .unwrap();
    let e = hmem_io::load_scene(&file)
        .unwrap()
        .to_problem()
        .unwrap_err()
        .in_file(&file);
    assert_eq!(
        e.to_string(),
        format!(
            "{}: at `material.maxwell[0].relaxation_time`: relaxation time must be positive, got -1",
            file.display()
        )
    );
    std::fs::write(&file, r#"{"pressure": 0.6, "titel": "x"}"#).unwrap();
    let e = hmem_io::load_scene(&file).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&format!("{}: at `titel`: unknown field", file.display())),
        "{e}"
    );
    let e = hmem_io::load_scene(dir.path().join("missing.json")).unwrap_err();
    assert!(
        matches!(e, IoError::Read { .. }) && e.is_input_error(),
        "{e}"
    );
}

#[test]
fn a_qu2024_coupling_that_makes_the_energy_non_convex_is_refused() {
    // Hyperelastic: modulus 1, so κ ≥ −1.
    assert_error(
        r#"{"pressure": 0.5, "magnet": {"model": "qu2024", "coupling": -1.2}}"#,
        "magnet.coupling",
        "must be at least -1",
    );
    assert!(
        parse_scene(r#"{"pressure": 0.5, "magnet": {"model": "qu2024", "coupling": -0.9}}"#)
            .and_then(|s| s.to_problem())
            .is_ok()
    );
    // A history relaxes to the spring (Ga/G = 0.5): κ ≥ −0.5 at all times.
    let creep = r#"{"pressure": 0.5, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1}]},
                    "magnet": {"model": "qu2024", "coupling": COUPLING}, "time": {"end": 10}}"#;
    assert_error(
        &creep.replace("COUPLING", "-0.6"),
        "magnet.coupling",
        "must be at least -0.5",
    );
    assert_error(
        &creep.replace("COUPLING", "[[0, 0], [5, -0.4], [6, -0.7]]"),
        "magnet.coupling[2][1]",
        "κ = -0.7 must be",
    );
    assert!(
        parse_scene(&creep.replace("COUPLING", "-0.45"))
            .and_then(|s| s.to_job())
            .is_ok()
    );
    // Given in tesla, the field is at fault: Br Ba/(μ0 G) = 0.143 (−0.3)/(μ0 · 20 kPa) = −1.7.
    assert_error(
        r#"{"pressure": 0.5, "material": {"shear_modulus": 2e4},
            "magnet": {"model": "qu2024", "remanence": 0.143, "applied_field": -0.3}}"#,
        "magnet.applied_field",
        "not convex in λ1",
    );
    // The other models have no such floor.
    assert!(
        parse_scene(r#"{"pressure": 0.5, "magnet": {"model": "zhao2019", "coupling": -1.2}}"#)
            .and_then(|s| s.to_problem())
            .is_ok()
    );
}

#[test]
fn json_that_is_not_an_object_is_named() {
    for (text, kind) in [
        ("[1, 2]", "an array"),
        ("  [{\"pressure\": 0.6}]", "an array"),
        ("0.6", "a number"),
        ("\"scene\"", "a string"),
        ("true", "a boolean"),
        ("null", "null"),
    ] {
        assert_error(
            text,
            "",
            &format!("a scene is a JSON object (docs/scene.md), got {kind}"),
        );
    }
    // Broken JSON still gets the syntax error.
    assert_error("[1, ", "", "EOF while parsing");
}

/// serde would read a struct from an array of its fields (`"time": [5]` as end 5): the
/// scene's objects are objects, refused in array form at their path.
#[test]
fn objects_given_as_arrays_are_refused_at_their_path() {
    for (text, path) in [
        (r#"{"pressure": 0.6, "time": [10]}"#, "time"),
        (r#"{"pressure": 0.6, "material": [[]]}"#, "material"),
        (r#"{"pressure": 0.6, "magnet": ["qu2024", 0.5]}"#, "magnet"),
        (
            r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": 1}, [0.5, 1]]}}"#,
            "material.maxwell[1]",
        ),
    ] {
        assert_error(
            text,
            path,
            "expected an object (docs/scene.md), got an array",
        );
    }
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let scene = parse_scene("\u{feff}{\"pressure\": 0.6}").unwrap();
    assert_eq!(scene.pressure, Some(hmem_io::Loading::Constant(0.6)));
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bom.json");
    std::fs::write(&file, b"\xef\xbb\xbf{\"pole_stretch\": 1.2}\n").unwrap();
    let p = hmem_io::load_scene(&file).unwrap().to_problem().unwrap();
    assert_eq!(p.control, Control::PoleStretch(1.2));
}

#[test]
fn numbers_in_messages_are_short() {
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 1e308, "relaxation_time": 1}]}}"#,
        "material.maxwell[0].fraction",
        "fraction must be in [0, 1], got 1e308",
    );
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": 0.5, "relaxation_time": -1.5e-300}]}}"#,
        "material.maxwell[0].relaxation_time",
        "relaxation time must be positive, got -1.5e-300",
    );
    assert_error(
        r#"{"pressure": 0.6, "material": {"maxwell": [
            {"fraction": 0.7, "relaxation_time": 1}, {"fraction": 0.4, "relaxation_time": 2}]}}"#,
        "material.maxwell",
        // 0.7 + 0.4 is 1.0999999999999999 in binary.
        "fractions sum to 1.1, more than 1",
    );
    assert_error(
        r#"{"pressure": 0.6, "material": {"shear_modulus": -123456789012345678}}"#,
        "material.shear_modulus",
        "shear modulus must be positive, got -1.23456789012e17",
    );
    assert_error(
        r#"{"pressure": 0.5, "magnet": {"model": "qu2024", "coupling": -1e200}}"#,
        "magnet.coupling",
        "κ = -1e200 must be at least -1",
    );
    let e = error(
        r#"{"pressure": 0.6, "material": {"maxwell": [{"fraction": -1e300, "relaxation_time": 1}]}}"#,
    );
    assert!(e.to_string().len() < 120, "{e}");
}

#[test]
fn os_errors_are_in_the_message_once_and_not_a_source() {
    let dir = tempfile::tempdir().unwrap();
    let e = hmem_io::load_scene(dir.path().join("missing.json")).unwrap_err();
    let shown = e.to_string();
    assert!(
        shown.contains("missing.json: cannot read the scene: "),
        "{shown}"
    );
    assert_eq!(shown.matches("os error").count(), 1, "{shown}");
    // A chain printer (anyhow's `{:#}`) would repeat a source.
    assert!(std::error::Error::source(&e).is_none());
}

#[test]
fn a_scene_from_a_reader_is_named_as_given() {
    let name = std::path::Path::new(hmem_io::STDIN_NAME);
    let scene = hmem_io::read_scene(&br#"{"pressure": 0.6}"#[..], name).unwrap();
    assert_eq!(scene.pressure, Some(hmem_io::Loading::Constant(0.6)));
    let e = hmem_io::read_scene(&br#"{"pressure": 0.6, "colour": 1}"#[..], name).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("<stdin>: at `colour`: unknown field"),
        "{e}"
    );
    let e = hmem_io::read_scene(&b"\xff{}"[..], name).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("<stdin>: cannot read the scene: "),
        "{e}"
    );
}

#[test]
fn work_without_bound_is_refused_before_it_starts() {
    // 2000 output times: each would keep a full state and write a file.
    let outputs: Vec<String> = (0..2000).map(|i| format!("{}", i as f64 * 0.005)).collect();
    assert_error(
        &format!(
            r#"{{"pressure": 0.6, "time": {{"end": 10, "outputs": [{}]}}}}"#,
            outputs.join(", ")
        ),
        "time.outputs",
        "at most 1000 output times, got 2000",
    );
    // The paper's method: each limit alone holds, their product does not.
    assert_error(
        r#"{"pressure": 0.6,
            "time": {"end": 1000, "method": "paper", "time_step": 0.001, "radial_steps": 100000}}"#,
        "time.time_step",
        "time steps × radial steps = 1.000e11 exceeds 1e7",
    );
}
