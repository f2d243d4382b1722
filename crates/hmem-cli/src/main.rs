//! `hmem`: solve a scene file (docs/scene.md) or trace its equilibrium curve.
//!
//! Exit status: 0 on success; 2 when the input is at fault (the scene does not parse or
//! validate, or asks for something with no solution, such as a pressure above the limit
//! pressure); 1 for any other failure. Nothing is written unless the solve succeeded.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use hmem_io::{IoError, Scene};
use hmem_solver::{Problem, SolverError};

#[derive(Parser)]
#[command(
    name = "hmem",
    version,
    about = "Hard-magnetic elastomer membrane simulator"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve the scene's equilibrium; write DIR/result.json and DIR/fields.csv.
    Run {
        scene: PathBuf,
        /// Output directory [default: out/<scene file stem>].
        #[arg(long, value_name = "DIR", conflicts_with = "summary")]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object on stdout and write no files.
        #[arg(long)]
        summary: bool,
    },
    /// Trace the equilibrium curve P(λ0) through the limit point (the scene's pressure or
    /// pole stretch is ignored); write DIR/curve.csv and DIR/curve.json.
    Curve {
        scene: PathBuf,
        /// Output directory [default: out/<scene file stem>].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Number of points, the flat state included.
        #[arg(long, value_name = "N", default_value_t = 81,
              value_parser = clap::value_parser!(u32).range(2..=100_000))]
        points: u32,
        /// How far to trace, as a multiple of the limit point's pole stretch minus the
        /// pre-stretch (1.5 goes half as far again past the limit point).
        #[arg(long, value_name = "X", default_value_t = 1.5, value_parser = positive)]
        overshoot: f64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_status(&e))
        }
    }
}

fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Run {
            scene: file,
            out,
            summary,
        } => {
            let (scene, problem) = load(&file)?;
            let report =
                hmem_solver::solve(&problem).with_context(|| file.display().to_string())?;
            if summary {
                println!("{}", hmem_io::summary(&scene, &report));
                return Ok(());
            }
            let dir = out.unwrap_or_else(|| default_dir(&file));
            hmem_io::write_result(&dir, &scene, &report)?;
            let eq = &report.equilibrium;
            eprintln!(
                "wrote {} and {}",
                dir.join("result.json").display(),
                dir.join("fields.csv").display()
            );
            eprintln!(
                "P = {:.6}, pole stretch {:.6}, pole height {:.6}, volume {:.6}; \
                 limit pressure {:.6} at pole stretch {:.6}; {} wrinkled interval(s); \
                 error estimate {:.1e}",
                eq.pressure,
                eq.pole_stretch,
                eq.pole_height,
                eq.volume,
                report.limit.pressure,
                report.limit.pole_stretch,
                report.wrinkled.len(),
                report.error_estimate
            );
        }
        Command::Curve {
            scene: file,
            out,
            points,
            overshoot,
        } => {
            let (scene, problem) = load(&file)?;
            let curve = hmem_solver::curve(&problem, points as usize, overshoot)
                .with_context(|| file.display().to_string())?;
            let dir = out.unwrap_or_else(|| default_dir(&file));
            hmem_io::write_curve(&dir, &scene, &curve)?;
            eprintln!(
                "wrote {} and {} ({} points); limit pressure {:.6} at pole stretch {:.6}",
                dir.join("curve.csv").display(),
                dir.join("curve.json").display(),
                curve.points.len(),
                curve.limit.pressure,
                curve.limit.pole_stretch
            );
        }
    }
    Ok(())
}

/// Reads and validates the scene: everything that can be wrong with it is found here,
/// before any directory is created.
fn load(file: &Path) -> Result<(Scene, Problem), IoError> {
    let scene = hmem_io::load_scene(file)?;
    let problem = scene.to_problem().map_err(|e| e.in_file(file))?;
    Ok((scene, problem))
}

/// `out/<scene file stem>`.
fn default_dir(scene: &Path) -> PathBuf {
    let stem = scene.file_stem().unwrap_or_else(|| "scene".as_ref());
    Path::new("out").join(stem)
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("expected a positive number, got `{s}`")),
    }
}

/// 2 when the input is at fault, 1 otherwise.
fn exit_status(e: &anyhow::Error) -> u8 {
    if let Some(io) = e.downcast_ref::<IoError>() {
        return if io.is_input_error() { 2 } else { 1 };
    }
    if let Some(s) = e.downcast_ref::<SolverError>() {
        return if caused_by_input(s) { 2 } else { 1 };
    }
    1
}

/// Solver errors that say the scene has no solution (or could not have been accepted),
/// as opposed to a root finder that did not converge, worth reporting as a bug. A failed
/// shot counts as the input's: the state left the tensile domain where membrane theory holds.
fn caused_by_input(e: &SolverError) -> bool {
    matches!(
        e,
        SolverError::AboveLimitPressure { .. }
            | SolverError::Tolerance(_)
            | SolverError::Prestretch(_)
            | SolverError::PoleStretch { .. }
            | SolverError::NotFinite(_)
            | SolverError::NoPressure { .. }
            | SolverError::NoLimitPoint { .. }
            | SolverError::Shot { .. }
            | SolverError::CompressedPole { .. }
            | SolverError::Program(_)
    )
}
