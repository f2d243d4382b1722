//! `cargo xtask validate`: the FEniCSx models on the validation scenes, hmem on the same
//! scenes, and the tables that compare them.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result};
use hmem_validation::{Row, compare, table, thin_solid, thin_solid_table};

use crate::python;

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Returns whether every check passed.
pub fn run(update: bool, only: &[String], no_solid: bool) -> Result<bool> {
    let root = root();
    let scenes = root.join("fixtures/scenes/validation");
    let committed = root.join("fixtures/fenicsx");
    let fenicsx = root.join("validation/fenicsx");
    let python = python::ensure_venv(
        &root.join("target/fenicsx-venv"),
        &fenicsx.join("requirements.lock"),
    )
    .context("setting up FEniCSx")?;
    let out = if update {
        committed.clone()
    } else {
        root.join("target/fenicsx-out")
    };
    std::fs::create_dir_all(&out)?;
    let mut cmd = Command::new(&python);
    cmd.arg(fenicsx.join("run.py"))
        .arg("--scenes")
        .arg(&scenes)
        .arg("--cases")
        .arg(fenicsx.join("cases.json"))
        .arg("--out")
        .arg(&out);
    if !only.is_empty() {
        cmd.arg("--only").args(only);
    }
    if no_solid {
        cmd.arg("--no-solid");
    }
    let started = std::time::Instant::now();
    python::run(&mut cmd, "running the FEniCSx models")?;
    eprintln!(
        "xtask: FEniCSx finished in {:.0} s; running hmem on the same scenes",
        started.elapsed().as_secs_f64()
    );

    let rows = compare(&scenes, &out, only, 2)?;
    println!("hmem against FEniCSx (this run):\n{}", table(&rows));
    let mut ok = report("hmem vs FEniCSx", &rows);

    if !update {
        // The fresh FEniCSx numbers against the committed fixtures: the models and the lock
        // file reproduce what review accepted.
        let fresh = fixture_values(&out)?;
        let kept = fixture_values(&committed)?;
        let mut moved = 0;
        for (key, v) in &fresh {
            match kept.iter().find(|(k, _)| k == key) {
                Some((_, w)) if (v - w).abs() <= 1e-9 * w.abs().max(1e-12) => {}
                Some((_, w)) => {
                    moved += 1;
                    println!("moved: {key}: fixture {w:.12e}, this run {v:.12e}");
                }
                None => println!("new (not in the fixtures): {key} = {v:.12e}"),
            }
        }
        println!(
            "FEniCSx this run against fixtures/fenicsx: {} values, {moved} moved beyond 1e-9 \
             (run `cargo xtask validate --update` to accept a deliberate change)",
            fresh.len()
        );
        ok &= moved == 0;
    }
    let solid_file = out.join("thin_solid.json");
    if !no_solid && solid_file.exists() {
        let cases = thin_solid(&solid_file)?;
        println!(
            "\nthin solid against membrane:\n{}",
            thin_solid_table(&cases)
        );
        let bad: Vec<_> = cases
            .iter()
            .filter(|c| c.expected_linear && !c.scales_linearly())
            .collect();
        if !bad.is_empty() {
            println!("thin solid: {} case(s) do not scale with H", bad.len());
        }
        ok &= bad.is_empty();
    }
    println!("\nvalidation {}", if ok { "passed" } else { "FAILED" });
    Ok(ok)
}

fn report(what: &str, rows: &[Row]) -> bool {
    let failed = rows.iter().filter(|r| !r.passed()).count();
    println!(
        "{what}: {} quantities, {} passed, {failed} failed",
        rows.len(),
        rows.len() - failed
    );
    failed == 0
}

/// `scene/quantity → value` for every fixture in a directory.
fn fixture_values(dir: &Path) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    for f in files {
        let text = std::fs::read_to_string(&f)?;
        let v: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("parsing {}", f.display()))?;
        let stem = f
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("?")
            .to_string();
        if let Some(q) = v["quantities"].as_object() {
            for (name, q) in q {
                if let Some(x) = q["value"].as_f64() {
                    out.push((format!("{stem}/{name}"), x));
                }
            }
        }
    }
    Ok(out)
}
