//! The summary of every reference scene in `fixtures/scenes/`, as insta snapshots.
//!
//! Floats are rounded to 6 significant digits so that solver changes at the tolerance level
//! do not churn the snapshots; `stats`, `history_stats` and `error_estimate` are left out
//! (they change with any change of the step-size control), the error estimate is checked
//! below instead. The creep scenes (`time`) are snapshot-tested by their history summary.

use std::path::PathBuf;

use hmem_io::Outcome;
use serde_json::Value;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenes")
}

/// Rounds every number to 6 significant digits (integers stay as they are).
fn rounded(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            let r: f64 = format!("{x:.5e}").parse().unwrap_or(x);
            serde_json::json!(r)
        }
        Value::Array(a) => Value::Array(a.into_iter().map(rounded).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, rounded(v))).collect()),
        other => other,
    }
}

fn check(stem: &str) {
    let file = scenes_dir().join(format!("{stem}.json"));
    let scene = hmem_io::load_scene(&file).unwrap_or_else(|e| panic!("{e}"));
    let job = scene.to_job().unwrap_or_else(|e| panic!("{e}"));
    let outcome = job
        .run(&mut |_| {})
        .unwrap_or_else(|e| panic!("{stem}: {e}"));
    let report = match &outcome {
        Outcome::Equilibrium(report) => report,
        Outcome::History(h) => h.initial.as_ref().expect("an equilibrium at t = 0"),
    };
    assert!(
        report.error_estimate < 1e-5,
        "{stem}: error estimate {}",
        report.error_estimate
    );
    let mut summary = hmem_io::outcome_summary(&scene, &outcome);
    if let Value::Object(map) = &mut summary {
        map.remove("stats");
        map.remove("error_estimate");
        map.remove("history_stats");
    }
    insta::assert_json_snapshot!(stem, rounded(summary));
}

macro_rules! scene_snapshots {
    ($($stem:ident),* $(,)?) => {
        $( #[test] fn $stem() { check(stringify!($stem)); } )*

        /// A scene added to fixtures/scenes without a test here would go unchecked.
        #[test]
        fn every_reference_scene_has_a_snapshot() {
            let mut listed = vec![$(stringify!($stem)),*];
            listed.sort();
            let mut found: Vec<String> = std::fs::read_dir(scenes_dir())
                .unwrap()
                .filter_map(|e| {
                    let p = e.ok()?.path();
                    (p.extension()? == "json").then(|| p.file_stem()?.to_str().map(String::from))?
                })
                .collect();
            found.sort();
            assert_eq!(found, listed);
        }
    };
}

scene_snapshots!(
    hyper_p06,
    negative_p06,
    prestretch_k11_p06,
    viscous_t0_p06,
    qu2024_p06,
    zhao2019_p06,
    yan2023_p06,
    pole_stretch_1p5,
    physical_units,
    wrinkled_qu2024_p02,
    creep_p08,
    creep_p10,
);

/// At t = 0 the Maxwell branch carries its share of the modulus: the response is the
/// hyperelastic one of modulus 1 (docs/model.md §5), so the two scenes agree exactly.
#[test]
fn viscous_scene_at_t0_is_the_hyperelastic_one() {
    let solve = |stem: &str| {
        let scene = hmem_io::load_scene(scenes_dir().join(format!("{stem}.json"))).unwrap();
        hmem_solver::solve(&scene.to_problem().unwrap()).unwrap()
    };
    let (v, h) = (solve("viscous_t0_p06"), solve("hyper_p06"));
    let rel =
        (v.equilibrium.pole_height - h.equilibrium.pole_height).abs() / h.equilibrium.pole_height;
    assert!(rel < 1e-9, "{rel}");
}
