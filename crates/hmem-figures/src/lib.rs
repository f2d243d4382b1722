//! The result figures of Qu, Chen & Wang, *Materials* 2024, 17, 4732 (Figs. 5, 6, 8–19),
//! computed by hmem from the scenes in `fixtures/scenes/paper/`, and one figure the paper
//! lacks (`models`: the three magnetic energies on one scene).
//!
//! - [`catalog`]: every figure — caption, panels with the paper's axes, scenes and legend
//!   labels;
//! - [`mod@compute`]: runs a figure's scenes (in parallel) into plain series, at a
//!   [`Resolution`];
//! - [`mod@render`]: draws them with plotters, PNG and SVG;
//! - [`contour`]: marching squares for the volume map of Fig. 19;
//! - [`error`]: the error type, [`FigureError`].

// `!(x > 0.0)` is written on purpose: a NaN must take the failure branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod catalog;
pub mod compute;
pub mod contour;
pub mod error;
pub mod render;
pub mod scenes;

use std::path::{Path, PathBuf};

pub use catalog::{Figure, Quantity, figure, figures, ids};
pub use compute::{FigureValues, Line, PanelValues, Plotted, Resolution, VolumeMap, compute};
pub use error::FigureError;
pub use render::render;
pub use scenes::Scenes;

/// The figures named in `only` (all of them for `None`), in catalog order; an unknown name
/// is an error.
pub fn select(only: Option<&[String]>) -> Result<Vec<Figure>, FigureError> {
    let all = figures();
    let Some(names) = only else {
        return Ok(all);
    };
    for name in names {
        if !all.iter().any(|f| f.id == name) {
            return Err(FigureError::UnknownFigure {
                name: name.clone(),
                known: ids().join(", "),
            });
        }
    }
    Ok(all
        .into_iter()
        .filter(|f| names.iter().any(|n| n == f.id))
        .collect())
}

/// One figure computed and written.
#[derive(Clone, Debug)]
pub struct Made {
    pub values: FigureValues,
    pub files: Vec<PathBuf>,
}

/// Computes `figure` from the scenes `scene_dir` gives and writes `out_dir/<id>.png` and
/// `.svg`.
pub fn make(
    figure: &Figure,
    scene_dir: &Scenes,
    out_dir: &Path,
    res: &Resolution,
) -> Result<Made, FigureError> {
    let values = compute(figure, scene_dir, res)?;
    let files = render(&values, out_dir)?;
    Ok(Made { values, files })
}
