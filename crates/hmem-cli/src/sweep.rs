//! `hmem sweep`: one base scene, a product grid of values at JSON paths into it, one row of
//! `sweep.csv` per point (docs/scene.md, "Sweeps").
//!
//! Every point is built and validated as a scene before anything is solved. Points are
//! solved in parallel (rayon); a writer thread appends each finished row to `sweep.csv`
//! with one `write` per batch of rows and an fsync after it (group commit: a row that is in
//! the file is on disk), so an interruption (Ctrl-C, a kill, a full disk, a crash) leaves
//! complete rows and at most one torn last line, which a resume detects and drops. Running
//! the same command again keeps the rows of the points done and solves the rest. When every
//! point is done the file is rewritten in grid order (a temporary file renamed over it), so
//! an interrupted and resumed sweep ends with the same bytes as an uninterrupted one.
//!
//! Points that differ only in their pressure, asked for no more than their equilibria's
//! scalars, are solved in runs down their column of pressures, each continued from the one
//! before it ([`hmem_solver::scalars_along_pressure`]); a run is solved whole, so an
//! interruption between runs resumes with the same runs and the same values.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::io::{IsTerminal, Read, Seek, SeekFrom, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

use anyhow::Context;
use hmem_io::{IoError, Job, Scene};
use hmem_solver::{ErrorKind, Scalar, SolverError};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::Value;

use crate::UsageError;

/// The name of the sweep's table in its output directory.
pub const SWEEP_CSV: &str = "sweep.csv";

/// Exit status of a sweep that completed with at least one failed point.
pub const EXIT_POINTS_FAILED: u8 = 3;

/// Exit status of an interrupted sweep (128 + SIGINT, as a shell reports it).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Rows solved but not yet written that the workers may hold before they wait for the
/// writer: enough to cover an fsync of a slow disk at 40 µs a point, few enough that a
/// writer held up (by a full disk, or a stderr pipe nobody reads) stops the solving soon.
const ROWS_IN_FLIGHT: usize = 512;

/// The most points of a run continued along the pressure (a run is solved whole: this
/// bounds the wait for an interruption, about 0.4 ms of work at tolerance 1e-6).
const RUN_POINTS: usize = 64;

/// How progress is shown on stderr.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar when stderr is a terminal, else nothing.
    Auto,
    /// A bar with the points done, the failures and an ETA.
    Bar,
    /// One line per finished point (for logs and pipes).
    Lines,
    /// Nothing but the closing message.
    None,
}

/// The options of `hmem sweep`.
pub struct Options {
    pub base: PathBuf,
    pub vary: Vec<String>,
    pub out: PathBuf,
    pub threads: Option<usize>,
    pub columns: Option<Vec<String>>,
    pub progress: ProgressMode,
}

/// How a sweep ended, for the exit status.
pub enum Ending {
    /// Every point solved.
    AllSucceeded,
    /// Every point done, some failed (their rows say why).
    SomeFailed,
    /// Stopped by a signal; the rows written are kept.
    Interrupted,
}

impl Ending {
    pub fn exit_status(&self) -> u8 {
        match self {
            Ending::AllSucceeded => 0,
            Ending::SomeFailed => EXIT_POINTS_FAILED,
            Ending::Interrupted => EXIT_INTERRUPTED,
        }
    }
}

/// One segment of a key: `magnet`, `maxwell`, `[0]`.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Key(String),
    Index(usize),
}

/// One `--vary KEY=VALUES`.
#[derive(Clone, Debug)]
struct Axis {
    key: String,
    path: Vec<Segment>,
    values: Vec<Value>,
}

fn usage(message: String) -> anyhow::Error {
    anyhow::Error::new(UsageError(message))
}

/// `material.maxwell[0].fraction` as segments.
fn parse_path(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err("an empty name in the key".into());
        }
        out.push(Segment::Key(name.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or("an index is written [N]")?;
            let index = rest[1..close]
                .parse::<usize>()
                .map_err(|_| format!("`{}` is not an index", &rest[1..close]))?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(out)
}

/// A value of a list: a JSON value (a number, `true`, `"text"`), or else the text itself
/// as a string (`qu2024`).
fn parse_value(text: &str) -> Value {
    serde_json::from_str(text.trim()).unwrap_or_else(|_| Value::String(text.trim().to_string()))
}

/// `START:STOP:N` (N evenly spaced values, both ends included) or `V1,V2,...`.
fn parse_values(spec: &str) -> Result<Vec<Value>, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() == 3 {
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("`{s}` is not a finite number"))
        };
        let (start, stop) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .ok()
            .filter(|&n| n >= 1)
            .ok_or_else(|| format!("N = `{}` is not a count of at least 1", parts[2]))?;
        return Ok((0..n)
            .map(|i| {
                let x = if n == 1 {
                    start
                } else {
                    start + (stop - start) * i as f64 / (n - 1) as f64
                };
                // The last value is STOP exactly, not STOP up to rounding.
                let x = if i + 1 == n && n > 1 { stop } else { x };
                serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
            })
            .collect());
    }
    if parts.len() != 1 {
        return Err("give START:STOP:N or a list V1,V2,...".into());
    }
    let values: Vec<Value> = spec.split(',').map(parse_value).collect();
    if spec.trim().is_empty() {
        return Err("no values".into());
    }
    Ok(values)
}

fn parse_axis(arg: &str) -> anyhow::Result<Axis> {
    let (key, spec) = arg.split_once('=').ok_or_else(|| {
        usage(format!(
            "--vary {arg}: give KEY=START:STOP:N or KEY=V1,V2,... (e.g. pressure=0.1:1.2:41)"
        ))
    })?;
    let key = key.trim();
    let path = parse_path(key).map_err(|e| usage(format!("--vary {arg}: key `{key}`: {e}")))?;
    let values =
        parse_values(spec).map_err(|e| usage(format!("--vary {arg}: values `{spec}`: {e}")))?;
    Ok(Axis {
        key: key.to_string(),
        path,
        values,
    })
}

/// Sets `path` in `scene` to `value`, creating objects on the way (an index must exist).
fn set_path(scene: &mut Value, path: &[Segment], value: Value) -> Result<(), String> {
    let mut at = scene;
    for (i, segment) in path.iter().enumerate() {
        let last = i + 1 == path.len();
        at = match segment {
            Segment::Key(name) => {
                if at.is_null() {
                    *at = Value::Object(Default::default());
                }
                let Value::Object(map) = at else {
                    return Err(format!("`{name}` is inside a value that is not an object"));
                };
                map.entry(name.clone()).or_insert(Value::Null)
            }
            Segment::Index(index) => {
                let Value::Array(items) = at else {
                    return Err(format!("[{index}] indexes a value that is not an array"));
                };
                let len = items.len();
                items
                    .get_mut(*index)
                    .ok_or_else(|| format!("index [{index}] is past the end ({len} items)"))?
            }
        };
        if last {
            *at = value;
            return Ok(());
        }
    }
    Ok(())
}

/// A varied value as written in the CSV: a number in Rust's shortest round-trip form, a
/// string as itself.
fn value_cell(value: &Value) -> String {
    match value {
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), number_cell),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A number in the shortest form that reads back to the same f64 (`1.5`, `3.1e-7`).
fn number_cell(x: f64) -> String {
    format!("{x:?}")
}

/// A CSV cell, quoted when it has to be (RFC 4180).
fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// The status of a point: `ok` or the class of its error.
fn status(e: &SolverError) -> &'static str {
    match e.kind() {
        ErrorKind::InvalidInput => "invalid_input",
        ErrorKind::NoEquilibrium => "no_equilibrium",
        ErrorKind::NoTensionState => "no_tension_state",
        ErrorKind::NotConverged => "not_converged",
        ErrorKind::Interrupted => "interrupted",
    }
}

/// The points of `todo` in the runs they are solved in: where `pressure` is varied and the
/// columns need only equilibria, the points of one column (the same values of every other
/// axis, so the same problem but its pressure: `Job::column_key`) in grid order, at most
/// [`RUN_POINTS`] a run; every other point alone.
fn runs(grid: &Grid, todo: &[usize]) -> Vec<Vec<usize>> {
    let continued = hmem_solver::Needs::of(&grid.columns).only_equilibria();
    let pressure = grid.axes.iter().position(|a| a.key == "pressure");
    let mut runs: Vec<Vec<usize>> = Vec::new();
    // The open run of each column, by the point's indices into the other axes.
    let mut open: HashMap<Vec<usize>, usize> = HashMap::new();
    for &index in todo {
        let column = pressure.filter(|_| continued && grid.jobs[index].column_key().is_some());
        let Some(axis) = column else {
            runs.push(vec![index]);
            continue;
        };
        let mut others = grid.points[index].clone();
        others.remove(axis);
        match open.get(&others) {
            Some(&run) if runs[run].len() < RUN_POINTS => runs[run].push(index),
            _ => {
                open.insert(others, runs.len());
                runs.push(vec![index]);
            }
        }
    }
    runs
}

/// The grid: every point's scene, validated, and its varied values.
struct Grid {
    axes: Vec<Axis>,
    /// Per point, the index into each axis.
    points: Vec<Vec<usize>>,
    jobs: Vec<Job>,
    columns: Vec<Scalar>,
}

impl Grid {
    fn header(&self) -> String {
        let mut cells = vec!["index".to_string()];
        cells.extend(self.axes.iter().map(|a| csv_cell(&a.key)));
        cells.extend(self.columns.iter().map(|c| c.name().to_string()));
        cells.push("status".into());
        cells.push("error".into());
        cells.join(",")
    }

    /// The cells of a point that do not depend on its solution: its index and values.
    fn prefix(&self, index: usize) -> String {
        let mut cells = vec![index.to_string()];
        cells.extend(
            self.axes
                .iter()
                .zip(&self.points[index])
                .map(|(a, &i)| csv_cell(&value_cell(&a.values[i]))),
        );
        cells.join(",")
    }

    fn row(&self, index: usize, result: &Result<Vec<Option<f64>>, SolverError>) -> String {
        let mut row = self.prefix(index);
        match result {
            Ok(values) => {
                for v in values {
                    row.push(',');
                    if let Some(v) = v {
                        row.push_str(&number_cell(*v));
                    }
                }
                row.push_str(",ok,");
            }
            Err(e) => {
                row.push_str(&",".repeat(self.columns.len()));
                row.push(',');
                row.push_str(status(e));
                row.push(',');
                row.push_str(&csv_cell(&e.to_string()));
            }
        }
        row.push('\n');
        row
    }
}

/// Builds and validates every point (nothing is solved or written before this succeeds).
fn build_grid(options: &Options) -> anyhow::Result<Grid> {
    if options.vary.is_empty() {
        return Err(usage(
            "give at least one --vary KEY=VALUES (e.g. --vary pressure=0.1:1.2:41)".into(),
        ));
    }
    let base_scene = hmem_io::load_scene(&options.base)?;
    let base_job = base_scene.to_job().map_err(|e| e.in_file(&options.base))?;
    let base = serde_json::to_value(&base_scene).context("the base scene as JSON")?;
    let axes = options
        .vary
        .iter()
        .map(|a| parse_axis(a))
        .collect::<anyhow::Result<Vec<_>>>()?;
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.key == a.key) {
            return Err(usage(format!("--vary {}: the key is varied twice", a.key)));
        }
    }
    // Each key on its own first: an unknown key is named as such, not as a bad point.
    for a in &axes {
        let mut scene = base.clone();
        set_path(&mut scene, &a.path, a.values[0].clone())
            .map_err(|e| usage(format!("--vary {}: {e}", a.key)))?;
        if let Err(e) = scene_of(&scene)
            && let Some(path) = e.json_path()
            && (path == a.key || path.starts_with(&format!("{}.", a.key)))
            && let Some(message) = e.message()
            && message.starts_with("unknown field")
        {
            return Err(usage(format!(
                "--vary {}: not a key of a scene (docs/scene.md): {message}",
                a.key
            )));
        }
    }
    let columns = match &options.columns {
        None => Scalar::defaults(&base_job),
        Some(names) => names
            .iter()
            .map(|n| {
                let c = Scalar::from_name(n.trim()).ok_or_else(|| {
                    let all: Vec<&str> = Scalar::ALL.iter().map(|s| s.name()).collect();
                    usage(format!(
                        "--columns: no column `{n}` (there are {})",
                        all.join(", ")
                    ))
                })?;
                if c.is_history() && base_job.history.is_none() {
                    return Err(usage(format!(
                        "--columns: `{n}` is a history's; the base scene has no `time`"
                    )));
                }
                Ok(c)
            })
            .collect::<anyhow::Result<Vec<_>>>()?,
    };
    // A summary column that is a varied key (`pressure` under load control) is that key's
    // column already.
    let columns: Vec<Scalar> = columns
        .into_iter()
        .filter(|c| axes.iter().all(|a| a.key != c.name()))
        .collect();
    let total: usize = axes.iter().map(|a| a.values.len()).product();
    let mut points = Vec::with_capacity(total);
    let mut jobs = Vec::with_capacity(total);
    let mut at = vec![0usize; axes.len()];
    for index in 0..total {
        let mut scene = base.clone();
        for (a, &i) in axes.iter().zip(&at) {
            set_path(&mut scene, &a.path, a.values[i].clone())
                .map_err(|e| usage(format!("--vary {}: {e}", a.key)))?;
        }
        let job = scene_of(&scene).map_err(|e| {
            let values: Vec<String> = axes
                .iter()
                .zip(&at)
                .map(|(a, &i)| format!("{} = {}", a.key, value_cell(&a.values[i])))
                .collect();
            usage(format!("point {index} ({}): {e}", values.join(", ")))
        })?;
        jobs.push(job);
        points.push(at.clone());
        // The last axis varies fastest.
        for k in (0..axes.len()).rev() {
            at[k] += 1;
            if at[k] < axes[k].values.len() {
                break;
            }
            at[k] = 0;
        }
    }
    Ok(Grid {
        axes,
        points,
        jobs,
        columns,
    })
}

/// A point's scene as a job, validated as a scene file is.
fn scene_of(value: &Value) -> Result<Job, IoError> {
    let scene: Scene = hmem_io::parse_scene(&value.to_string())?;
    scene.to_job()
}

/// The rows already in `file` (by index) and the length of its complete part; a torn last
/// line (no newline) is left out. A file of another sweep is an error.
fn read_done(file: &Path, grid: &Grid) -> anyhow::Result<(HashMap<usize, String>, u64)> {
    let mut text = String::new();
    File::open(file)
        .and_then(|mut f| f.read_to_string(&mut text))
        .with_context(|| format!("{}: cannot read the sweep to resume it", file.display()))?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let header = grid.header();
    let mut lines = text[..complete].lines();
    let other = |why: String| {
        usage(format!(
            "{}: not the table of this sweep ({why}); remove it or give another --out",
            file.display()
        ))
    };
    match lines.next() {
        None => return Ok((HashMap::new(), 0)),
        Some(h) if h == header => {}
        Some(h) => {
            return Err(other(format!(
                "its header is `{h}`, this sweep's is `{header}`"
            )));
        }
    }
    let mut done = HashMap::new();
    for line in lines {
        let index: usize = line
            .split(',')
            .next()
            .and_then(|i| i.parse().ok())
            .filter(|&i| i < grid.jobs.len())
            .ok_or_else(|| other(format!("a row `{line}` of no point of this grid")))?;
        if !line.starts_with(&format!("{},", grid.prefix(index))) {
            return Err(other(format!(
                "row {index} has other values than this grid's point {index}"
            )));
        }
        done.insert(index, format!("{line}\n"));
    }
    Ok((done, complete as u64))
}

/// Appends rows to the table, each batch with one write and an fsync; a failed write is
/// cut back to the rows before it.
struct Table {
    file: File,
    path: PathBuf,
    len: u64,
}

impl Table {
    fn append(&mut self, text: &str) -> anyhow::Result<()> {
        let written = self
            .file
            .write_all(text.as_bytes())
            .and_then(|_| self.file.sync_data());
        if let Err(e) = written {
            // A full disk: no partial row stays behind.
            let _ = self.file.set_len(self.len);
            return Err(IoError::Write {
                file: self.path.clone(),
                error: e,
            }
            .into());
        }
        self.len += text.len() as u64;
        Ok(())
    }
}

/// Opens (or creates) the table and returns the rows done so far.
fn open_table(dir: &Path, grid: &Grid) -> anyhow::Result<(Table, HashMap<usize, String>)> {
    let path = dir.join(SWEEP_CSV);
    let io = |error| IoError::Write {
        file: path.clone(),
        error,
    };
    std::fs::create_dir_all(dir).map_err(|error| IoError::Write {
        file: dir.to_path_buf(),
        error,
    })?;
    let (done, len) = if path.exists() {
        read_done(&path, grid)?
    } else {
        (HashMap::new(), 0)
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io)?;
    // Drop a torn last line, then append after the complete rows.
    file.set_len(len).map_err(io)?;
    file.seek(SeekFrom::End(0)).map_err(io)?;
    let mut table = Table { file, path, len };
    if len == 0 {
        table.append(&format!("{}\n", grid.header()))?;
    }
    Ok((table, done))
}

/// Rewrites the table in grid order (a temporary file renamed over it).
fn finish_table(dir: &Path, grid: &Grid, rows: &HashMap<usize, String>) -> anyhow::Result<()> {
    let path = dir.join(SWEEP_CSV);
    let tmp = dir.join(format!(".{SWEEP_CSV}.tmp-{}", std::process::id()));
    let mut text = format!("{}\n", grid.header());
    for index in 0..grid.jobs.len() {
        if let Some(row) = rows.get(&index) {
            text.push_str(row);
        }
    }
    let io = |error| IoError::Write {
        file: path.clone(),
        error,
    };
    let written = File::create(&tmp)
        .and_then(|mut f| f.write_all(text.as_bytes()).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, &path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(io(e).into());
    }
    // The rename itself is durable once the directory is synced (where that is possible).
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Stop flag set by SIGINT or SIGTERM; a second signal exits at once (status 130).
fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // The conditional shutdown is registered first so that it sees the flag as the
        // earlier signal left it.
        let _ = signal_hook::flag::register_conditional_shutdown(
            signal,
            EXIT_INTERRUPTED as i32,
            Arc::clone(&stop),
        );
        let _ = signal_hook::flag::register(signal, Arc::clone(&stop));
    }
    stop
}

fn progress_bar(mode: ProgressMode, total: u64, done: u64) -> ProgressBar {
    let show = match mode {
        ProgressMode::Bar => true,
        ProgressMode::Auto => std::io::stderr().is_terminal(),
        ProgressMode::Lines | ProgressMode::None => false,
    };
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} points, {msg} failed, ETA {eta}",
    )
    .map(|s| s.progress_chars("=> "))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_position(done);
    bar.set_message("0");
    bar
}

/// Runs the sweep; the directory's table is complete (in grid order) unless interrupted.
pub fn run(options: &Options) -> anyhow::Result<Ending> {
    if let Ok(m) = std::fs::metadata(&options.out)
        && !m.is_dir()
    {
        return Err(usage(format!(
            "--out: {} is a file, not a directory",
            options.out.display()
        )));
    }
    if options.threads == Some(0) {
        return Err(usage("--threads: give at least 1".into()));
    }
    let grid = build_grid(options)?;
    let (mut table, mut rows) = open_table(&options.out, &grid)?;
    let total = grid.jobs.len();
    let todo: Vec<usize> = (0..total).filter(|i| !rows.contains_key(i)).collect();
    let runs = runs(&grid, &todo);
    let count_failed = |rows: &HashMap<usize, String>| {
        rows.values()
            .filter(|r| !r.trim_end().ends_with(",ok,"))
            .count()
    };
    let mut failed = count_failed(&rows);
    let bar = progress_bar(options.progress, total as u64, rows.len() as u64);
    bar.set_message(failed.to_string());
    let stop = stop_on_signals();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads.unwrap_or(0))
        .build()
        .context("cannot start the threads")?;
    // Bounded, so that solving waits for a writer that is behind (a slow disk, a stderr
    // pipe nobody reads) instead of holding every row in memory.
    let (send, receive) = mpsc::sync_channel::<(usize, String)>(ROWS_IN_FLIGHT);
    let grid_ref = &grid;
    let stop_ref = &*stop;
    let mut write_error = None;
    std::thread::scope(|scope| {
        scope.spawn(move || {
            pool.install(|| {
                runs.par_iter().for_each_with(send, |send, run| {
                    if stop_ref.load(Ordering::Relaxed) {
                        return;
                    }
                    if run.len() > 1 {
                        let jobs: Vec<&Job> = run.iter().map(|&i| &grid_ref.jobs[i]).collect();
                        let results = hmem_solver::scalars_along_pressure(&jobs, &grid_ref.columns);
                        for (&index, result) in run.iter().zip(results) {
                            let _ = send.send((index, grid_ref.row(index, &result)));
                        }
                        return;
                    }
                    let index = run[0];
                    let result = grid_ref.jobs[index].scalars(&grid_ref.columns, &mut |_| {
                        if stop_ref.load(Ordering::Relaxed) {
                            ControlFlow::Break(())
                        } else {
                            ControlFlow::Continue(())
                        }
                    });
                    // An interrupted point is not done: it is solved again on resume.
                    if matches!(result, Err(SolverError::Interrupted { .. })) {
                        return;
                    }
                    let _ = send.send((index, grid_ref.row(index, &result)));
                });
            });
        });
        // The writer: everything received so far as one batch, one write, one fsync.
        while let Ok(first) = receive.recv() {
            let mut batch = vec![first];
            batch.extend(receive.try_iter());
            let text: String = batch.iter().map(|(_, r)| r.as_str()).collect();
            if let Err(e) = table.append(&text) {
                write_error = Some(e);
                stop.store(true, Ordering::Relaxed);
                break;
            }
            for (index, row) in batch {
                if !row.trim_end().ends_with(",ok,") {
                    failed += 1;
                }
                rows.insert(index, row);
                bar.set_position(rows.len() as u64);
                if options.progress == ProgressMode::Lines {
                    eprintln!(
                        "sweep: {} of {total} points done, {failed} failed",
                        rows.len()
                    );
                }
            }
            bar.set_message(failed.to_string());
        }
        // Unblock the workers if the writer stopped early.
        drop(receive);
    });
    bar.finish_and_clear();
    if let Some(e) = write_error {
        return Err(e);
    }
    let csv = options.out.join(SWEEP_CSV);
    if rows.len() < total {
        eprintln!(
            "interrupted: {} of {total} points done ({failed} failed) in {}; run the same \
             command again to solve the other {}",
            rows.len(),
            csv.display(),
            total - rows.len()
        );
        return Ok(Ending::Interrupted);
    }
    finish_table(&options.out, &grid, &rows)?;
    let failed = count_failed(&rows);
    eprintln!("wrote {}: {total} points, {failed} failed", csv.display());
    Ok(if failed == 0 {
        Ending::AllSucceeded
    } else {
        Ending::SomeFailed
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_parse_into_segments() {
        assert_eq!(
            parse_path("material.maxwell[0].fraction").unwrap(),
            vec![
                Segment::Key("material".into()),
                Segment::Key("maxwell".into()),
                Segment::Index(0),
                Segment::Key("fraction".into())
            ]
        );
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("a[x]").is_err());
        assert!(parse_path("a[0").is_err());
    }

    #[test]
    fn ranges_include_both_ends_and_lists_keep_their_values() {
        let v = parse_values("0.1:1.2:12").unwrap();
        assert_eq!(v.len(), 12);
        assert_eq!(v[0], serde_json::json!(0.1));
        assert_eq!(v[11], serde_json::json!(1.2));
        assert_eq!(parse_values("2:3:1").unwrap(), vec![serde_json::json!(2.0)]);
        assert_eq!(
            parse_values("0.5,1,qu2024").unwrap(),
            vec![
                serde_json::json!(0.5),
                serde_json::json!(1),
                serde_json::json!("qu2024")
            ]
        );
        assert!(parse_values("1:2").is_err());
        assert!(parse_values("1:2:0").is_err());
        assert!(parse_values("1:x:3").is_err());
    }

    #[test]
    fn set_path_creates_objects_and_needs_existing_indices() {
        let mut v =
            serde_json::json!({"magnet": null, "material": {"maxwell": [{"fraction": 0.5}]}});
        set_path(&mut v, &parse_path("magnet.coupling").unwrap(), 0.1.into()).unwrap();
        assert_eq!(v["magnet"]["coupling"], 0.1);
        set_path(
            &mut v,
            &parse_path("material.maxwell[0].fraction").unwrap(),
            0.25.into(),
        )
        .unwrap();
        assert_eq!(v["material"]["maxwell"][0]["fraction"], 0.25);
        assert!(
            set_path(
                &mut v,
                &parse_path("material.maxwell[1].fraction").unwrap(),
                0.1.into()
            )
            .is_err()
        );
    }

    #[test]
    fn cells_are_quoted_when_needed() {
        assert_eq!(csv_cell("plain"), "plain");
        assert_eq!(csv_cell("a, \"b\""), "\"a, \"\"b\"\"\"");
    }
}
