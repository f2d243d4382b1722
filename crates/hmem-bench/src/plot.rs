//! Work–precision plots: log relative error against log wall time, one line per method.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::report::{Case, FENICSX, QU2024, SOLVE_BVP, TARGET_ERROR, is_hmem};

/// The font of the PNGs: embedded, so a machine without fontconfig renders the same text.
/// (DejaVu Sans, the asset hmem-figures ships with its licence.)
static FONT: &[u8] = include_bytes!("../../hmem-figures/assets/DejaVuSans.ttf");

pub fn register_font() -> Result<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow!("the embedded font is not a valid TTF"))
}

const SIZE: (u32, u32) = (900, 640);

/// Writes `<stem>.png` and `<stem>.svg`.
pub fn work_precision(case: &Case, stem: &Path) -> Result<()> {
    let png = stem.with_extension("png");
    draw(case, BitMapBackend::new(&png, SIZE).into_drawing_area())?;
    let svg = stem.with_extension("svg");
    draw(case, SVGBackend::new(&svg, SIZE).into_drawing_area())?;
    Ok(())
}

fn colour(method: &str) -> RGBColor {
    match method {
        "hmem shooting" => RGBColor(0, 90, 181),
        "hmem collocation" => RGBColor(120, 40, 180),
        QU2024 => RGBColor(220, 50, 32),
        SOLVE_BVP => RGBColor(225, 130, 0),
        FENICSX => RGBColor(0, 140, 70),
        _ => RGBColor(90, 90, 90),
    }
}

fn label(method: &str) -> String {
    match method {
        QU2024 => "qu2024 (the paper's procedure)".into(),
        FENICSX => "FEniCSx membrane (solve time)".into(),
        SOLVE_BVP => "scipy solve_bvp (tolerance ladder)".into(),
        hmem if is_hmem(hmem) => format!("{hmem} (tolerance ladder)"),
        other => other.into(),
    }
}

/// Log-axis labels at 1, 2 and 5 times a power of ten only (the others crowd the axis).
fn decade_label(x: &f64) -> String {
    let e = x.log10().floor();
    let mantissa = x / 10f64.powf(e);
    if [1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-6) {
        format!("{x:.0e}")
    } else {
        String::new()
    }
}

fn draw<DB: DrawingBackend>(case: &Case, area: DrawingArea<DB, Shift>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {}: {e:?}", case.name);
    area.fill(&WHITE).map_err(err)?;
    let finite: Vec<_> = case
        .points
        .iter()
        .filter(|p| p.error.is_finite() && p.seconds > 0.0)
        .collect();
    let span = |xs: &mut dyn Iterator<Item = f64>| {
        xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
    };
    let (t0, t1) = span(&mut finite.iter().map(|p| p.seconds));
    let (e0, e1) = span(&mut finite.iter().map(|p| p.error.max(1e-16)));
    let (t0, t1) = if t0.is_finite() {
        (t0 / 2.0, t1 * 2.0)
    } else {
        (1e-6, 1.0)
    };
    let (e0, e1) = if e0.is_finite() {
        (
            (e0 / 3.0).min(TARGET_ERROR / 3.0),
            (e1 * 3.0).max(TARGET_ERROR * 3.0),
        )
    } else {
        (1e-12, 1.0)
    };
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!("{}: {}", case.name, case.quantity),
            ("sans-serif", 24),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("wall time per run (s), median")
        .y_desc("relative error")
        .x_label_formatter(&decade_label)
        .y_label_formatter(&decade_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            [(t0, TARGET_ERROR), (t1, TARGET_ERROR)],
            BLACK.mix(0.6).stroke_width(2),
        ))
        .map_err(err)?
        .label(format!("target error {TARGET_ERROR:.0e}"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.6).stroke_width(2)));
    for method in case.methods() {
        let c = colour(method);
        let mut pts: Vec<(f64, f64)> = finite
            .iter()
            .filter(|p| p.method == method)
            .map(|p| (p.seconds, p.error.max(1e-16)))
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
            .map_err(err)?
            .label(label(method))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(pts.into_iter().map(|xy| Circle::new(xy, 4, c.filled())))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    area.present().map_err(err)?;
    Ok(())
}
