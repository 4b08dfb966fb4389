//! The corner figure of a calibration's posterior (`fit FILE --posterior`): each parameter's
//! marginal on the diagonal (a histogram of the draws over the prior's density, dashed), and
//! every pair's draws below it, each axis spanning the parameter's bounds, so what the targets
//! leave loose fills its axis and what trades off lies along a diagonal ridge. A twin's true
//! value and the calibration's best fit are marked.

use crate::plot::{self, color, Figure, Legend, Panel, Series};
use std::path::{Path, PathBuf};
use sweep::error::Result;

/// Most draws drawn in a pair's panel (evenly spaced through the draws).
const SCATTER_POINTS: usize = 2_000;
/// Histogram bins across the bounds.
const BINS: usize = 24;

/// One parameter's axis.
#[derive(Debug, Clone, PartialEq)]
pub struct CornerAxis {
    /// The label (with its unit suffix).
    pub label: String,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// A twin experiment's true value.
    pub truth: Option<f64>,
    /// The calibration's best fit.
    pub best: Option<f64>,
    /// The prior's density as (x, density) points.
    pub prior_density: Vec<(f64, f64)>,
}

/// Draws `draws` (`[draw][parameter]`) as `dir/posterior-corner.png` and `.svg`.
pub fn corner(
    dir: &Path,
    title: &str,
    axes: &[CornerAxis],
    draws: &[Vec<f64>],
) -> Result<[PathBuf; 2]> {
    let d = axes.len();
    let step = (draws.len() / SCATTER_POINTS).max(1);
    let shown: Vec<&Vec<f64>> = draws.iter().step_by(step).collect();
    let mut panels = Vec::with_capacity(d * d);
    for row in 0..d {
        for col in 0..d {
            let panel = if col > row {
                Panel {
                    blank: true,
                    ..Panel::default()
                }
            } else if col == row {
                marginal(&axes[row], draws.iter().map(|x| x[row]), row + 1 == d)
            } else {
                pair(
                    &axes[col],
                    &axes[row],
                    &shown,
                    col,
                    row,
                    row + 1 == d,
                    col == 0,
                )
            };
            panels.push(panel);
        }
    }
    let side = (230 * d as u32 + 120).clamp(600, 2_400);
    plot::render(
        &Figure {
            stem: "posterior-corner".into(),
            title: title.into(),
            panels,
            grid: (d, d),
            size_px: (side, side),
        },
        dir,
    )
}

fn marginal(axis: &CornerAxis, values: impl Iterator<Item = f64>, bottom: bool) -> Panel {
    let width = (axis.high - axis.low) / BINS as f64;
    let mut counts = [0usize; BINS];
    let mut n = 0usize;
    for v in values {
        if v.is_finite() {
            let bin = (((v - axis.low) / width) as usize).min(BINS - 1);
            counts[bin] += 1;
            n += 1;
        }
    }
    let bars: Vec<(f64, f64)> = counts
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                axis.low + (i as f64 + 0.5) * width,
                *c as f64 / (n.max(1) as f64 * width),
            )
        })
        .collect();
    let top = bars.iter().map(|b| b.1).fold(0.0, f64::max);
    let mut series = vec![
        Series::bars("", color(0), 0.45 * width, bars, Vec::new()).faint(0.7),
        Series::dashed("prior", color(6), axis.prior_density.clone()),
    ];
    if let Some(t) = axis.truth {
        series.push(Series::line("truth", color(7), vec![(t, 0.0), (t, top)]));
    }
    if let Some(b) = axis.best {
        series.push(Series::dashed(
            "best fit",
            color(1),
            vec![(b, 0.0), (b, top)],
        ));
    }
    Panel {
        title: axis.label.clone(),
        x_label: if bottom {
            axis.label.clone()
        } else {
            String::new()
        },
        y_label: String::new(),
        x_range: Some([axis.low, axis.high]),
        series,
        legend: Legend::Hidden,
        ..Panel::default()
    }
}

fn pair(
    x: &CornerAxis,
    y: &CornerAxis,
    shown: &[&Vec<f64>],
    i: usize,
    j: usize,
    bottom: bool,
    left: bool,
) -> Panel {
    let mut series =
        vec![
            Series::points("", color(0), shown.iter().map(|p| (p[i], p[j])).collect()).faint(0.15),
        ];
    if let (Some(a), Some(b)) = (x.truth, y.truth) {
        series.push(Series::points("truth", color(7), vec![(a, b)]));
    }
    if let (Some(a), Some(b)) = (x.best, y.best) {
        series.push(Series::points("best fit", color(1), vec![(a, b)]));
    }
    Panel {
        x_label: if bottom {
            x.label.clone()
        } else {
            String::new()
        },
        y_label: if left { y.label.clone() } else { String::new() },
        x_range: Some([x.low, x.high]),
        y_range: Some([y.low, y.high]),
        series,
        legend: Legend::Hidden,
        ..Panel::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_figure_is_drawn_for_every_pair() {
        let dir = tempfile::tempdir().unwrap();
        let axes: Vec<CornerAxis> = (0..3)
            .map(|i| CornerAxis {
                label: format!("p{i}_ft"),
                low: 0.0,
                high: 1.0,
                truth: Some(0.5),
                best: Some(0.4),
                prior_density: vec![(0.0, 1.0), (1.0, 1.0)],
            })
            .collect();
        let draws: Vec<Vec<f64>> = (0..500)
            .map(|k| {
                let t = (k as f64 * 0.618).fract();
                vec![t, 1.0 - t, (k as f64 * 0.382).fract()]
            })
            .collect();
        let [png, svg] = corner(dir.path(), "test", &axes, &draws).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
        let text = std::fs::read_to_string(&svg).unwrap();
        // Three marginals titled, and the ridge's points drawn.
        for i in 0..3 {
            assert!(text.contains(&format!("p{i}_ft")), "p{i}_ft missing");
        }
        assert!(
            text.matches("<circle").count() > 3 * 400,
            "scatter points drawn"
        );
    }
}
