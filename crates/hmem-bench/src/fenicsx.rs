//! The FEniCSx side of the benchmark: the JSON written by `validation/fenicsx/bench.py`
//! (schema in `validation/fenicsx/README.md`), merged into the cases by name.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Deserialize;

use crate::report::{Case, FENICSX};

#[derive(Debug, Deserialize)]
pub struct Run {
    pub import_seconds: f64,
    pub cases: BTreeMap<String, FenicsxCase>,
}

#[derive(Debug, Deserialize)]
pub struct FenicsxCase {
    pub quantity: String,
    pub points: Vec<FenicsxPoint>,
}

#[derive(Debug, Deserialize)]
pub struct FenicsxPoint {
    pub label: String,
    pub value: f64,
    pub solve_seconds: f64,
    pub compile_seconds: f64,
    pub repeats: usize,
}

pub fn read(path: &Path) -> Result<Run> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading the FEniCSx timings {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

/// Adds FEniCSx's points to the case of the same name, and its finest run (the last of its
/// ladder, which bench.py orders coarse to fine) as the cross-check of the reference.
pub fn merge(run: &Run, cases: &mut [Case]) -> Result<()> {
    for case in cases.iter_mut() {
        let Some(fc) = run.cases.get(&case.name) else {
            continue;
        };
        anyhow::ensure!(
            fc.quantity == case.quantity,
            "FEniCSx case {} reports {}, hmem reports {}",
            case.name,
            fc.quantity,
            case.quantity
        );
        for p in &fc.points {
            let point = case.push(
                FENICSX,
                p.label.clone(),
                p.value,
                p.solve_seconds,
                p.repeats,
            );
            point.setup_seconds = p.compile_seconds;
        }
        case.check_with_last(FENICSX);
    }
    Ok(())
}
