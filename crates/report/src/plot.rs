//! Charts as plain data ([`Figure`], [`Panel`], [`Series`]), drawn with plotters twice: a PNG
//! for reading and an SVG for print. Each file is written under a temporary name and renamed,
//! so a figure is either whole or absent.
//!
//! Ranges are found from the data (non-finite points are gaps: a line breaks there), padded
//! by a few percent; a log axis drops non-positive values. Text uses the system's sans-serif
//! font through fontconfig (plotters' `ttf` feature).

use crate::files::{commit, temporary_sibling};
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use sweep::error::{Error, Result};

/// Okabe-Ito colours (readable by colour-blind readers), then grey and black.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// The i-th colour of [`PALETTE`], cycling.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// How a series is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// A solid line (NaN breaks it).
    Line,
    /// A dashed line (theory, envelopes, reference curves).
    Dashed,
    /// Markers only.
    Points,
    /// Vertical bars centred on each x, `half_width` wide each side, with optional error
    /// bars `[low, high]` (one per point; NaN for none).
    Bars {
        /// Half the bar width (x units).
        half_width: f64,
        /// Interval per bar.
        errors: Vec<[f64; 2]>,
    },
    /// Markers with vertical intervals `[low, high]`, one per point.
    Intervals {
        /// Interval per point.
        errors: Vec<[f64; 2]>,
    },
    /// A matrix: a unit square centred on each point, shaded from white (0 or less) to the
    /// series' colour (`scale` or more) by its value, with up to two lines of text.
    Cells {
        /// The value that sets each cell's shade (NaN: a grey cell).
        values: Vec<f64>,
        /// Text per cell (empty strings: none).
        texts: Vec<[String; 2]>,
        /// The value drawn in the full colour.
        scale: f64,
    },
}

/// One series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// How it is drawn.
    pub kind: Kind,
    /// Its colour.
    pub color: RGBColor,
    /// Opacity, 0 to 1.
    pub opacity: f64,
    /// (x, y) in the panel's units.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    fn new(label: impl Into<String>, kind: Kind, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            kind,
            color,
            opacity: 1.0,
            points,
        }
    }

    /// A solid line.
    pub fn line(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series::new(label, Kind::Line, color, points)
    }

    /// A dashed line.
    pub fn dashed(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series::new(label, Kind::Dashed, color, points)
    }

    /// Markers.
    pub fn points(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Series::new(label, Kind::Points, color, points)
    }

    /// Bars with intervals.
    pub fn bars(
        label: impl Into<String>,
        color: RGBColor,
        half_width: f64,
        points: Vec<(f64, f64)>,
        errors: Vec<[f64; 2]>,
    ) -> Self {
        Series::new(label, Kind::Bars { half_width, errors }, color, points)
    }

    /// Markers with intervals.
    pub fn intervals(
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
        errors: Vec<[f64; 2]>,
    ) -> Self {
        Series::new(label, Kind::Intervals { errors }, color, points)
    }

    /// Matrix cells (see [`Kind::Cells`]).
    pub fn cells(
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
        values: Vec<f64>,
        texts: Vec<[String; 2]>,
        scale: f64,
    ) -> Self {
        let kind = Kind::Cells {
            values,
            texts,
            scale,
        };
        Series::new(label, kind, color, points)
    }

    /// The same series drawn with `opacity`.
    pub fn faint(mut self, opacity: f64) -> Self {
        self.opacity = opacity.clamp(0.05, 1.0);
        self
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right (the default).
    #[default]
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// One chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the chart.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Fixed x range (default: from the data).
    pub x_range: Option<[f64; 2]>,
    /// Fixed y range (default: from the data).
    pub y_range: Option<[f64; 2]>,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Names of x = 0, 1, 2, ... for a categorical x axis (empty: numeric).
    pub x_categories: Vec<String>,
    /// Names of y = 0, 1, 2, ... for a categorical y axis (empty: numeric).
    pub y_categories: Vec<String>,
    /// What is drawn, in order.
    pub series: Vec<Series>,
    /// Legend position.
    pub legend: Legend,
    /// Nothing drawn: an empty cell of the grid (a corner plot's upper triangle).
    pub blank: bool,
}

/// A figure: panels on a grid under one title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name without extension (`fig04-fall-rate` gives `fig04-fall-rate.png`, `.svg`).
    pub stem: String,
    /// Title across the top.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// (rows, columns).
    pub grid: (usize, usize),
    /// Size in pixels.
    pub size_px: (u32, u32),
}

impl Figure {
    /// A figure of one panel at the default size.
    pub fn single(stem: impl Into<String>, title: impl Into<String>, panel: Panel) -> Self {
        Figure {
            stem: stem.into(),
            title: title.into(),
            panels: vec![panel],
            grid: (1, 1),
            size_px: (1000, 700),
        }
    }
}

/// A compact tick label: up to 6 significant digits, no trailing zeros.
pub fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            String::new()
        };
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..=6).contains(&magnitude) {
        return format!("{v:.2e}");
    }
    let decimals = (5 - magnitude).clamp(0, 10) as usize;
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" {
        "0".into()
    } else {
        text
    }
}

/// The finite pieces of a series (NaN or infinite points split it).
fn pieces(points: &[(f64, f64)], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current = Vec::new();
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() && (!log_y || y > 0.0) {
            current.push((x, y));
        } else if !current.is_empty() {
            out.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// The data's extent along x and y, including bar bases and intervals.
fn extent(panel: &Panel) -> ([f64; 2], [f64; 2]) {
    let mut x = [f64::INFINITY, f64::NEG_INFINITY];
    let mut y = [f64::INFINITY, f64::NEG_INFINITY];
    let take_y = |v: f64, y: &mut [f64; 2]| {
        if v.is_finite() && (!panel.log_y || v > 0.0) {
            y[0] = y[0].min(v);
            y[1] = y[1].max(v);
        }
    };
    for s in &panel.series {
        for (i, &(px, py)) in s.points.iter().enumerate() {
            if !(px.is_finite() && py.is_finite()) {
                continue;
            }
            let half = match &s.kind {
                Kind::Bars { half_width, .. } => *half_width,
                Kind::Cells { .. } => 0.5,
                _ => 0.0,
            };
            x[0] = x[0].min(px - half);
            x[1] = x[1].max(px + half);
            take_y(py, &mut y);
            if let Kind::Cells { .. } = s.kind {
                take_y(py - 0.5, &mut y);
                take_y(py + 0.5, &mut y);
            }
            match &s.kind {
                Kind::Bars { errors, .. } => {
                    if !panel.log_y {
                        take_y(0.0, &mut y);
                    }
                    if let Some([lo, hi]) = errors.get(i) {
                        take_y(*lo, &mut y);
                        take_y(*hi, &mut y);
                    }
                }
                Kind::Intervals { errors } => {
                    if let Some([lo, hi]) = errors.get(i) {
                        take_y(*lo, &mut y);
                        take_y(*hi, &mut y);
                    }
                }
                _ => {}
            }
        }
    }
    (x, y)
}

/// A padded range; degenerate or empty ones are widened so plotters can draw them.
fn padded(range: [f64; 2], log: bool) -> [f64; 2] {
    let [lo, hi] = range;
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { [1.0, 10.0] } else { [0.0, 1.0] };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = if b > a { 0.05 * (b - a) } else { 0.5 };
        return [10f64.powf(a - pad), 10f64.powf(b + pad)];
    }
    if hi > lo {
        let pad = 0.04 * (hi - lo);
        [lo - pad, hi + pad]
    } else {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        [lo - pad, hi + pad]
    }
}

type DrawResult = Result<(), String>;

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> DrawResult {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let area = root
        .titled(&fig.title, ("sans-serif", 26).into_font())
        .map_err(e)?;
    let areas = area.split_evenly(fig.grid);
    for (panel, sub) in fig.panels.iter().zip(areas.iter()) {
        if !panel.blank {
            draw_panel(sub, panel)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel) -> DrawResult {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (data_x, data_y) = extent(panel);
    let [x0, x1] = panel.x_range.unwrap_or_else(|| {
        if panel.x_categories.is_empty() {
            padded(data_x, false)
        } else {
            // Half a category of room each side, so the end labels are not cut.
            [-0.5, panel.x_categories.len() as f64 - 0.5]
        }
    });
    let [y0, y1] = match panel.y_range {
        Some(r) => r,
        None if !panel.y_categories.is_empty() => [-0.5, panel.y_categories.len() as f64 - 0.5],
        None => {
            let mut r = padded(data_y, panel.log_y);
            if !panel.log_y && data_y[0] >= 0.0 && data_y[0] <= 0.1 * (data_y[1] - data_y[0]) {
                // Positive quantities near zero: start the axis at zero, as the report's do.
                r[0] = r[0].max(0.0).min(data_y[0]);
            }
            r
        }
    };
    // The y label area grows to hold the longest category (about 8 px a character at 14 px).
    let longest = |names: &[String]| names.iter().map(|n| n.chars().count()).max().unwrap_or(0);
    let y_room = 78.max(24 + 8 * longest(&panel.y_categories) as u32);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(14)
        .x_label_area_size(56)
        .y_label_area_size(y_room);
    if !panel.title.is_empty() {
        builder.caption(&panel.title, ("sans-serif", 19).into_font());
    }
    if panel.log_y {
        let chart = builder
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(e)?;
        fill_chart(chart, panel)
    } else {
        let chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
        fill_chart(chart, panel)
    }
}

/// Whether category names fit side by side along an axis `width_px` wide (about 8 px a
/// character at the tick labels' 14 px, and a gap).
pub fn categories_fit(categories: &[String], width_px: u32) -> bool {
    let text: usize = categories.iter().map(|c| 8 * c.chars().count() + 12).sum();
    text <= (width_px as usize).saturating_sub(200)
}

/// The name of category `i` at axis value `v` (empty between categories).
fn category(categories: &[String], v: f64) -> String {
    let i = v.round();
    if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < categories.len() {
        categories[i as usize].clone()
    } else {
        String::new()
    }
}

/// White blended toward `color` by `t` in [0, 1].
fn shade(color: RGBColor, t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |c: u8| (255.0 + (f64::from(c) - 255.0) * t).round() as u8;
    RGBColor(mix(color.0), mix(color.1), mix(color.2))
}

fn fill_chart<'a, DB, Y>(
    mut chart: ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let categories = &panel.x_categories;
    let x_format = |x: &f64| -> String {
        if categories.is_empty() {
            tick(*x)
        } else {
            category(categories, *x)
        }
    };
    let log_y = panel.log_y;
    let y_categories = &panel.y_categories;
    let y_format = |y: &f64| {
        if !y_categories.is_empty() {
            return category(y_categories, *y);
        }
        // A log axis gets ticks at 1..9 x 10^k; only 1, 2 and 5 are labelled.
        if log_y {
            let lead = y / 10f64.powf(y.log10().floor());
            if [1.0, 2.0, 5.0].iter().all(|d| (lead - d).abs() > 1e-6) {
                return String::new();
            }
        }
        tick(*y)
    };
    {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .x_label_formatter(&x_format)
            .y_label_formatter(&y_format)
            .axis_desc_style(("sans-serif", 17).into_font())
            .label_style(("sans-serif", 14).into_font())
            .light_line_style(RGBColor(0, 0, 0).mix(0.02));
        if log_y {
            mesh.y_labels(30);
        }
        if !categories.is_empty() {
            mesh.x_labels(categories.len().max(2) * 4 + 1);
        }
        if !y_categories.is_empty() {
            mesh.y_labels(y_categories.len().max(2) * 4 + 1);
        }
        mesh.draw().map_err(e)?;
    }
    let mut labelled = false;
    for s in &panel.series {
        let style = s.color.mix(s.opacity);
        let label = (!s.label.is_empty()).then(|| s.label.clone());
        match &s.kind {
            Kind::Line | Kind::Dashed => {
                let dashed = matches!(s.kind, Kind::Dashed);
                for (i, piece) in pieces(&s.points, panel.log_y).into_iter().enumerate() {
                    let stroke = style.stroke_width(2);
                    let annotation = if dashed {
                        chart
                            .draw_series(DashedLineSeries::new(piece, 9, 6, stroke))
                            .map_err(e)?
                    } else {
                        chart
                            .draw_series(LineSeries::new(piece, stroke))
                            .map_err(e)?
                    };
                    if i == 0 {
                        if let Some(text) = &label {
                            labelled = true;
                            let annotation = annotation.label(text.as_str());
                            if dashed {
                                annotation.legend(move |(x, y)| {
                                    DashedPathElement::new(vec![(x, y), (x + 24, y)], 6, 4, stroke)
                                });
                            } else {
                                annotation.legend(move |(x, y)| {
                                    PathElement::new(vec![(x, y), (x + 24, y)], stroke)
                                });
                            }
                        }
                    }
                }
            }
            Kind::Points => {
                let points: Vec<(f64, f64)> = pieces(&s.points, panel.log_y)
                    .into_iter()
                    .flatten()
                    .collect();
                let fill = style.filled();
                let annotation = chart
                    .draw_series(points.into_iter().map(|p| Circle::new(p, 4, fill)))
                    .map_err(e)?;
                if let Some(text) = &label {
                    labelled = true;
                    annotation
                        .label(text.as_str())
                        .legend(move |(x, y)| Circle::new((x + 12, y), 4, fill));
                }
            }
            Kind::Bars { half_width, errors } => {
                let fill = style.filled();
                let base = if panel.log_y { f64::MIN_POSITIVE } else { 0.0 };
                let bars: Vec<_> = s
                    .points
                    .iter()
                    .filter(|(x, y)| x.is_finite() && y.is_finite())
                    .map(|&(x, y)| {
                        Rectangle::new([(x - half_width, base), (x + half_width, y)], fill)
                    })
                    .collect();
                let annotation = chart.draw_series(bars).map_err(e)?;
                if let Some(text) = &label {
                    labelled = true;
                    annotation.label(text.as_str()).legend(move |(x, y)| {
                        Rectangle::new([(x + 4, y - 6), (x + 20, y + 6)], fill)
                    });
                }
                draw_intervals(
                    &mut chart,
                    &s.points,
                    errors,
                    BLACK.mix(0.8).stroke_width(2),
                )?;
            }
            Kind::Intervals { errors } => {
                let fill = style.filled();
                let annotation = chart
                    .draw_series(
                        s.points
                            .iter()
                            .filter(|(x, y)| x.is_finite() && y.is_finite())
                            .map(|&p| Circle::new(p, 4, fill)),
                    )
                    .map_err(e)?;
                if let Some(text) = &label {
                    labelled = true;
                    annotation
                        .label(text.as_str())
                        .legend(move |(x, y)| Circle::new((x + 12, y), 4, fill));
                }
                draw_intervals(&mut chart, &s.points, errors, style.stroke_width(2))?;
            }
            Kind::Cells {
                values,
                texts,
                scale,
            } => {
                let mut cells = Vec::new();
                for (&(x, y), &v) in s.points.iter().zip(values) {
                    let fill = if v.is_finite() {
                        shade(s.color, v / scale.max(f64::MIN_POSITIVE))
                    } else {
                        RGBColor(225, 225, 225)
                    };
                    cells.push(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        fill.filled(),
                    ));
                    cells.push(Rectangle::new(
                        [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                        WHITE.stroke_width(2),
                    ));
                }
                chart.draw_series(cells).map_err(e)?;
                let mut labels = Vec::new();
                for ((&(x, y), &v), [first, second]) in s.points.iter().zip(values).zip(texts) {
                    let dark = v.is_finite() && v / scale.max(f64::MIN_POSITIVE) > 0.55;
                    let color: &RGBColor = if dark { &WHITE } else { &BLACK };
                    let style = TextStyle::from(("sans-serif", 14).into_font())
                        .color(color)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    let small = TextStyle::from(("sans-serif", 11).into_font())
                        .color(color)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    if second.is_empty() {
                        labels.push(Text::new(first.clone(), (x, y), style));
                    } else {
                        labels.push(Text::new(first.clone(), (x, y + 0.13), style));
                        labels.push(Text::new(second.clone(), (x, y - 0.17), small));
                    }
                }
                chart.draw_series(labels).map_err(e)?;
            }
        }
    }
    if labelled && panel.legend != Legend::Hidden {
        let position = match panel.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 15).into_font())
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

fn draw_intervals<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    points: &[(f64, f64)],
    errors: &[[f64; 2]],
    style: ShapeStyle,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    // Drawn as paths (a stem and two caps) rather than plotters' ErrorBar, which needs a
    // feature the workspace does not enable.
    let span = chart.x_range();
    let cap = 0.012 * (span.end - span.start).abs();
    let mut paths = Vec::new();
    for (&(x, y), &[lo, hi]) in points.iter().zip(errors) {
        if !(x.is_finite() && y.is_finite() && lo.is_finite() && hi.is_finite()) {
            continue;
        }
        paths.push(PathElement::new(vec![(x, lo), (x, hi)], style));
        paths.push(PathElement::new(vec![(x - cap, lo), (x + cap, lo)], style));
        paths.push(PathElement::new(vec![(x - cap, hi), (x + cap, hi)], style));
    }
    chart
        .draw_series(paths)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Draws `fig` as `dir/<stem>.png` and `dir/<stem>.svg` (each atomically) and returns the
/// two paths.
pub fn render(fig: &Figure, dir: &Path) -> Result<[PathBuf; 2]> {
    let png = dir.join(format!("{}.png", fig.stem));
    let svg = dir.join(format!("{}.svg", fig.stem));
    // The bitmap backend picks its encoder from the extension, so the temporary keeps ".png".
    let tmp_png = temporary_sibling(&png, "png");
    let drawn = {
        let root = BitMapBackend::new(&tmp_png, fig.size_px).into_drawing_area();
        draw_figure(root, fig)
    };
    if let Err(message) = drawn {
        let _ = std::fs::remove_file(&tmp_png);
        return Err(Error::Internal(format!(
            "cannot draw {}: {message}",
            png.display()
        )));
    }
    commit(&tmp_png, &png)?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, fig.size_px).into_drawing_area();
        draw_figure(root, fig)
            .map_err(|m| Error::Internal(format!("cannot draw {}: {m}", svg.display())))?;
    }
    crate::files::write_atomic(&svg, text.as_bytes())?;
    Ok([png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_compact() {
        assert_eq!(tick(150.0), "150");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(1.0e-7), "1.00e-7");
        assert_eq!(tick(0.1 + 0.2), "0.3");
        assert_eq!(tick(240_000.0), "240000");
    }

    #[test]
    fn lines_break_at_gaps_and_log_axes_drop_non_positive_values() {
        let p = [
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 2.0),
            (3.0, -1.0),
            (4.0, 3.0),
        ];
        assert_eq!(pieces(&p, false).len(), 2);
        assert_eq!(pieces(&p, true).len(), 3);
        assert_eq!(padded([2.0, 2.0], false), [1.8, 2.2]);
        assert_eq!(
            padded([f64::INFINITY, f64::NEG_INFINITY], true),
            [1.0, 10.0]
        );
    }
}
