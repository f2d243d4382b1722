//! `cargo xtask bench`: the work–precision benchmark. FEniCSx's timings come from
//! `validation/fenicsx/bench.py` in the validation venv; hmem's and the paper's method's
//! from the release binary `hmem-bench`, which merges them and writes the tables and plots
//! to `target/bench/`.

use std::process::Command;

use anyhow::{Context, Result};

use crate::python;
use crate::validate::root;

pub fn run(quick: bool, no_fenicsx: bool, only: &[String]) -> Result<()> {
    let root = root();
    let out = root.join("target/bench");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let fenicsx_json = out.join("fenicsx.json");
    if !no_fenicsx {
        let fenicsx = root.join("validation/fenicsx");
        let py = python::ensure_venv(
            &root.join("target/fenicsx-venv"),
            &fenicsx.join("requirements.lock"),
        )
        .context("setting up FEniCSx")?;
        let mut cmd = Command::new(py);
        cmd.arg(fenicsx.join("bench.py"))
            .arg("--out")
            .arg(&fenicsx_json);
        if quick {
            cmd.arg("--quick");
        }
        // FEniCSx has no sweep case; the other names are shared.
        let shared: Vec<&String> = only.iter().filter(|c| *c != "sweep").collect();
        if !shared.is_empty() {
            cmd.arg("--only").args(shared);
        }
        let started = std::time::Instant::now();
        if only.is_empty() || only.iter().any(|c| c != "sweep") {
            python::run(&mut cmd, "timing the FEniCSx membrane model")?;
            eprintln!(
                "xtask: FEniCSx timings done in {:.0} s",
                started.elapsed().as_secs_f64()
            );
        }
    }
    // hmem is timed in a release build, in a process of its own after FEniCSx has finished,
    // so neither competes with the other for the cores.
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(&root)
        .args(["run", "--release", "--quiet", "-p", "hmem-bench", "--"])
        .arg("--out")
        .arg(&out);
    if !no_fenicsx && fenicsx_json.exists() {
        cmd.arg("--fenicsx").arg(&fenicsx_json);
    }
    if quick {
        cmd.arg("--quick");
    }
    if !only.is_empty() {
        cmd.arg("--only").arg(only.join(","));
    }
    python::run(&mut cmd, "running hmem-bench")?;
    Ok(())
}
