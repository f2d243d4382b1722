//! `hmem-bench`: the work–precision benchmark (driven by `cargo xtask bench`).
//!
//! Measures hmem with each discretisation at a ladder of tolerances and the paper's
//! procedure (`qu2024`) at a ladder of steps on five scenes, merges FEniCSx's and
//! `scipy.integrate.solve_bvp`'s timings if given, and writes `<out>/<case>.csv`,
//! `<out>/<case>.png|svg` and `<out>/summary.md`. It fails (after writing them) if
//! solve_bvp's finest run disagrees with hmem's reference ([`solve_bvp::check`]).

mod cases;
mod fenicsx;
mod plot;
mod report;
mod solve_bvp;
mod timing;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Parser;

use crate::cases::{CreepQuantity, Ladders};

#[derive(Parser)]
#[command(
    about = "Work-precision benchmark of hmem against the paper's method, FEniCSx and solve_bvp"
)]
struct Args {
    /// Output directory.
    #[arg(long, default_value = "target/bench")]
    out: PathBuf,
    /// FEniCSx timings written by validation/fenicsx/bench.py.
    #[arg(long)]
    fenicsx: Option<PathBuf>,
    /// solve_bvp timings written by validation/scipy/bvp.py.
    #[arg(long)]
    solve_bvp: Option<PathBuf>,
    /// Two settings per method, single runs, a 9 × 9 sweep (a smoke test).
    #[arg(long)]
    quick: bool,
    /// Only these cases (equilibrium_field, limit_pressure, creep_p09, creep_p10, sweep).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

const CASES: [&str; 5] = [
    "equilibrium_field",
    "limit_pressure",
    "creep_p09",
    "creep_p10",
    "sweep",
];

fn main() -> Result<()> {
    let args = Args::parse();
    if let Some(bad) = args.only.iter().find(|c| !CASES.contains(&c.as_str())) {
        anyhow::bail!("unknown case {bad:?}; the cases are {}", CASES.join(", "));
    }
    let load_before = load_average();
    let ladders = if args.quick {
        Ladders::quick()
    } else {
        Ladders::full()
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut log = |s: &str| eprintln!("{s}");
    let wanted = |c: &str| args.only.is_empty() || args.only.iter().any(|o| o == c);
    let mut cases = Vec::new();
    for name in CASES.into_iter().filter(|c| wanted(c)) {
        eprintln!("== {name}");
        cases.push(match name {
            "equilibrium_field" => cases::equilibrium_field(&ladders, &mut log)?,
            "limit_pressure" => cases::limit_pressure(&ladders, &mut log)?,
            "creep_p09" => cases::creep(
                name,
                0.9,
                CreepQuantity::FinalPoleHeight,
                &ladders,
                &mut log,
            )?,
            "creep_p10" => cases::creep(
                name,
                1.0,
                CreepQuantity::InstabilityTime,
                &ladders,
                &mut log,
            )?,
            _ => cases::sweep_volumes(&ladders, &mut log)?,
        });
    }
    let mut machine = format!(
        "Machine: {} logical cores, rayon threads {}; hmem-bench {} (release).",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        rayon::current_num_threads(),
        if args.quick { "--quick" } else { "full" }
    );
    // Other work on a shared machine slows every timing; the load says how much there was.
    if let (Some(before), Some(after)) = (load_before, load_average()) {
        machine.push_str(&format!(
            " Load average (1 min) {before:.2} before hmem's timings, {after:.2} after."
        ));
    }
    if let Some(path) = &args.fenicsx {
        let run = fenicsx::read(path)?;
        fenicsx::merge(&run, &mut cases)?;
        machine.push_str(&format!(
            " FEniCSx: import {:.2} s (not in any time below); form compilation per \
             discretisation listed separately.",
            run.import_seconds
        ));
    } else {
        machine.push_str(" FEniCSx: not run.");
    }
    let bvp = args.solve_bvp.as_deref().map(solve_bvp::read).transpose()?;
    if let Some(run) = &bvp {
        solve_bvp::merge(run, &mut cases)?;
        machine.push_str(&format!(
            " solve_bvp: SciPy {}, the whole solve timed (its initial guess included).",
            run.scipy
        ));
    } else {
        machine.push_str(" solve_bvp: not run.");
    }
    plot::register_font()?;
    for case in &cases {
        let stem = args.out.join(&case.name);
        std::fs::write(stem.with_extension("csv"), report::csv(case))?;
        plot::work_precision(case, &stem)?;
    }
    let summary = report::markdown(&cases, &machine);
    std::fs::write(args.out.join("summary.md"), &summary)?;
    std::fs::write(
        args.out.join("results.json"),
        serde_json::to_string_pretty(&cases)?,
    )?;
    println!("{summary}");
    eprintln!("wrote {}", args.out.display());
    solve_bvp::check(&cases)
}

/// The 1-minute load average (Linux `/proc/loadavg`), if the system has one.
fn load_average() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next()?.parse().ok()
}
