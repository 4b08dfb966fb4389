//! Figures of any study from its tables: each metric against each parameter (lines through
//! the levels of a grid, scatter for sampled designs), bar charts of the Sobol, Morris or
//! polynomial chaos indices with their confidence intervals, the matrix of the second-order
//! indices, a surrogate's leave-one-out predictions against the simulated values, and, when
//! the study kept trajectories, a few runs' error and fall rate against altitude.
//!
//! Only `runs.parquet` is read whole; trajectories are read for the first few runs only, so
//! a study of millions of runs reports in seconds. Scatter plots show at most
//! [`MAX_SCATTER_POINTS`] runs (every k-th, in run order) so the SVGs stay small.

use crate::campaign_figures::Entry;
use crate::load::Finished;
use crate::plot::{color, Figure, Legend, Panel, Series};
use polars::prelude::*;
use std::collections::BTreeMap;
use sweep::error::Result;
use sweep::indices::columns;
use sweep::study::SamplerKind;

/// Most runs drawn in one scatter plot.
pub const MAX_SCATTER_POINTS: usize = 5_000;

/// Most lines in a grid plot before the other factors are summarised (mean and range).
pub const MAX_GRID_LINES: usize = 8;

/// Most runs whose trajectories are drawn.
pub const MAX_TRAJECTORY_RUNS: usize = 8;

/// Columns of `runs.parquet` that are neither parameters nor metrics.
const FIXED_COLUMNS: [&str; 7] = [
    "run_id",
    "status",
    "error",
    "seed",
    "motion",
    "steps",
    "rhs_evaluations",
];

/// One parameter's values per run: numbers, or the index of a text value in `categories`.
#[derive(Debug, Clone)]
pub struct ParameterColumn {
    /// Dotted path.
    pub path: String,
    /// x per run (NaN when missing).
    pub x: Vec<f64>,
    /// Names of x = 0, 1, ... for text parameters (file names shortened to their stem).
    pub categories: Vec<String>,
}

/// The parameter columns of a finished study, in study order.
fn parameter_columns(f: &Finished) -> Vec<ParameterColumn> {
    f.file
        .parameters
        .iter()
        .filter_map(|p| {
            if let Some(numbers) = f.number_column(&p.path) {
                return Some(ParameterColumn {
                    path: p.path.clone(),
                    x: numbers.iter().map(|v| v.unwrap_or(f64::NAN)).collect(),
                    categories: Vec::new(),
                });
            }
            let text = f.text_column(&p.path)?;
            let mut names: Vec<String> = Vec::new();
            let x = text
                .iter()
                .map(|v| match v {
                    Some(s) => {
                        let i = names.iter().position(|n| n == s).unwrap_or_else(|| {
                            names.push(s.clone());
                            names.len() - 1
                        });
                        i as f64
                    }
                    None => f64::NAN,
                })
                .collect();
            let categories = names
                .iter()
                .map(|n| {
                    std::path::Path::new(n)
                        .file_stem()
                        .map_or(n.clone(), |s| s.to_string_lossy().into_owned())
                })
                .collect();
            Some(ParameterColumn {
                path: p.path.clone(),
                x,
                categories,
            })
        })
        .collect()
}

/// The metric columns of `runs.parquet` (every numeric column that is neither fixed nor a
/// parameter), in table order.
pub fn metric_names(f: &Finished) -> Vec<String> {
    let params: Vec<&str> = f.file.parameters.iter().map(|p| p.path.as_str()).collect();
    f.runs
        .get_column_names()
        .into_iter()
        .map(|c| c.to_string())
        .filter(|c| !FIXED_COLUMNS.contains(&c.as_str()) && !params.contains(&c.as_str()))
        .filter(|c| {
            f.runs
                .column(c)
                .is_ok_and(|col| col.dtype().is_primitive_numeric())
        })
        .collect()
}

/// A file-name-safe version of a path or metric name.
pub fn slug(text: &str) -> String {
    let s: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect();
    s.trim_matches('-').to_string()
}

/// The sampler the manifest records.
fn sampler_of(f: &Finished) -> Option<SamplerKind> {
    use SamplerKind::*;
    [Single, List, Grid, Random, Lhs, Sobol, Morris]
        .into_iter()
        .find(|s| s.name() == f.manifest.sampler)
}

/// The key of a run's other parameters (for grouping grid lines).
fn others_key(params: &[ParameterColumn], skip: usize, run: usize) -> String {
    params
        .iter()
        .enumerate()
        .filter(|(j, _)| *j != skip)
        .map(|(_, p)| {
            let name = p.path.rsplit('.').next().unwrap_or(&p.path);
            let v = p.x[run];
            let shown = if p.categories.is_empty() {
                crate::plot::tick(v)
            } else {
                p.categories
                    .get(v as usize)
                    .cloned()
                    .unwrap_or_else(|| "?".into())
            };
            format!("{name} = {shown}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Metric `m` against parameter `j`.
fn metric_vs_parameter(
    params: &[ParameterColumn],
    j: usize,
    metric: &str,
    y: &[f64],
    grid: bool,
) -> Option<Entry> {
    let p = &params[j];
    let runs: Vec<usize> = (0..y.len())
        .filter(|&i| y[i].is_finite() && p.x[i].is_finite())
        .collect();
    if runs.is_empty() {
        return None;
    }
    let mut series = Vec::new();
    let mut note = String::new();
    if grid {
        let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for &i in &runs {
            groups.entry(others_key(params, j, i)).or_default().push(i);
        }
        if groups.len() <= MAX_GRID_LINES {
            for (k, (label, members)) in groups.iter().enumerate() {
                let mut pts: Vec<(f64, f64)> = members.iter().map(|&i| (p.x[i], y[i])).collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let mut s = Series::line(label.clone(), color(k), pts.clone());
                if groups.len() == 1 {
                    s.label.clear();
                }
                series.push(s);
                series.push(Series::points("", color(k), pts));
            }
        } else {
            // Too many combinations of the other factors for one line each: the mean over
            // them at each level, with their range, over every run faintly.
            let mut levels: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
            let mut xs: BTreeMap<i64, f64> = BTreeMap::new();
            for &i in &runs {
                let key = (p.x[i] * 1e9).round() as i64;
                levels.entry(key).or_default().push(y[i]);
                xs.insert(key, p.x[i]);
            }
            series.push(
                Series::points(
                    "every run",
                    color(6),
                    runs.iter().map(|&i| (p.x[i], y[i])).collect(),
                )
                .faint(0.25),
            );
            let mut mean_points = Vec::new();
            let mut ranges = Vec::new();
            for (key, values) in &levels {
                let m = values.iter().sum::<f64>() / values.len() as f64;
                let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                mean_points.push((xs[key], m));
                ranges.push([lo, hi]);
            }
            series.push(Series::line(
                "mean over the other factors",
                color(0),
                mean_points.clone(),
            ));
            series.push(Series::intervals(
                "range (min to max)",
                color(0),
                mean_points,
                ranges,
            ));
            note = format!(
                " Mean and range over the {} combinations of the other parameters.",
                groups.len()
            );
        }
    } else {
        let stride = runs.len().div_ceil(MAX_SCATTER_POINTS).max(1);
        let shown: Vec<(f64, f64)> = runs
            .iter()
            .step_by(stride)
            .map(|&i| (p.x[i], y[i]))
            .collect();
        if stride > 1 {
            note = format!(
                " One run in {stride} is drawn ({} of {}), in run order.",
                runs.len().div_ceil(stride),
                runs.len()
            );
        }
        series.push(
            Series::points("", color(0), shown).faint(if runs.len() > 500 { 0.35 } else { 0.8 }),
        );
    }
    Some(Entry {
        figure: Figure::single(
            format!("metric-{}-vs-{}", slug(metric), slug(&p.path)),
            format!("{metric} vs {}", p.path),
            Panel {
                x_label: p.path.clone(),
                y_label: metric.to_string(),
                x_categories: p.categories.clone(),
                series,
                legend: Legend::UpperRight,
                ..Panel::default()
            },
        ),
        report_figure: String::new(),
        caption: format!(
            "{} of {} runs with a value.{note}",
            if grid {
                "Lines through the grid levels"
            } else {
                "One point per run"
            },
            runs.len()
        ),
    })
}

/// One metric against another, a point per run, coloured by the run's motion (the study's
/// `report_pairs`): the picture of a trade-off between two behaviours.
fn metric_pair(f: &Finished, x_name: &str, y_name: &str) -> Option<Entry> {
    let column = |name: &str| -> Vec<f64> {
        f.number_column(name)
            .unwrap_or_default()
            .iter()
            .map(|v| v.unwrap_or(f64::NAN))
            .collect()
    };
    let (x, y) = (column(x_name), column(y_name));
    let motion = f.text_column("motion").unwrap_or_default();
    let runs: Vec<usize> = (0..x.len().min(y.len()))
        .filter(|&i| x[i].is_finite() && y[i].is_finite())
        .collect();
    if runs.is_empty() {
        return None;
    }
    let stride = runs.len().div_ceil(MAX_SCATTER_POINTS).max(1);
    let mut by_motion: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for &i in runs.iter().step_by(stride) {
        let kind = motion
            .get(i)
            .cloned()
            .flatten()
            .unwrap_or_else(|| "-".into());
        by_motion.entry(kind).or_default().push((x[i], y[i]));
    }
    let kinds = ["steady", "planar", "coning", "glide", "tumbling", "-"];
    let series = by_motion
        .into_iter()
        .map(|(kind, points)| {
            let k = kinds.iter().position(|n| *n == kind).unwrap_or(kinds.len());
            let label = format!("{kind} ({})", points.len());
            Series::points(label, color(k), points).faint(if runs.len() > 500 { 0.5 } else { 0.85 })
        })
        .collect();
    let note = if stride > 1 {
        format!(" One run in {stride} is drawn, in run order.")
    } else {
        String::new()
    };
    Some(Entry {
        figure: Figure::single(
            format!("pair-{}-vs-{}", slug(y_name), slug(x_name)),
            format!("{y_name} vs {x_name}"),
            Panel {
                x_label: x_name.to_string(),
                y_label: y_name.to_string(),
                series,
                legend: Legend::UpperRight,
                ..Panel::default()
            },
        ),
        report_figure: String::new(),
        caption: format!(
            "One point per run with both values ({} runs), coloured by the motion column.{note}",
            runs.len()
        ),
    })
}

/// A text column of a table, "" where null.
fn text_column(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    Ok(df
        .column(name)?
        .str()?
        .iter()
        .map(|v| v.unwrap_or("").to_string())
        .collect())
}

/// A text column that may be absent (None per row then).
fn optional_text_column(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>> {
    match df.column(name) {
        Ok(c) => Ok(c.str()?.iter().map(|v| v.map(str::to_string)).collect()),
        Err(_) => Ok(vec![None; df.height()]),
    }
}

/// A number column, NaN where null.
fn number_column(df: &DataFrame, name: &str) -> Result<Vec<f64>> {
    Ok(df
        .column(name)?
        .cast(&DataType::Float64)?
        .f64()?
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

/// The metrics of an index table, in table order.
fn metric_order(metrics: &[String]) -> Vec<String> {
    let mut order: Vec<String> = Vec::new();
    for m in metrics {
        if !order.contains(m) {
            order.push(m.clone());
        }
    }
    order
}

/// The warnings of the index table that are about `metric`.
fn warnings_about<'a>(f: &'a Finished, metric: &str) -> Vec<&'a str> {
    let prefix = format!("{metric}: ");
    f.sensitivity_warnings
        .iter()
        .filter(|w| w.starts_with(&prefix))
        .map(String::as_str)
        .collect()
}

/// The figures of the sensitivity indices, per metric: bars of S1 and ST (or Morris's mu* and
/// sigma) with their intervals; with pairs, the matrix of S2; for a surrogate, its
/// leave-one-out predictions against the simulated values.
fn sensitivity_figures(f: &Finished) -> Result<Vec<Entry>> {
    let Some(df) = &f.sensitivity else {
        return Ok(Vec::new());
    };
    let metrics = text_column(df, columns::METRIC)?;
    let parameters = text_column(df, columns::PARAMETER)?;
    let second = optional_text_column(df, columns::PARAMETER_2)?;
    let sobol = df.column(columns::S1).is_ok();
    let pce = df.column(columns::METHOD).is_ok();
    let loo = match df.column(columns::LOO_ERROR) {
        Ok(_) => number_column(df, columns::LOO_ERROR)?,
        Err(_) => vec![f64::NAN; df.height()],
    };
    let (a, a_conf, b, b_conf, names) = if sobol {
        (
            number_column(df, columns::S1)?,
            number_column(df, columns::S1_CONF)?,
            number_column(df, columns::ST)?,
            number_column(df, columns::ST_CONF)?,
            ["S1 (first order)", "ST (total)"],
        )
    } else {
        let sigma = number_column(df, columns::SIGMA)?;
        let none = vec![f64::NAN; sigma.len()];
        (
            number_column(df, columns::MU_STAR)?,
            number_column(df, columns::MU_STAR_CONF)?,
            sigma,
            none,
            ["mu* (mean |elementary effect|)", "sigma (spread)"],
        )
    };
    let pairs = if second.iter().any(Option::is_some) {
        Some((
            number_column(df, columns::S2)?,
            number_column(df, columns::S2_CONF)?,
        ))
    } else {
        None
    };
    let level = f.file.study.conf_level;
    let method = if pce {
        "Polynomial chaos"
    } else if sobol {
        "Sobol"
    } else {
        "Morris"
    };
    let mut out = Vec::new();
    for m in metric_order(&metrics) {
        let rows: Vec<usize> = (0..metrics.len())
            .filter(|&i| metrics[i] == m && second[i].is_none())
            .collect();
        let paths: Vec<&str> = rows.iter().map(|&i| parameters[i].as_str()).collect();
        let categories = sweep::summary::short_labels(&paths);
        // Names too long to stand side by side are numbered, the numbers listed in the caption.
        let numbered = !crate::plot::categories_fit(&categories, 1000);
        let key: String = categories
            .iter()
            .enumerate()
            .map(|(k, c)| format!("{} = {c}", k + 1))
            .collect::<Vec<_>>()
            .join(", ");
        let interval = |v: &[f64], c: &[f64], i: usize| [v[i] - c[i], v[i] + c[i]];
        let first: Vec<(f64, f64)> = rows
            .iter()
            .enumerate()
            .map(|(k, &i)| (k as f64 - 0.2, a[i]))
            .collect();
        let other: Vec<(f64, f64)> = rows
            .iter()
            .enumerate()
            .map(|(k, &i)| (k as f64 + 0.2, b[i]))
            .collect();
        let first_ci = rows.iter().map(|&i| interval(&a, &a_conf, i)).collect();
        let other_ci = rows.iter().map(|&i| interval(&b, &b_conf, i)).collect();
        let warnings = warnings_about(f, &m);
        let fit = rows.first().map(|&i| loo[i]).filter(|v| v.is_finite());
        let mut caption = format!(
            "Black bars: {:.0} % bootstrap confidence intervals ({} resamples){}.",
            100.0 * level,
            f.file.study.num_resamples,
            if sobol { "" } else { "; Morris mu* only" }
        );
        if let Some(e) = fit {
            caption += &format!(
                " From a polynomial chaos expansion whose leave-one-out error is {e:.4} (1 - Q^2); the intervals are those of its coefficients given its terms."
            );
        }
        if numbered {
            caption += &format!(" Parameters: {key}.");
        }
        for w in &warnings {
            caption += &format!(" **Warning**: {w}");
        }
        let x_categories = if numbered {
            (1..=categories.len()).map(|k| k.to_string()).collect()
        } else {
            categories.clone()
        };
        out.push(Entry {
            figure: Figure::single(
                format!("sensitivity-{}", slug(&m)),
                format!("{method} indices of {m}"),
                Panel {
                    x_label: if numbered {
                        "parameter (numbered in the caption)".into()
                    } else {
                        "parameter".into()
                    },
                    y_label: if sobol {
                        "index (fraction of the variance)".into()
                    } else {
                        format!("elementary effect ({m} per unit of the scaled range)")
                    },
                    x_categories,
                    x_range: Some([-0.6, rows.len() as f64 - 0.4]),
                    series: vec![
                        Series::bars(names[0], color(0), 0.18, first, first_ci),
                        Series::bars(names[1], color(1), 0.18, other, other_ci),
                    ],
                    legend: Legend::UpperRight,
                    ..Panel::default()
                },
            ),
            report_figure: String::new(),
            caption,
        });
        if let Some((s2, s2_conf)) = &pairs {
            out.extend(interaction_matrix(
                &m,
                method,
                &categories,
                &paths,
                (0..metrics.len())
                    .filter(|&i| metrics[i] == m)
                    .filter_map(|i| {
                        Some((
                            parameters[i].as_str(),
                            second[i].as_deref()?,
                            s2[i],
                            s2_conf[i],
                        ))
                    }),
                level,
                &warnings,
            ));
        }
        if let Some(pce) = &f.pce {
            out.extend(loo_scatter(pce, &m, fit, &warnings)?);
        }
    }
    Ok(out)
}

/// The matrix of a metric's second-order indices: cell (i, j) holds S2_ij and its interval's
/// half-width, shaded by S2 (the same value in both triangles; the diagonal is blank).
fn interaction_matrix<'a>(
    metric: &str,
    method: &str,
    labels: &[String],
    paths: &[&str],
    pairs: impl Iterator<Item = (&'a str, &'a str, f64, f64)>,
    level: f64,
    warnings: &[&str],
) -> Option<Entry> {
    let d = paths.len();
    let at = |p: &str| paths.iter().position(|q| *q == p);
    let mut points = Vec::new();
    let mut values = Vec::new();
    let mut texts = Vec::new();
    let mut largest: f64 = 0.0;
    let mut count = 0;
    for (p, q, s2, conf) in pairs {
        let (Some(i), Some(j)) = (at(p), at(q)) else {
            continue;
        };
        count += 1;
        largest = largest.max(s2.max(0.0));
        let text = [
            if s2.is_finite() {
                format!("{s2:.3}")
            } else {
                "-".into()
            },
            if conf.is_finite() {
                format!("\u{b1}{conf:.3}")
            } else {
                String::new()
            },
        ];
        // Row i from the top: y = d - 1 - i.
        for (x, y) in [(j, i), (i, j)] {
            points.push((x as f64, (d - 1 - y) as f64));
            values.push(s2);
            texts.push(text.clone());
        }
    }
    if count == 0 {
        return None;
    }
    // The diagonal (no pair) in grey.
    for i in 0..d {
        points.push((i as f64, (d - 1 - i) as f64));
        values.push(f64::NAN);
        texts.push([String::new(), String::new()]);
    }
    // Rows are named in full ("1 cm_scale"), columns by their number.
    let mut y_labels: Vec<String> = labels
        .iter()
        .enumerate()
        .map(|(k, l)| format!("{} {l}", k + 1))
        .collect();
    y_labels.reverse();
    let side = (160 + 90 * d as u32).clamp(700, 1500);
    let mut caption = format!(
        "S2 of each pair with the half-width of its {:.0} % bootstrap interval; darker is larger (the darkest, {largest:.3}, is the largest S2). A negative S2 is estimation noise around 0.",
        100.0 * level
    );
    for w in warnings {
        caption += &format!(" **Warning**: {w}");
    }
    Some(Entry {
        figure: Figure {
            stem: format!("interactions-{}", slug(metric)),
            title: format!("{method} second-order indices of {metric}"),
            panels: vec![Panel {
                x_categories: (1..=d).map(|k| k.to_string()).collect(),
                y_categories: y_labels,
                series: vec![Series::cells(
                    "",
                    color(0),
                    points,
                    values,
                    texts,
                    largest.max(0.01),
                )],
                legend: Legend::Hidden,
                ..Panel::default()
            }],
            grid: (1, 1),
            size_px: (side + 200, side),
        },
        report_figure: String::new(),
        caption,
    })
}

/// A surrogate's leave-one-out predictions of `metric` against the simulated values
/// (`pce.parquet`), with the line of perfect prediction.
fn loo_scatter(
    pce: &DataFrame,
    metric: &str,
    loo_error: Option<f64>,
    warnings: &[&str],
) -> Result<Option<Entry>> {
    let loo_name = format!("{}{metric}", sweep::pce_indices::LOO_PREFIX);
    if pce.column(metric).is_err() || pce.column(&loo_name).is_err() {
        return Ok(None);
    }
    let simulated = number_column(pce, metric)?;
    let predicted = number_column(pce, &loo_name)?;
    let runs: Vec<usize> = (0..simulated.len())
        .filter(|&i| simulated[i].is_finite() && predicted[i].is_finite())
        .collect();
    if runs.is_empty() {
        return Ok(None);
    }
    let stride = runs.len().div_ceil(MAX_SCATTER_POINTS).max(1);
    let shown: Vec<(f64, f64)> = runs
        .iter()
        .step_by(stride)
        .map(|&i| (simulated[i], predicted[i]))
        .collect();
    let lo = runs
        .iter()
        .map(|&i| simulated[i].min(predicted[i]))
        .fold(f64::INFINITY, f64::min);
    let hi = runs
        .iter()
        .map(|&i| simulated[i].max(predicted[i]))
        .fold(f64::NEG_INFINITY, f64::max);
    let mut caption = format!(
        "Each run's value predicted by the expansion fitted without it (leave-one-out), against the simulated value; {} runs{}.",
        runs.len(),
        loo_error.map_or(String::new(), |e| format!(
            ", leave-one-out error {e:.4} (Q^2 = {:.4})",
            1.0 - e
        ))
    );
    if stride > 1 {
        caption += &format!(" One run in {stride} is drawn.");
    }
    for w in warnings {
        caption += &format!(" **Warning**: {w}");
    }
    Ok(Some(Entry {
        figure: Figure::single(
            format!("pce-{}", slug(metric)),
            format!("Polynomial chaos of {metric}: leave-one-out predicted vs simulated"),
            Panel {
                x_label: format!("simulated {metric}"),
                y_label: format!("predicted {metric} (leave-one-out)"),
                series: vec![
                    Series::points("runs", color(0), shown).faint(if runs.len() > 500 {
                        0.4
                    } else {
                        0.8
                    }),
                    Series::dashed("perfect prediction", color(7), vec![(lo, lo), (hi, hi)]),
                ],
                legend: Legend::UpperLeft,
                ..Panel::default()
            },
        ),
        report_figure: String::new(),
        caption,
    }))
}

/// Error and fall rate against altitude for the first few runs that kept a trajectory.
fn trajectory_figure(f: &Finished, ok_ids: &[u64]) -> Result<Option<Entry>> {
    if f.trajectories_path.is_none() || ok_ids.is_empty() {
        return Ok(None);
    }
    let ids: Vec<u64> = ok_ids.iter().copied().take(MAX_TRAJECTORY_RUNS).collect();
    let runs = f.some_trajectories(&ids, &["h_ft", "err_x_fps", "err_y_fps", "vel_z_fps"])?;
    if runs.is_empty() {
        return Ok(None);
    }
    let mut error = Vec::new();
    let mut fall = Vec::new();
    for (k, (id, rows)) in runs.iter().enumerate() {
        error.push(Series::line(
            format!("run {id}"),
            color(k),
            rows.iter()
                .map(|r| (r[1].hypot(r[2]), r[0] / 1000.0))
                .collect(),
        ));
        fall.push(Series::line(
            format!("run {id}"),
            color(k),
            rows.iter().map(|r| (r[3].abs(), r[0] / 1000.0)).collect(),
        ));
    }
    Ok(Some(Entry {
        figure: Figure {
            stem: "trajectories".into(),
            title: format!("The first {} runs", runs.len()),
            panels: vec![
                Panel {
                    title: "Horizontal wind-sensing error".into(),
                    x_label: "|E| horizontal (ft/s)".into(),
                    y_label: "Altitude (1,000 ft)".into(),
                    series: error,
                    ..Panel::default()
                },
                Panel {
                    title: "Fall rate".into(),
                    x_label: "Fall rate Vz (ft/s)".into(),
                    y_label: "Altitude (1,000 ft)".into(),
                    series: fall,
                    ..Panel::default()
                },
            ],
            grid: (1, 2),
            size_px: (1500, 700),
        },
        report_figure: String::new(),
        caption: "From trajectories.parquet (only these runs are read).".into(),
    }))
}

/// Every figure of a study's metrics report.
pub fn figures(f: &Finished, ok_ids: &[u64]) -> Result<Vec<Entry>> {
    let sampler = sampler_of(f);
    let grid = sampler == Some(SamplerKind::Grid);
    let params = parameter_columns(f);
    let mut out = Vec::new();
    let single = sampler == Some(SamplerKind::Single) || f.runs.height() < 2;
    if !single {
        for metric in metric_names(f) {
            let y: Vec<f64> = f
                .number_column(&metric)
                .unwrap_or_default()
                .iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect();
            for j in 0..params.len() {
                out.extend(metric_vs_parameter(&params, j, &metric, &y, grid));
            }
        }
    }
    for [x, y] in &f.file.study.report_pairs {
        out.extend(metric_pair(f, x, y));
    }
    out.extend(sensitivity_figures(f)?);
    out.extend(trajectory_figure(f, ok_ids)?);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs_are_file_names() {
        assert_eq!(
            slug("parachute.mass.cp_to_cg_ft"),
            "parachute-mass-cp_to_cg_ft"
        );
        assert_eq!(
            slug("release.transverse_rates_rad_s[0]"),
            "release-transverse_rates_rad_s-0"
        );
    }
}
