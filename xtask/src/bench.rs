//! `cargo xtask bench`: the work–precision benchmark. FEniCSx's timings come from
//! `validation/fenicsx/bench.py` and `scipy.integrate.solve_bvp`'s from
//! `validation/scipy/bvp.py`, both in the validation venv (built from its lock if missing);
//! hmem's and the paper's method's from the release binary `hmem-bench`, which merges them,
//! checks solve_bvp against hmem's reference and writes the tables and plots to
//! `target/bench/`.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result};

use crate::python;
use crate::validate::root;

/// The cases `bvp.py` has (solve_bvp is a peer on these only).
const SOLVE_BVP_CASES: [&str; 2] = ["equilibrium_field", "limit_pressure"];

/// Which peers run.
pub struct Peers {
    pub fenicsx: bool,
    pub solve_bvp: bool,
}

pub fn run(quick: bool, peers: Peers, only: &[String]) -> Result<()> {
    let root = root();
    let out = root.join("target/bench");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let fenicsx_json = out.join("fenicsx.json");
    let bvp_json = out.join("solve_bvp.json");
    // A stale file of an earlier run must not be merged into this one.
    for stale in [&fenicsx_json, &bvp_json] {
        if stale.exists() {
            std::fs::remove_file(stale).with_context(|| format!("removing {}", stale.display()))?;
        }
    }
    let python = if peers.fenicsx || peers.solve_bvp {
        Some(
            python::ensure_venv(
                &root.join("target/fenicsx-venv"),
                &root.join("validation/fenicsx/requirements.lock"),
            )
            .context("setting up the validation venv")?,
        )
    } else {
        None
    };
    if let Some(py) = python.as_deref().filter(|_| peers.fenicsx) {
        // FEniCSx has no sweep case; the other names are shared.
        let shared: Vec<&String> = only.iter().filter(|c| *c != "sweep").collect();
        if only.is_empty() || !shared.is_empty() {
            let script = root.join("validation/fenicsx/bench.py");
            peer(
                py,
                &script,
                &fenicsx_json,
                quick,
                &shared,
                "the FEniCSx membrane model",
            )?;
        }
    }
    if let Some(py) = python.as_deref().filter(|_| peers.solve_bvp) {
        let shared: Vec<&String> = only
            .iter()
            .filter(|c| SOLVE_BVP_CASES.contains(&c.as_str()))
            .collect();
        if only.is_empty() || !shared.is_empty() {
            let script = root.join("validation/scipy/bvp.py");
            peer(py, &script, &bvp_json, quick, &shared, "scipy's solve_bvp")?;
        }
    }
    // hmem is timed in a release build, in a process of its own after the peers have
    // finished, so that none competes with another for the cores.
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(&root)
        .args(["run", "--release", "--quiet", "-p", "hmem-bench", "--"])
        .arg("--out")
        .arg(&out);
    if fenicsx_json.exists() {
        cmd.arg("--fenicsx").arg(&fenicsx_json);
    }
    if bvp_json.exists() {
        cmd.arg("--solve-bvp").arg(&bvp_json);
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

/// Runs one peer's timing script (`--out`, `--quick`, `--only` as both scripts take them).
fn peer(
    python: &Path,
    script: &Path,
    out: &Path,
    quick: bool,
    only: &[&String],
    what: &str,
) -> Result<()> {
    let mut cmd = Command::new(python);
    cmd.arg(script).arg("--out").arg(out);
    if quick {
        cmd.arg("--quick");
    }
    if !only.is_empty() {
        cmd.arg("--only").args(only);
    }
    let started = std::time::Instant::now();
    python::run(&mut cmd, &format!("timing {what}"))?;
    eprintln!(
        "xtask: {what} timed in {:.0} s",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
