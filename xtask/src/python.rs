//! Finding Python ≥ 3.12 and keeping the FEniCSx venv under `target/` in step with the lock.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// A Python interpreter of at least 3.12 (the FEniCSx wheel is cp312 abi3), 3.12 itself
/// preferred: `$HMEM_PYTHON`, then `python3.12`/`python3.13`/`python3` on PATH, then pyenv's
/// versions (`pyenv root`, or `~/.pyenv`).
pub fn find_python() -> Result<PathBuf> {
    if let Some(p) = std::env::var_os("HMEM_PYTHON").map(PathBuf::from) {
        return match version(&p) {
            Some(v) if v >= (3, 12) => Ok(p),
            _ => bail!("HMEM_PYTHON={} is not a Python >= 3.12", p.display()),
        };
    }
    let mut candidates: Vec<PathBuf> = Vec::new();
    for name in ["python3.12", "python3.13", "python3"] {
        candidates.push(PathBuf::from(name));
    }
    let mut roots = Vec::new();
    if let Ok(out) = Command::new("pyenv").arg("root").output()
        && out.status.success()
    {
        roots.push(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()));
    }
    if let Some(home) = std::env::var_os("HOME") {
        roots.push(Path::new(&home).join(".pyenv"));
    }
    for root in roots {
        if let Ok(entries) = std::fs::read_dir(root.join("versions")) {
            let mut versions: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
            versions.sort();
            versions.reverse();
            candidates.extend(versions.into_iter().map(|v| v.join("bin/python")));
        }
    }
    // The lock file was made with 3.12: prefer it, else the first newer one.
    let found: Vec<(PathBuf, (u32, u32))> = candidates
        .iter()
        .filter_map(|c| version(c).map(|v| (c.clone(), v)))
        .filter(|(_, v)| *v >= (3, 12))
        .collect();
    if let Some((c, _)) = found.iter().find(|(_, v)| *v == (3, 12)).or(found.first()) {
        return Ok(c.clone());
    }
    bail!(
        "no Python >= 3.12 found (tried python3.12, python3.13, python3 and pyenv \
         versions); the FEniCSx wheel needs 3.12+. Install one or set HMEM_PYTHON."
    )
}

fn version(python: &Path) -> Option<(u32, u32)> {
    let out = Command::new(python)
        .args([
            "-c",
            "import sys; print(sys.version_info[0], sys.version_info[1])",
        ])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut it = text.split_whitespace().map(|s| s.parse::<u32>().ok());
    Some((it.next()??, it.next()??))
}

/// FNV-1a of the lock file: the venv is rebuilt whenever the lock changes.
fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The venv's interpreter, building `venv` from `lock` first if its stamp is missing or stale.
pub fn ensure_venv(venv: &Path, lock: &Path) -> Result<PathBuf> {
    let lock_bytes =
        std::fs::read(lock).with_context(|| format!("reading the lock file {}", lock.display()))?;
    let want = fingerprint(&lock_bytes);
    let stamp = venv.join(".hmem-lock-stamp");
    let python = venv.join("bin/python");
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(want.as_str()) && python.exists() {
        return Ok(python);
    }
    let base = find_python()?;
    eprintln!(
        "xtask: building the FEniCSx venv at {} from {} with {}",
        venv.display(),
        lock.display(),
        base.display()
    );
    if venv.exists() {
        std::fs::remove_dir_all(venv).with_context(|| format!("removing {}", venv.display()))?;
    }
    run(
        Command::new(&base).arg("-m").arg("venv").arg(venv),
        "creating the venv",
    )?;
    run(
        Command::new(&python)
            .args(["-m", "pip", "install", "--quiet", "--no-deps", "-r"])
            .arg(lock),
        "installing the locked FEniCSx packages",
    )?;
    // An import check now gives a clear message instead of a failure mid-run.
    run(
        Command::new(&python).args([
            "-c",
            "from mpi4py import MPI; import dolfinx, ufl, scipy.integrate",
        ]),
        "importing dolfinx and scipy in the new venv",
    )?;
    std::fs::write(&stamp, want)?;
    Ok(python)
}

pub fn run(cmd: &mut Command, what: &str) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("{what}: could not start {cmd:?}"))?;
    if !status.success() {
        bail!("{what} failed ({status}): {cmd:?}");
    }
    Ok(())
}
