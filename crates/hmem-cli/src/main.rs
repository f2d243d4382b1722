//! `hmem`: solve a scene file (docs/scene.md), run its creep history, trace its
//! equilibrium curve, or draw the paper's figures.
//!
//! Exit status: 0 on success (a history that ends in an instability included); 2 when the
//! input is at fault (the scene does not parse or validate, or asks for something with no
//! solution, such as a pressure above the limit pressure at t = 0 of a scene without `time`);
//! 1 for any other failure (docs/scene.md, "Exit status"). Nothing is written unless the
//! solve succeeded, and the files of a run are moved into the output directory only when
//! every one of them was written (hmem-io stages them in a temporary directory beside it).
//! `hmem sweep` (sweep.rs) also exits 3 when some points failed and 130 when interrupted;
//! its table is appended to as points finish, and resumed.

// The doc comments of the argument structs are the `--help` text, where `<id>` is a
// placeholder, not HTML, and `[0]` an index, not a link.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use hmem_io::{HistoryOutcome, IoError, Job, Outcome, STDIN_NAME, Scene};
use hmem_solver::{ErrorKind, Instability, Method, Report, SolverError, Wrinkling};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

mod figures;
mod sweep;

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
    /// Solve the scene's equilibrium; write DIR/result.json and DIR/fields.csv. A scene with
    /// `time` runs its creep history and also writes DIR/history.csv and the fields at the
    /// output times.
    Run {
        /// A scene file (docs/scene.md); `-` for standard input.
        scene: PathBuf,
        /// Output directory [default: out/<scene file stem>, or out/stdin for standard
        /// input]. Files of the same names are replaced, others left alone; on an error
        /// nothing in it changes.
        #[arg(long, value_name = "DIR", conflicts_with = "summary")]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object on stdout and write no files.
        #[arg(long)]
        summary: bool,
        /// Also write the deformed membrane for ParaView: DIR/membrane.vtu, or for a
        /// history DIR/membrane_t<time>.vtu per output time and DIR/membrane.pvd.
        #[arg(long, conflicts_with = "summary")]
        vtk: bool,
    },
    /// Trace the equilibrium curve P(λ0) through the limit point (the scene's pressure or
    /// pole stretch is ignored); write DIR/curve.csv and DIR/curve.json.
    Curve {
        /// A scene file (docs/scene.md); `-` for standard input.
        scene: PathBuf,
        /// Output directory [default: out/<scene file stem>, or out/stdin for standard
        /// input]. Files of the same names are replaced, others left alone; on an error
        /// nothing in it changes.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Number of points, the flat state included.
        #[arg(long, value_name = "N", default_value_t = 81)]
        points: usize,
        /// How far to trace, as a multiple of the limit point's pole stretch minus the
        /// pre-stretch (1.5 goes half as far again past the limit point).
        #[arg(long, value_name = "X", default_value_t = 1.5)]
        overshoot: f64,
        /// Also write the deformed membrane at every point for ParaView:
        /// DIR/membrane_<i>.vtu and DIR/membrane.pvd (the pole stretch as time).
        #[arg(long)]
        vtk: bool,
    },
    /// Solve a grid of variations of a base scene; write DIR/sweep.csv, one row per point
    /// (its index, the varied values, the summary columns, a status and an error message).
    /// Rows are written as points finish; an interrupted sweep resumes when the same
    /// command is run again. Exit status 0: every point solved; 3: some failed (see their
    /// rows); 130: interrupted; 2: a bad command line or scene; 1: another failure.
    Sweep {
        /// The base scene file (docs/scene.md).
        base: PathBuf,
        /// KEY=START:STOP:N (N values, both ends included) or KEY=V1,V2,...; KEY is a JSON
        /// path into the scene (pressure, magnet.coupling, material.maxwell[0].fraction).
        /// Repeat for a product grid; the last --vary varies fastest.
        #[arg(long, value_name = "KEY=VALUES", required = true)]
        vary: Vec<String>,
        /// Output directory [default: out/<base file stem>-sweep].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: the available cores].
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// The summary columns, comma-separated [default: all of the scene's]; the limit
        /// point and the error estimate are computed only when a column needs them.
        #[arg(long, value_name = "NAMES", value_delimiter = ',')]
        columns: Option<Vec<String>>,
        /// How progress is shown on stderr.
        #[arg(long, value_enum, default_value_t = sweep::ProgressMode::Auto)]
        progress: sweep::ProgressMode,
    },
    /// Compute and draw the result figures of Qu, Chen & Wang 2024 (and `models`, the three
    /// magnet models side by side); write DIR/<id>.png and DIR/<id>.svg.
    Figures {
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "out/figures")]
        out: PathBuf,
        /// Only these figures, comma-separated (e.g. fig08,fig19,models).
        #[arg(long, value_name = "IDS", value_delimiter = ',')]
        only: Option<Vec<String>>,
        /// Fewer output points and a looser tolerance (seconds instead of minutes).
        #[arg(long)]
        quick: bool,
        /// Directory of the paper's scenes [default: the scenes of fixtures/scenes/paper/
        /// built into hmem, so that it runs from any directory].
        #[arg(long, value_name = "DIR")]
        scenes: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(status) => ExitCode::from(status),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_status(&e))
        }
    }
}

/// Runs the command; the exit status of a command that did not fail (0, or for a sweep 3
/// or 130).
fn run(command: Command) -> anyhow::Result<u8> {
    match command {
        Command::Run {
            scene: file,
            out,
            summary,
            vtk,
        } => {
            let dir = out.unwrap_or_else(|| default_dir(&file));
            if !summary {
                check_out(&dir)?;
            }
            let (scene, job) = load(&file)?;
            let outcome = solve(&job, !summary).with_context(|| name(&file))?;
            if let Some(warning) = wrinkle_warning(&job, &outcome) {
                eprintln!("{warning}");
            }
            if let Some(warning) = tolerance_warning(&job, &outcome) {
                eprintln!("{warning}");
            }
            if let Some(warning) = precision_warning(&job, &outcome) {
                eprintln!("{warning}");
            }
            if summary {
                println!("{}", hmem_io::outcome_summary(&scene, &outcome));
                return Ok(0);
            }
            match &outcome {
                Outcome::Equilibrium(report) => {
                    hmem_io::write_result(&dir, &scene, report, vtk)?;
                    eprintln!(
                        "wrote {} and {}",
                        dir.join("result.json").display(),
                        dir.join("fields.csv").display()
                    );
                    eprintln!("{}", describe(report));
                }
                Outcome::History(h) => {
                    let written = hmem_io::write_history(&dir, &scene, h, vtk)?;
                    let names: Vec<String> = written
                        .iter()
                        .map(|f| f.file_name().unwrap_or_default().to_string_lossy().into())
                        .collect();
                    eprintln!("wrote {} in {}", names.join(", "), dir.display());
                    if let Some(report) = &h.initial {
                        eprintln!("t = 0: {}", describe(report));
                    }
                    eprintln!("{}", describe_history(h));
                }
            }
        }
        Command::Curve {
            scene: file,
            out,
            points,
            overshoot,
            vtk,
        } => {
            let dir = out.unwrap_or_else(|| default_dir(&file));
            check_out(&dir)?;
            let (scene, job) = load(&file)?;
            let curve =
                hmem_solver::curve(&job.problem, points, overshoot).with_context(|| name(&file))?;
            let states = if vtk {
                Some(curve_states(&job, &curve).with_context(|| name(&file))?)
            } else {
                None
            };
            hmem_io::write_curve(&dir, &scene, &curve, states.as_deref())?;
            eprintln!(
                "wrote {} and {} ({} points); limit pressure {:.6} at pole stretch {:.6}",
                dir.join("curve.csv").display(),
                dir.join("curve.json").display(),
                curve.points.len(),
                curve.limit.pressure,
                curve.limit.pole_stretch
            );
        }
        Command::Figures {
            out,
            only,
            quick,
            scenes,
        } => {
            let scenes = scenes.map_or(hmem_figures::Scenes::BuiltIn, hmem_figures::Scenes::Dir);
            figures::run(&scenes, &out, only.as_deref(), quick)?
        }
        Command::Sweep {
            base,
            vary,
            out,
            threads,
            columns,
            progress,
        } => {
            let out = out.unwrap_or_else(|| {
                let stem = base.file_stem().unwrap_or_else(|| "scene".as_ref());
                Path::new("out").join(format!("{}-sweep", stem.to_string_lossy()))
            });
            let options = sweep::Options {
                base,
                vary,
                out,
                threads,
                columns,
                progress,
            };
            return Ok(sweep::run(&options)?.exit_status());
        }
    }
    Ok(0)
}

/// The equilibrium with its fields at every point of the curve (displacement control at
/// the point's pole stretch; the flat state, where the pole stretch is the pre-stretch, is
/// the state under P = 0), for the VTK files.
fn curve_states(
    job: &Job,
    curve: &hmem_solver::Curve,
) -> Result<Vec<hmem_solver::Equilibrium>, SolverError> {
    curve
        .points
        .iter()
        .map(|p| {
            let problem = hmem_solver::Problem {
                control: if p.pressure == 0.0 {
                    hmem_solver::Control::Pressure(0.0)
                } else {
                    hmem_solver::Control::PoleStretch(p.pole_stretch)
                },
                ..job.problem.clone()
            };
            hmem_solver::equilibrium(&problem, None)
        })
        .collect()
}

/// Reads and validates the scene (`-`: from standard input): everything that can be wrong
/// with it is found here, before any directory is created.
fn load(file: &Path) -> Result<(Scene, Job), IoError> {
    let scene = if is_stdin(file) {
        hmem_io::read_scene(std::io::stdin().lock(), Path::new(STDIN_NAME))?
    } else {
        hmem_io::load_scene(file)?
    };
    let job = scene
        .to_job()
        .map_err(|e| e.in_file(Path::new(&name(file))))?;
    Ok((scene, job))
}

/// `-` names standard input.
fn is_stdin(file: &Path) -> bool {
    file.as_os_str() == "-"
}

/// The scene's name in messages: its path, or `<stdin>`.
fn name(file: &Path) -> String {
    if is_stdin(file) {
        STDIN_NAME.to_string()
    } else {
        file.display().to_string()
    }
}

/// An error in the command line (exit status 2), found before anything is solved.
#[derive(Debug)]
struct UsageError(String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// `--out` must name a directory, or nothing yet (it is created).
fn check_out(dir: &Path) -> Result<(), UsageError> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(UsageError(format!(
            "--out: {} is a file, not a directory (give the directory to write the results \
             into)",
            dir.display()
        ))),
        _ => Ok(()),
    }
}

/// Runs the job; a history shows a progress bar on stderr if `show` and stderr is a terminal.
fn solve(job: &Job, show: bool) -> Result<Outcome, SolverError> {
    let Some(spec) = &job.history else {
        return job.run(&mut |_| {});
    };
    let bar = if show && std::io::stderr().is_terminal() {
        progress_bar(spec.end)
    } else {
        ProgressBar::hidden()
    };
    let end = spec.end;
    let outcome = job.run(&mut |t| {
        bar.set_position((RESOLUTION * (t / end).clamp(0.0, 1.0)) as u64);
        bar.set_message(format!("t = {t:.4} of {end}"));
    });
    bar.finish_and_clear();
    outcome
}

/// Positions of the progress bar over [0, end].
const RESOLUTION: f64 = 1000.0;

fn progress_bar(end: f64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(RESOLUTION as u64), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {msg}")
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_message(format!("t = 0 of {end}"));
    bar
}

/// With wrinkles flagged, a zone of σ2 < 0 (at t = 0 or at any step of a history) is where
/// the paper's membrane theory carries a compression no membrane can: say so, and how to
/// solve it (docs/model.md §6).
/// With wrinkles relaxed, a history that has a zone after t = 0 carries a dashpot field with
/// a kink at the moving boundary, which its polynomial in R² resolves only to about 1e-6:
/// say so, since the error estimate does not see it (docs/model.md §6, "Creep").
fn wrinkle_warning(job: &Job, outcome: &Outcome) -> Option<String> {
    let (at_start, history) = match outcome {
        Outcome::Equilibrium(report) => (Some(report), None),
        Outcome::History(h) => (h.initial.as_ref(), Some(&h.history)),
    };
    if job.problem.wrinkling == Wrinkling::Relaxed {
        let zone_in_creep = history?
            .points
            .iter()
            .any(|p| p.time > 0.0 && !p.wrinkled.is_empty());
        return zone_in_creep.then(|| {
            "warning: a wrinkled zone is present during the creep: the dashpot stretches have \
             a kink at its moving boundary, which hmem's polynomial representation resolves \
             to about 1e-6 in the pole height and 1e-4 in the zone boundary, whatever the \
             tolerance (docs/model.md §6, Creep)"
                .to_string()
        });
    }
    let first = at_start
        .and_then(|r| r.wrinkled.first().map(|z| (0.0, *z)))
        .or_else(|| {
            history?
                .points
                .iter()
                .find_map(|p| p.wrinkled.first().map(|z| (p.time, *z)))
        })?;
    let (time, [a, b]) = first;
    Some(format!(
        "warning: the hoop stress is compressive (σ2 < 0) on R in [{a:.4}, {b:.4}] at t = \
         {}: a membrane cannot carry compression, so membrane theory does not hold there \
         (it wrinkles); \"wrinkling\": \"relaxed\" in the scene solves it by tension-field \
         theory (docs/model.md §6)",
        hmem_solver::Number(time)
    ))
}

/// An error estimate above the tolerance says that the tolerance was not reached (as
/// `within_tolerance: false` in the summary).
fn tolerance_warning(job: &Job, outcome: &Outcome) -> Option<String> {
    let report = match outcome {
        Outcome::Equilibrium(report) => report,
        Outcome::History(h) => h.initial.as_ref()?,
    };
    let tol = job.problem.tolerance;
    (report.error_estimate > tol).then(|| {
        format!(
            "warning: the error estimate {} exceeds the tolerance {}: the results are not \
             known to the tolerance asked (a looser tolerance, or a state less close to a flat \
             membrane or to the precision of double numbers, reaches it)",
            hmem_solver::Number(report.error_estimate),
            hmem_solver::Number(tol)
        )
    })
}

/// A history whose stiff steps were judged against the precision of their equilibria (above
/// the tolerance) did not reach the tolerance there (docs/model.md §5, "Stiff relaxation").
fn precision_warning(job: &Job, outcome: &Outcome) -> Option<String> {
    let Outcome::History(h) = outcome else {
        return None;
    };
    let steps = h.history.stats.precision_limited;
    (steps > 0).then(|| {
        format!(
            "warning: {steps} step(s) of the stiff creep method were held to the precision of \
             their equilibria, which is above the tolerance {}: the history is known to about \
             3e-11 in the dashpot stretches there (a looser tolerance reaches it)",
            hmem_solver::Number(job.problem.tolerance)
        )
    })
}

fn describe(report: &Report) -> String {
    let eq = &report.equilibrium;
    format!(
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
    )
}

fn describe_history(h: &HistoryOutcome) -> String {
    let hist = &h.history;
    let work = format!(
        "{} steps ({} rejected), {} equilibria ({} collocated), {} radial nodes",
        hist.stats.steps,
        hist.stats.rejected,
        hist.stats.equilibria,
        hist.stats.collocated,
        hist.stats.radial_nodes
    );
    match (&hist.instability, hist.final_point()) {
        (Some(Instability { state: Some(_), .. }), _) if h.initial.is_none() => format!(
            "instability at t = 0: the pressure P(0) = {} is above the limit pressure {:.6} of \
             the unrelaxed membrane, so no equilibrium exists at t = 0 (the fold state is \
             written); {work}",
            h.spec.pressure.value(0.0),
            h.initial_limit.pressure
        ),
        (Some(Instability { state: None, .. }), _) => format!(
            "instability at t = 0: no equilibrium under P = {} (limit pressure {:.6}); {work}",
            h.spec.pressure.value(0.0),
            h.initial_limit.pressure
        ),
        (
            Some(Instability {
                time,
                state: Some(state),
            }),
            _,
        ) => format!(
            "instability at t = {:.6}: equilibrium lost ({}: pole stretch {:.6}, pole height \
             {:.6}); {work}",
            time,
            match h.spec.method {
                Method::Adaptive => "fold state",
                Method::Paper { .. } => "last state, one time step before",
            },
            state.pole_stretch,
            state.pole_height
        ),
        (None, Some(p)) => format!(
            "completed to t = {}: pole stretch {:.6}, pole height {:.6}, volume {:.6}; {work}",
            p.time, p.pole_stretch, p.pole_height, p.volume
        ),
        (None, None) => format!("completed; {work}"),
    }
}

/// `out/<scene file stem>`; `out/stdin` for a scene on standard input.
fn default_dir(scene: &Path) -> PathBuf {
    if is_stdin(scene) {
        return Path::new("out").join("stdin");
    }
    let stem = scene.file_stem().unwrap_or_else(|| "scene".as_ref());
    Path::new("out").join(stem)
}

/// 2 when the input is at fault (the scene or the command line), 1 otherwise
/// (docs/scene.md, "Exit status").
fn exit_status(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<UsageError>().is_some() {
        return 2;
    }
    if let Some(io) = e.downcast_ref::<IoError>() {
        return if io.is_input_error() { 2 } else { 1 };
    }
    if let Some(s) = e.downcast_ref::<SolverError>() {
        return if caused_by_input(s) { 2 } else { 1 };
    }
    if let Some(f) = e.downcast_ref::<hmem_figures::FigureError>() {
        // A solver error decides by its kind, as for `run` and `curve`.
        if let hmem_figures::FigureError::Solver { error, .. } = f {
            return if caused_by_input(error) { 2 } else { 1 };
        }
        return if f.is_input_error() { 2 } else { 1 };
    }
    1
}

/// Solver errors that say the scene is at fault or has no solution, as opposed to a root
/// finder that did not converge, worth reporting as a bug.
fn caused_by_input(e: &SolverError) -> bool {
    e.kind() != ErrorKind::NotConverged
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(e: impl std::error::Error + Send + Sync + 'static) -> u8 {
        exit_status(&anyhow::Error::new(e).context("scene.json"))
    }

    #[test]
    fn exit_statuses_follow_the_documented_classes() {
        let no_convergence = SolverError::NoConvergence {
            what: "the pole stretch",
            evaluations: 100,
        };
        assert_eq!(no_convergence.kind(), ErrorKind::NotConverged);
        assert_eq!(
            status(no_convergence),
            1,
            "a root finder that does not converge"
        );
        let above = SolverError::AboveLimitPressure {
            pressure: 5.0,
            limit_pressure: 1.879,
        };
        assert_eq!(status(above), 2, "no solution: the input is at fault");
        let stalled = SolverError::HistoryStalled {
            time: 0.4,
            reason: "left the tensile domain".into(),
        };
        assert_eq!(status(stalled), 2);
        let compressed = SolverError::CompressedPole {
            pole_stretch: 1.1,
            stress: -0.1,
        };
        assert_eq!(status(compressed), 2);
        let write = IoError::Write {
            file: "out/x/result.json".into(),
            error: std::io::Error::other("disk full"),
        };
        assert_eq!(status(write), 1, "a file that cannot be written");
        let read = IoError::Read {
            file: "x.json".into(),
            error: std::io::Error::from(std::io::ErrorKind::NotFound),
        };
        assert_eq!(status(read), 2, "the scene file cannot be read");
        assert_eq!(status(UsageError("bad --out".into())), 2);
        let figure = |error| hmem_figures::FigureError::Solver {
            figure: "fig08".into(),
            scene: "fig08.json".into(),
            curve: "P = 1".into(),
            error,
        };
        let no_convergence = SolverError::NoConvergence {
            what: "the pole stretch",
            evaluations: 100,
        };
        assert_eq!(status(figure(no_convergence)), 1);
        let no_limit = SolverError::NoLimitPoint {
            max_pole_stretch: 5.0,
        };
        assert_eq!(status(figure(no_limit)), 2);
        assert_eq!(exit_status(&anyhow::anyhow!("something else")), 1);
    }
}
