//! Drawing a computed figure with plotters: PNG (bitmap backend) and SVG (SVG backend), the
//! same code for both. Panels are laid out like the paper's (a)–(d); each has its axis labels
//! in the paper's notation and a legend in the corner where it covers the fewest points. A
//! history that lost equilibrium ends in a cross, and its legend says when. When every panel
//! shows the same curves (the pole histories) one legend above the panels serves them all.
//!
//! Text uses DejaVu Sans embedded in the crate (`assets/`, license there), registered with
//! plotters' `ab_glyph` font support, so no system font or fontconfig is needed.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::catalog::Quantity;
use crate::compute::{FigureValues, Line, PanelValues, Plotted, VolumeMap, short};
use crate::contour::{contour_segments, levels};
use crate::error::FigureError;

/// Size of one panel in SVG user units; the PNG is drawn at [`PNG_SCALE`] times this.
pub const PANEL_SIZE: (u32, u32) = (600, 440);

/// The PNG is drawn at twice the SVG's size: plotters places each glyph on whole pixels, which
/// at small sizes shows (a full stop drifts up); twice the pixels halve it.
pub const PNG_SCALE: f64 = 2.0;

/// Height of a caption or legend line, in SVG units.
const TEXT_LINE: f64 = 22.0;

/// Lengths in SVG units, drawn at a scale.
#[derive(Clone, Copy)]
struct Scale(f64);

impl Scale {
    fn px(self, v: f64) -> i32 {
        (v * self.0).round() as i32
    }
    fn upx(self, v: f64) -> u32 {
        (v * self.0).round().max(0.0) as u32
    }
    fn font(self, size: f64) -> (&'static str, f64) {
        (FONT, size * self.0)
    }
}

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded font with plotters once.
fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// Line colours (the "tab10" palette).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Words wrapped into lines of at most `width` characters.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut current = String::new();
    for word in text.split_whitespace() {
        if !current.is_empty() && current.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut current));
        }
        if !current.is_empty() {
            current.push(' ');
        }
        current.push_str(word);
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// The caption wrapped to the figure's width (16-unit text is about 8.5 units a character).
fn caption_lines(fig: &FigureValues) -> Vec<String> {
    let (_, cols) = layout(fig);
    wrap(
        &fig.caption,
        ((PANEL_SIZE.0 as usize * cols) - 28) * 10 / 85,
    )
}

/// Rows and columns of the panel layout.
fn layout(fig: &FigureValues) -> (usize, usize) {
    let n = fig.panels.len().max(1);
    let cols = fig.columns.clamp(1, n);
    (n.div_ceil(cols), cols)
}

/// Height of the band above the panels (caption, then the shared legend if any), SVG units.
fn header_height(fig: &FigureValues) -> f64 {
    let legend = shared_legend(fig).map_or(0, |l| legend_rows(fig, &l).len());
    TEXT_LINE * (caption_lines(fig).len() + legend) as f64 + 14.0
}

/// The size of the whole figure in SVG units (the PNG is [`PNG_SCALE`] times larger).
pub fn figure_size(fig: &FigureValues) -> (u32, u32) {
    let (rows, cols) = layout(fig);
    (
        PANEL_SIZE.0 * cols as u32,
        PANEL_SIZE.1 * rows as u32 + header_height(fig).ceil() as u32,
    )
}

/// The legend entries shared by every line panel, when they all show the same curves (the
/// pole-history figures): drawn once above the panels instead of over the data.
fn shared_legend(fig: &FigureValues) -> Option<Vec<String>> {
    let mut panels = fig.panels.iter().filter_map(|p| match &p.content {
        Plotted::Lines(lines) => Some((p.x, lines)),
        Plotted::Map(_) => None,
    });
    let labels = |(x, lines): (Quantity, &Vec<Line>)| -> Vec<String> {
        lines.iter().map(|l| legend_label(l, x)).collect()
    };
    let first = labels(panels.next()?);
    let count = fig.panels.len();
    if count < 2 || first.iter().all(|l| l.is_empty()) || !panels.all(|p| labels(p) == first) {
        return None;
    }
    Some(first)
}

/// The shared legend's entries by row: (index, label), as many per row as fit.
fn legend_rows(fig: &FigureValues, labels: &[String]) -> Vec<Vec<(usize, String)>> {
    let (_, cols) = layout(fig);
    let width = (PANEL_SIZE.0 as usize * cols) as f64 - 40.0;
    let entry = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64 * 7.2 + 50.0;
    let per_row = ((width / entry).floor() as usize).max(1);
    labels
        .iter()
        .cloned()
        .enumerate()
        .collect::<Vec<_>>()
        .chunks(per_row)
        .map(|c| c.to_vec())
        .collect()
}

/// Writes `dir/<id>.png` and `dir/<id>.svg` (creating `dir`) and returns their paths.
pub fn render(fig: &FigureValues, dir: &Path) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(|error| FigureError::Write {
        file: dir.to_path_buf(),
        error,
    })?;
    let png = dir.join(format!("{}.png", fig.id));
    let svg = dir.join(format!("{}.svg", fig.id));
    render_png(fig, &png)?;
    render_svg(fig, &svg)?;
    Ok(vec![png, svg])
}

pub fn render_png(fig: &FigureValues, file: &Path) -> Result<(), FigureError> {
    ensure_font()?;
    let (w, h) = figure_size(fig);
    let size = (
        Scale(PNG_SCALE).upx(w as f64),
        Scale(PNG_SCALE).upx(h as f64),
    );
    let root = BitMapBackend::new(file, size).into_drawing_area();
    draw(&root, fig, Scale(PNG_SCALE))
        .and_then(|()| root.present().map_err(|e| e.to_string()))
        .map_err(|message| draw_error(file, message))
}

pub fn render_svg(fig: &FigureValues, file: &Path) -> Result<(), FigureError> {
    ensure_font()?;
    let root = SVGBackend::new(file, figure_size(fig)).into_drawing_area();
    draw(&root, fig, Scale(1.0))
        .and_then(|()| root.present().map_err(|e| e.to_string()))
        .map_err(|message| draw_error(file, message))
}

fn draw_error(file: &Path, message: String) -> FigureError {
    FigureError::Draw {
        file: file.to_path_buf(),
        message,
    }
}

/// Plotters' errors as text (they differ per backend).
trait Drawn<T> {
    fn drawn(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> Drawn<T> for Result<T, E> {
    fn drawn(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &FigureValues,
    k: Scale,
) -> Result<(), String> {
    root.fill(&WHITE).drawn()?;
    let lines = caption_lines(fig);
    let (top, body) = root.split_vertically(k.upx(header_height(fig)));
    let style = TextStyle::from(k.font(16.0).into_font()).color(&BLACK);
    for (n, line) in lines.iter().enumerate() {
        top.draw_text(line, &style, (k.px(14.0), k.px(8.0 + n as f64 * TEXT_LINE)))
            .drawn()?;
    }
    let shared = shared_legend(fig);
    if let Some(labels) = &shared {
        let rows = legend_rows(fig, labels);
        let entry = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64 * 7.2 + 50.0;
        let style = TextStyle::from(k.font(14.0).into_font()).color(&BLACK);
        for (r, row) in rows.iter().enumerate() {
            let y = 8.0 + (lines.len() + r) as f64 * TEXT_LINE + 4.0;
            for (c, (index, label)) in row.iter().enumerate() {
                let x = 40.0 + c as f64 * entry;
                let color = PALETTE[index % PALETTE.len()];
                let mid = k.px(y + 8.0);
                top.draw(&PathElement::new(
                    vec![(k.px(x), mid), (k.px(x + 28.0), mid)],
                    color.stroke_width(k.upx(2.5)),
                ))
                .drawn()?;
                top.draw_text(label, &style, (k.px(x + 34.0), k.px(y)))
                    .drawn()?;
            }
        }
    }
    let (rows, cols) = layout(fig);
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(&areas) {
        match &panel.content {
            Plotted::Lines(lines) => draw_lines(area, panel, lines, shared.is_none(), k)?,
            Plotted::Map(map) => draw_map(area, panel, map, k)?,
        }
    }
    Ok(())
}

/// The range of the values, padded by `pad` of its width, never empty.
fn span(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * lo.abs().max(1.0) {
        let d = 0.05 * lo.abs().max(1.0);
        return (lo - d, hi + d);
    }
    let d = pad * (hi - lo);
    (lo - d, hi + d)
}

fn panel_caption(panel: &PanelValues) -> String {
    match (panel.label.is_empty(), panel.title.is_empty()) {
        (true, _) => panel.title.clone(),
        (false, true) => panel.label.clone(),
        (false, false) => format!("{}  {}", panel.label, panel.title),
    }
}

/// The legend entry of a line: a history that lost equilibrium says when.
fn legend_label(line: &Line, x: Quantity) -> String {
    match line.instability {
        Some(tc) if x == Quantity::Time => {
            let tc = format!("unstable at t* = {}", short(tc));
            if line.label.is_empty() {
                tc
            } else {
                format!("{}, {tc}", line.label)
            }
        }
        _ => line.label.clone(),
    }
}

/// Where the legend goes: the corner whose legend-sized box holds no point of any curve, or,
/// if every corner does, the top left with the y range raised by the returned fraction so
/// that the legend sits above the data.
fn legend_place(
    lines: &[Line],
    x: (f64, f64),
    y: (f64, f64),
    labels: &[String],
) -> (SeriesLabelPosition, f64) {
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let plot_w = PANEL_SIZE.0 as f64 - 100.0;
    let plot_h = PANEL_SIZE.1 as f64 - 110.0;
    let w = ((chars * 7.5 + 45.0) / plot_w).min(0.9);
    let h = ((labels.len() as f64 * 19.0 + 16.0) / plot_h).min(0.8);
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - w, 1.0 - h),
        (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - h),
        (SeriesLabelPosition::LowerRight, 1.0 - w, 0.0),
        (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, fx, fy) in corners {
        let n = lines
            .iter()
            .flat_map(|l| densified(&l.points))
            .filter(|&(px, py)| {
                let u = (px - x.0) / (x.1 - x.0);
                let v = (py - y.0) / (y.1 - y.0);
                u >= fx - 0.03 && u <= fx + w + 0.03 && v >= fy - 0.03 && v <= fy + h + 0.03
            })
            .count();
        if n < best.0 {
            best = (n, pos);
        }
    }
    if best.0 == 0 {
        (best.1, 0.0)
    } else {
        (SeriesLabelPosition::UpperLeft, h / (1.0 - h))
    }
}

/// The points of a polyline with 8 more between each pair, so that a long straight segment
/// counts where it passes.
fn densified(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len() * 9);
    for w in points.windows(2) {
        for k in 0..9 {
            let t = k as f64 / 9.0;
            out.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    out.extend(points.last().copied());
    out
}

/// A tick label: as short as the number allows.
fn tick(v: &f64) -> String {
    short(*v)
}

/// The chart of one panel: its caption, margins and label areas, on `x` × `y`.
fn panel_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &PanelValues,
    k: Scale,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    ChartBuilder::on(area)
        .margin(k.px(12.0))
        .margin_right(k.px(24.0))
        .caption(panel_caption(panel), k.font(18.0))
        .x_label_area_size(k.px(44.0))
        .y_label_area_size(k.px(64.0))
        .build_cartesian_2d(x, y)
        .drawn()
}

fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &PanelValues,
    lines: &[Line],
    legend: bool,
    k: Scale,
) -> Result<(), String> {
    let all = || lines.iter().flat_map(|l| l.points.iter().copied());
    let (mut x0, mut x1) = span(all().map(|p| p.0), 0.0);
    if matches!(
        panel.x,
        Quantity::Time | Quantity::ReferenceRadius | Quantity::Radius
    ) {
        x0 = x0.min(0.0);
    }
    if panel.x == Quantity::ReferenceRadius {
        x1 = x1.max(1.0);
    }
    let (y0, mut y1) = span(all().map(|p| p.1), 0.06);
    let labels: Vec<String> = lines.iter().map(|l| legend_label(l, panel.x)).collect();
    let legend = legend && labels.iter().any(|l| !l.is_empty());
    let corner = if legend {
        let (corner, raise) = legend_place(lines, (x0, x1), (y0, y1), &labels);
        y1 += raise * (y1 - y0);
        Some(corner)
    } else {
        None
    };
    let mut chart = panel_chart(area, panel, k, x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x.label())
        .y_desc(panel.y.label())
        .label_style(k.font(14.0))
        .axis_desc_style(k.font(18.0))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(7)
        .y_labels(7)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .drawn()?;
    if lines.iter().all(|l| l.points.is_empty()) {
        chart
            .draw_series(std::iter::once(Text::new(
                "no values",
                (x0 + 0.4 * (x1 - x0), 0.5 * (y0 + y1)),
                k.font(16.0).into_font(),
            )))
            .drawn()?;
        return Ok(());
    }
    let width = k.upx(2.0);
    let sample = k.px(22.0);
    for (n, line) in lines.iter().enumerate() {
        let color = PALETTE[n % PALETTE.len()];
        let series = chart
            .draw_series(LineSeries::new(
                line.points.iter().copied(),
                color.stroke_width(width),
            ))
            .drawn()?;
        if legend && !labels[n].is_empty() {
            series.label(labels[n].clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + sample, y)], color.stroke_width(width))
            });
        }
        if line.points.len() == 1 || (line.points.len() <= 25 && panel.x == Quantity::Pressure) {
            chart
                .draw_series(
                    line.points
                        .iter()
                        .map(|&p| Circle::new(p, k.px(3.0), color.filled())),
                )
                .drawn()?;
        }
        // A history against t* ends in a cross where equilibrium is lost (a fold shape's last
        // point is the rim, where a cross would say nothing).
        if let Some(&last) = line.points.last()
            && line.instability.is_some()
            && panel.x == Quantity::Time
        {
            chart
                .draw_series(std::iter::once(Cross::new(
                    last,
                    k.px(7.0),
                    color.stroke_width(k.upx(3.0)),
                )))
                .drawn()?;
        }
    }
    if let Some(corner) = corner {
        chart
            .configure_series_labels()
            .position(corner)
            .margin(k.px(8.0))
            .legend_area_size(k.px(30.0))
            .label_font(k.font(13.0))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .drawn()?;
    }
    Ok(())
}

/// A colour for `t` in [0, 1] (viridis, interpolated between five of its stops).
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges around the grid values (midpoints, and half a step beyond the ends).
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n < 2 {
        return v.iter().flat_map(|&x| [x - 0.5, x + 0.5]).collect();
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// Number of contour lines of the volume map.
const CONTOUR_LEVELS: usize = 9;

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &PanelValues,
    map: &VolumeMap,
    k: Scale,
) -> Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(k.upx(110.0)));
    let (vlo, vhi) = span(map.volume.iter().flatten().copied(), 0.0);
    let ex = edges(&map.pressures);
    let ey = edges(&map.fields);
    let (x0, x1) = (ex[0], ex[ex.len() - 1]);
    let (y0, y1) = (ey[0], ey[ey.len() - 1]);
    let mut chart = panel_chart(&main, panel, k, x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(panel.x.label())
        .y_desc(panel.y.label())
        .label_style(k.font(14.0))
        .axis_desc_style(k.font(18.0))
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .drawn()?;
    let mut cells = Vec::new();
    for (j, row) in map.volume.iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            let color = if v.is_finite() {
                viridis((v - vlo) / (vhi - vlo)).filled()
            } else {
                RGBColor(225, 225, 225).filled()
            };
            cells.push(Rectangle::new(
                [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                color,
            ));
        }
    }
    chart.draw_series(cells).drawn()?;
    let levels = levels(&map.volume, CONTOUR_LEVELS);
    for &level in &levels {
        let segments = contour_segments(&map.pressures, &map.fields, &map.volume, level);
        chart
            .draw_series(
                segments
                    .iter()
                    .map(|s| PathElement::new(vec![s[0], s[1]], BLACK.stroke_width(k.upx(1.2)))),
            )
            .drawn()?;
    }
    if map.volume.iter().flatten().any(|v| !v.is_finite()) {
        let note = if map.failed.is_empty() {
            "grey: no equilibrium".to_string()
        } else {
            format!(
                "grey: no equilibrium or solver failure ({})",
                map.failed.len()
            )
        };
        chart
            .draw_series(std::iter::once(Text::new(
                note,
                (x0 + 0.03 * (x1 - x0), y1 - 0.04 * (y1 - y0)),
                TextStyle::from(k.font(13.0).into_font()).color(&BLACK),
            )))
            .drawn()?;
    }
    // The colour bar, with the contour levels as ticks.
    let mut scale = ChartBuilder::on(&bar)
        .margin_top(k.px(40.0))
        .margin_bottom(k.px(56.0))
        .margin_right(k.px(12.0))
        .y_label_area_size(k.px(52.0))
        .caption("V / R₀³", k.font(14.0))
        .build_cartesian_2d(0.0..1.0, vlo..vhi)
        .drawn()?;
    scale
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_label_formatter(&|v: &f64| format!("{v:.2}"))
        .label_style(k.font(12.0))
        .draw()
        .drawn()?;
    let steps = 100;
    scale
        .draw_series((0..steps).map(|k| {
            let a = vlo + (vhi - vlo) * k as f64 / steps as f64;
            let b = vlo + (vhi - vlo) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis(k as f64 / (steps - 1) as f64).filled(),
            )
        }))
        .drawn()?;
    scale
        .draw_series(
            levels.iter().map(|&l| {
                PathElement::new(vec![(0.0, l), (1.0, l)], BLACK.stroke_width(k.upx(1.2)))
            }),
        )
        .drawn()?;
    Ok(())
}
