//! Property tests of the scene parser and validation: any text, and any JSON value built
//! from the scene's own keys, gives a scene or a typed scene error whose JSON path exists
//! in the input (or names a key missing from an object that does), never a panic, and no
//! message quotes NaN.

use hmem_io::{IoError, parse_scene};
use proptest::prelude::*;
use serde_json::{Map, Value};

/// Every key a scene knows, at any level, and a few it does not.
const KEYS: &[&str] = &[
    "title",
    "prestretch",
    "pressure",
    "pole_stretch",
    "material",
    "maxwell",
    "fraction",
    "relaxation_time",
    "shear_modulus",
    "magnet",
    "model",
    "coupling",
    "remanence",
    "applied_field",
    "fibre",
    "time",
    "end",
    "outputs",
    "method",
    "time_step",
    "radial_steps",
    "tolerance",
    "wrinkling",
    "solver",
    "output_points",
    "presure",
    "",
];

/// Words the string-valued keys accept, and others.
const WORDS: &[&str] = &[
    "qu2024",
    "zhao2019",
    "yan2023",
    "free",
    "normal",
    "adaptive",
    "paper",
    "flagged",
    "relaxed",
    "shooting",
    "collocation",
    "",
    "Qu2024",
    "\u{feff}",
];

fn number() -> BoxedStrategy<f64> {
    prop_oneof![
        any::<f64>().prop_filter("JSON numbers are finite", |x| x.is_finite()),
        -3.0..3.0f64,
        Just(0.0),
        Just(1.0),
        Just(1e-300),
        Just(1e308),
        Just(-1e308),
        (0u32..1_000_000).prop_map(f64::from),
    ]
    .boxed()
}

fn json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        number().prop_map(|x| serde_json::json!(x)),
        any::<i64>().prop_map(|x| serde_json::json!(x)),
        prop::sample::select(WORDS).prop_map(|w| Value::String(w.into())),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(KEYS), inner), 0..6).prop_map(|entries| {
                Value::Object(
                    entries
                        .into_iter()
                        .map(|(k, v)| (k.to_string(), v))
                        .collect::<Map<_, _>>(),
                )
            }),
        ]
    })
}

/// A scene object: one of the two loads and any of the other keys.
fn scene_value() -> impl Strategy<Value = Value> {
    (
        prop::sample::select(&["pressure", "pole_stretch"][..]),
        prop_oneof![number().prop_map(|x| serde_json::json!(x)), json()],
        prop::collection::vec((prop::sample::select(KEYS), json()), 0..6),
    )
        .prop_map(|(load, value, rest)| {
            let mut map = Map::new();
            map.insert(load.to_string(), value);
            for (k, v) in rest {
                map.insert(k.to_string(), v);
            }
            Value::Object(map)
        })
}

/// The value at a scene error's JSON path (`a.b[0].c`), if it is there.
fn at<'v>(value: &'v Value, path: &str) -> Option<&'v Value> {
    let mut v = value;
    for part in path.split('.') {
        let (key, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            v = v.get(key)?;
        }
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            v = v.get(index.trim_end_matches(']').parse::<usize>().ok()?)?;
        }
    }
    Some(v)
}

/// The parent of a JSON path (`a.b[0]` of `a.b[0].c`, `a.b` of `a.b[0]`).
fn parent(path: &str) -> &str {
    match path.rfind(['.', '[']) {
        Some(i) => &path[..i],
        None => "",
    }
}

/// The text parses and validates, or fails with a typed scene error.
fn check_text(text: &str, value: Option<&Value>) -> Result<(), TestCaseError> {
    let outcome = parse_scene(text).and_then(|scene| scene.to_job().map(|_| ()));
    match outcome {
        Ok(()) => {}
        Err(e @ IoError::Scene { .. }) => {
            let (path, message) = (e.json_path().unwrap_or(""), e.message().unwrap_or(""));
            prop_assert!(!message.is_empty(), "{e}");
            prop_assert!(!e.to_string().contains("NaN"), "{e}");
            if let (Some(v), false) = (value, path.is_empty()) {
                prop_assert!(
                    at(v, path).is_some() || at(v, parent(path)).is_some_and(Value::is_object),
                    "{path} is not in {v}: {e}"
                );
            }
        }
        Err(e) => prop_assert!(false, "not a scene error: {e}"),
    }
    Ok(())
}

// A fixed seed, so that CI runs the same texts every time; a failure found elsewhere goes
// into the regressions file beside this test (as the array-for-an-object case did).
proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: proptest::test_runner::RngSeed::Fixed(16),
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_text_gives_a_scene_or_a_typed_error(text in any::<String>()) {
        check_text(&text, None)?;
    }

    #[test]
    fn json_like_text_gives_a_scene_or_a_typed_error(
        text in r#"[{}\[\]",:0-9eE+\-. a-z_]{0,80}"#
    ) {
        check_text(&text, None)?;
    }

    #[test]
    fn any_json_value_gives_a_scene_or_an_error_at_its_path(value in json()) {
        check_text(&value.to_string(), Some(&value))?;
    }

    #[test]
    fn scene_objects_give_a_scene_or_an_error_at_its_path(value in scene_value()) {
        check_text(&value.to_string(), Some(&value))?;
    }
}
