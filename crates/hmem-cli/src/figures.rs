//! `hmem figures`: compute and draw the paper's result figures (crate `hmem-figures`), one
//! after another, each from its scenes in parallel; a progress bar ticks once per figure.

use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

use hmem_figures::{FigureError, Resolution, Scenes};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Writes `<id>.png` and `<id>.svg` of every selected figure to `out`. A figure that fails
/// is reported and the others are still drawn; the first failure is returned at the end.
pub fn run(
    scenes: &Scenes,
    out: &Path,
    only: Option<&[String]>,
    quick: bool,
) -> anyhow::Result<()> {
    let figures = hmem_figures::select(only)?;
    let res = if quick {
        Resolution::quick()
    } else {
        Resolution::full()
    };
    let bar = if std::io::stderr().is_terminal() {
        let bar =
            ProgressBar::with_draw_target(Some(figures.len() as u64), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar
    } else {
        ProgressBar::hidden()
    };
    let start = Instant::now();
    let mut first_error: Option<FigureError> = None;
    for figure in &figures {
        bar.set_message(figure.id);
        let t = Instant::now();
        match hmem_figures::make(figure, scenes, out, &res) {
            Ok(made) => {
                let files: Vec<String> =
                    made.files.iter().map(|f| f.display().to_string()).collect();
                say(
                    &bar,
                    format!(
                        "{}: {} ({:.1} s) -> {}",
                        figure.id,
                        made.values.summary(),
                        t.elapsed().as_secs_f64(),
                        files.join(", ")
                    ),
                );
            }
            Err(e) => {
                say(&bar, format!("{}: error: {e}", figure.id));
                first_error.get_or_insert(e);
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    eprintln!(
        "{} figure(s) in {:.1} s{}",
        figures.len(),
        start.elapsed().as_secs_f64(),
        if first_error.is_some() {
            ", with errors"
        } else {
            ""
        }
    );
    match first_error {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// A line on stderr above the progress bar (or plainly, when there is no bar).
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() {
        eprintln!("{line}");
    } else {
        bar.println(line);
    }
}
