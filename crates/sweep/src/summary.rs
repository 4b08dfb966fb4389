//! What a finished study found, in a few lines: printed at the end of `sweep STUDY` and
//! `sweep merge` (not with `--quiet`) and kept as `DIR/summary.json`.
//!
//! - every design: how many runs coned (`coning_period_s` defined, when it is a metric) and
//!   the failures grouped by reason (numbers in the messages masked, so "step budget: 20
//!   steps used by t = 1.5 s" and "... 31 steps ... 2.2 s" count as one reason);
//! - grid: each parameter's effect on each metric, the range of the metric's mean over the
//!   parameter's values, every other parameter averaged (the grid's main effects);
//! - random, LHS, list and single: each metric's distribution (count defined, mean, sample
//!   standard deviation, min, 5/50/95 % quantiles by linear interpolation as numpy's default,
//!   max);
//! - Sobol and Morris: the index table of `sensitivity.parquet`;
//! - then the next command.
//!
//! A shard folder gets the counts, coning and failures of its own runs only (main effects
//! and distributions need the whole design; merging computes them). Everything is computed
//! from `runs.parquet` once it is final, read a slice of row groups at a time, so memory
//! does not grow with the table, except for the quantiles: one metric column at a time,
//! 8 bytes per run (80 MB at the 10^7-run limit of a study).

use crate::dataset::{Table, RUNS};
use crate::error::{Error, IoContext, Result};
use crate::indices::columns;
use crate::output::{read_parquet, write_json_atomic, TOOL_VERSION};
use crate::plan::Shard;
use crate::study::{IndexKind, SamplerKind, Study};
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The file name inside an output folder.
pub const FILE: &str = "summary.json";

/// Rows read at a time (whole row groups of `runs.parquet`).
const SLICE_ROWS: usize = 16 * crate::output::RUNS_ROW_GROUP;
/// Most distinct values of one grid parameter whose means are kept.
const MAX_LEVELS: usize = 1_000;
/// Most distinct failure reasons kept; the rest are counted as "other reasons".
const MAX_REASONS: usize = 100;

/// The metric whose definedness says that a run coned.
const CONING_METRIC: &str = "coning_period_s";

/// What the summary needs to know about a study's table.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyShape {
    /// Study name.
    pub study: String,
    /// Its design.
    pub sampler: SamplerKind,
    /// Parameter columns: path and whether it holds text.
    pub parameters: Vec<(String, bool)>,
    /// Metric columns.
    pub metrics: Vec<String>,
    /// Which share of the runs the folder holds.
    pub shard: Shard,
    /// What `sensitivity.parquet` holds (None: the study has no indices).
    pub indices: Option<IndexKind>,
}

impl StudyShape {
    /// The shape of `study`'s tables for `shard`.
    pub fn of(study: &Study, shard: Shard) -> StudyShape {
        StudyShape {
            study: study.name().to_string(),
            sampler: study.sampler,
            parameters: study
                .parameters
                .iter()
                .map(|p| (p.path.clone(), p.is_text))
                .collect(),
            metrics: study.metrics.iter().map(|m| m.name().to_string()).collect(),
            shard,
            indices: study.index_kind(),
        }
    }
}

/// Failures that share a reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailureGroup {
    /// The reason with its numbers masked as `N`.
    pub reason: String,
    /// Runs that failed for it.
    pub runs: usize,
    /// The first of them.
    pub first_run_id: u64,
    /// That run's message as written.
    pub example: String,
}

/// A grid parameter's effect on a metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Effect {
    /// The parameter's path.
    pub parameter: String,
    /// The metric.
    pub metric: String,
    /// Values of the parameter at which the metric was defined at least once.
    pub levels: usize,
    /// Highest mean minus lowest mean over those values (None with no value defined).
    pub range: Option<f64>,
    /// The lowest mean of the metric.
    pub lowest_mean: Option<f64>,
    /// The parameter's value there.
    pub lowest_at: Option<String>,
    /// The highest mean.
    pub highest_mean: Option<f64>,
    /// The parameter's value there.
    pub highest_at: Option<String>,
}

/// A metric's distribution over the runs where it is defined.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Distribution {
    /// The metric.
    pub metric: String,
    /// Runs where it is defined (finite).
    pub count: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation (n - 1); None below two values.
    pub std: Option<f64>,
    /// Smallest value.
    pub min: Option<f64>,
    /// 5 % quantile.
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 95 % quantile.
    pub p95: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

/// One row of the index table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexRow {
    /// The metric.
    pub metric: String,
    /// The parameter.
    pub parameter: String,
    /// The second parameter of a pair row (tables with second-order indices only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameter_2: Option<String>,
    /// The values, in the order of [`IndexTable::columns`] (None: not computed, or not
    /// applicable to the row: S2 of a parameter, S1 of a pair).
    pub values: Vec<Option<f64>>,
}

/// One of the largest second-order indices of a metric.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// The metric.
    pub metric: String,
    /// The pair.
    pub parameters: [String; 2],
    /// S2.
    pub s2: f64,
    /// Its interval half-width.
    pub s2_conf: Option<f64>,
}

/// Interactions listed per metric in the summary: the largest S2.
pub const INTERACTIONS_PER_METRIC: usize = 3;

/// `sensitivity.parquet` as a table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndexTable {
    /// The value columns: `S1, S1_conf, ST, ST_conf` (Sobol), with `S2, S2_conf` for
    /// second-order tables and `loo_error` for a surrogate's; or `mu, mu_star, sigma,
    /// mu_star_conf` (Morris).
    pub columns: Vec<String>,
    /// Every metric and parameter (and pair).
    pub rows: Vec<IndexRow>,
    /// How the indices were computed, when the table says (`pce`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Tables with pairs: the [`INTERACTIONS_PER_METRIC`] largest S2 of each metric.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interactions: Vec<Interaction>,
    /// What the indices need to be read with (a poor surrogate fit, dropped or undefined
    /// runs), from the table's metadata (tables with pairs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// A shard, as the summary names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ShardRef {
    /// 0-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Tool version.
    pub version: String,
    /// Study name.
    pub study: String,
    /// Sampler name.
    pub sampler: String,
    /// The shard this folder holds (None: the whole study).
    pub shard: Option<ShardRef>,
    /// Runs in the table.
    pub runs: usize,
    /// Runs with status "ok".
    pub ok: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Runs with `coning_period_s` defined (None when it is not a metric of the study).
    pub coned: Option<usize>,
    /// Failures by reason, most frequent first.
    pub failures: Vec<FailureGroup>,
    /// Grid: each parameter's effect on each metric (metric by metric, parameters in file
    /// order).
    pub effects: Vec<Effect>,
    /// Random, LHS, list, single: each metric's distribution.
    pub distributions: Vec<Distribution>,
    /// Sobol, Morris: the indices.
    pub sensitivity: Option<IndexTable>,
    /// What was left out, and why.
    pub notes: Vec<String>,
    /// The command to run next.
    pub next: String,
}

/// Replaces every number in `message` by `N` (a number: digits, with a sign, a decimal
/// point or an exponent, not glued to a word such as `us1976` or `part-12`).
fn mask_numbers(message: &str) -> String {
    let chars: Vec<char> = message.chars().collect();
    let mut out = String::with_capacity(message.len());
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let glued = i > 0 && (chars[i - 1].is_alphanumeric() || "_-./".contains(chars[i - 1]));
        let signed = (c == '-' || c == '+')
            && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit())
            && (i == 0 || " (=[,:".contains(chars[i - 1]));
        if (c.is_ascii_digit() && !glued) || signed {
            let mut j = i + 1;
            while j < chars.len() {
                let d = chars[j];
                let exponent_sign = (d == '-' || d == '+') && matches!(chars[j - 1], 'e' | 'E');
                let decimal = d == '.' && chars.get(j + 1).is_some_and(|n| n.is_ascii_digit());
                let exponent = (d == 'e' || d == 'E')
                    && chars
                        .get(j + 1)
                        .is_some_and(|n| n.is_ascii_digit() || *n == '-' || *n == '+');
                if d.is_ascii_digit() || decimal || exponent || exponent_sign {
                    j += 1;
                } else {
                    break;
                }
            }
            if chars.get(j).is_some_and(|n| n.is_alphabetic() || *n == '_') {
                // Part of a word after all ("1962a", "3d"): keep it.
                out.extend(&chars[i..j]);
            } else {
                out.push('N');
            }
            i = j;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// An f64 as a totally ordered key (numeric order; -0 and 0 are one value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct NumberKey(i64);

impl NumberKey {
    fn of(x: f64) -> NumberKey {
        let x = if x == 0.0 { 0.0 } else { x };
        let bits = x.to_bits() as i64;
        NumberKey(if bits < 0 { bits ^ i64::MAX } else { bits })
    }
}

/// A grid parameter's value.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Missing,
    Number(NumberKey),
    Text(String),
}

/// Sum and count of a metric at one level.
#[derive(Debug, Clone, Copy, Default)]
struct MeanAccumulator {
    sum: f64,
    count: usize,
}

/// The means of every metric at each value of one grid parameter.
#[derive(Debug, Default)]
struct LevelMeans {
    levels: BTreeMap<Level, (String, Vec<MeanAccumulator>)>,
    overflowed: bool,
}

/// A column's values as f64 (None: null, non-numeric or not finite).
fn numbers(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>> {
    let column = df.column(name)?.cast(&DataType::Float64)?;
    Ok(column
        .f64()?
        .iter()
        .map(|v| v.filter(|x| x.is_finite()))
        .collect())
}

fn texts(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>> {
    let column = df.column(name)?;
    Ok(column
        .str()?
        .iter()
        .map(|v| v.map(str::to_string))
        .collect())
}

/// Linear-interpolation quantile of sorted `values` (numpy's default, R's type 7).
fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let below = h.floor() as usize;
    let above = (below + 1).min(sorted.len() - 1);
    Some(sorted[below] + (h - below as f64) * (sorted[above] - sorted[below]))
}

/// Hands `columns` of `table` to `each`, `rows` rows at a time in run_id order, until it
/// returns `false` (so a scan that stops early never decodes the rest).
fn each_batch(
    table: &Table,
    columns: &[&str],
    rows: usize,
    mut each: impl FnMut(DataFrame) -> Result<bool>,
) -> Result<()> {
    for batch in table.batches(Some(columns), rows) {
        if !each(batch?)? {
            break;
        }
    }
    Ok(())
}

/// The distribution of one metric (reads that column only).
fn distribution(runs: &Table, metric: &str, slice_rows: usize) -> Result<Distribution> {
    let mut values: Vec<f64> = Vec::new();
    each_batch(runs, &[metric], slice_rows, |df| {
        values.extend(numbers(&df, metric)?.into_iter().flatten());
        Ok(true)
    })?;
    // Welford's update, in run_id order: stable, and the same bits on every machine.
    let (mut mean, mut m2) = (0.0f64, 0.0f64);
    for (k, x) in values.iter().enumerate() {
        let delta = x - mean;
        mean += delta / (k + 1) as f64;
        m2 += delta * (x - mean);
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Ok(Distribution {
        metric: metric.to_string(),
        count: n,
        mean: (n > 0).then_some(mean),
        std: (n > 1).then(|| (m2 / (n - 1) as f64).sqrt()),
        min: values.first().copied(),
        p5: quantile(&values, 0.05),
        p50: quantile(&values, 0.50),
        p95: quantile(&values, 0.95),
        max: values.last().copied(),
    })
}

fn shell_word(text: &str) -> String {
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:+,".contains(c))
    {
        text.to_string()
    } else {
        format!("'{}'", text.replace('\'', r"'\''"))
    }
}

/// Summarises the finished folder `dir` (its `runs.parquet`, and `sensitivity.parquet` for
/// Sobol and Morris).
pub fn summarise(shape: &StudyShape, dir: &Path) -> Result<Summary> {
    summarise_in_slices(shape, dir, SLICE_ROWS)
}

/// [`summarise`], reading `slice_rows` rows at a time.
fn summarise_in_slices(shape: &StudyShape, dir: &Path, slice_rows: usize) -> Result<Summary> {
    let runs_table = Table::open(dir, RUNS)?;
    let whole = shape.shard.count == 1;
    let grid = whole && shape.sampler == SamplerKind::Grid;
    let coning = shape.metrics.iter().any(|m| m == CONING_METRIC);
    let mut columns: Vec<&str> = vec!["run_id", "status", "error"];
    if coning {
        columns.push(CONING_METRIC);
    }
    if grid {
        columns.extend(shape.parameters.iter().map(|(p, _)| p.as_str()));
        columns.extend(shape.metrics.iter().map(String::as_str));
    }
    let mut seen = std::collections::HashSet::new();
    columns.retain(|c| seen.insert(*c));
    let (mut runs, mut ok, mut coned) = (0usize, 0usize, 0usize);
    let mut reasons: BTreeMap<String, FailureGroup> = BTreeMap::new();
    let mut other_reasons: Option<FailureGroup> = None;
    let mut means: Vec<LevelMeans> = shape
        .parameters
        .iter()
        .map(|_| LevelMeans::default())
        .collect();
    each_batch(&runs_table, &columns, slice_rows, |df| {
        let ids = df.column("run_id")?.cast(&DataType::UInt64)?;
        let ids: Vec<Option<u64>> = ids.u64()?.iter().collect();
        let status = texts(&df, "status")?;
        let errors = texts(&df, "error")?;
        runs += df.height();
        for (i, s) in status.iter().enumerate() {
            if s.as_deref() == Some("ok") {
                ok += 1;
                continue;
            }
            let example = errors[i]
                .clone()
                .unwrap_or_else(|| "(no reason given)".into());
            let reason = mask_numbers(&example);
            let run_id = ids[i].unwrap_or(0);
            if let Some(group) = reasons.get_mut(&reason) {
                group.runs += 1;
            } else if reasons.len() < MAX_REASONS {
                reasons.insert(
                    reason.clone(),
                    FailureGroup {
                        reason,
                        runs: 1,
                        first_run_id: run_id,
                        example,
                    },
                );
            } else {
                other_reasons
                    .get_or_insert_with(|| FailureGroup {
                        reason: "other reasons".into(),
                        runs: 0,
                        first_run_id: run_id,
                        example,
                    })
                    .runs += 1;
            }
        }
        if coning {
            coned += numbers(&df, CONING_METRIC)?.iter().flatten().count();
        }
        if grid {
            let metric_values: Vec<Vec<Option<f64>>> = shape
                .metrics
                .iter()
                .map(|m| numbers(&df, m))
                .collect::<Result<_>>()?;
            for ((path, is_text), acc) in shape.parameters.iter().zip(&mut means) {
                let levels: Vec<(Level, String)> = if *is_text {
                    texts(&df, path)?
                        .into_iter()
                        .map(|v| match v {
                            Some(t) => (Level::Text(t.clone()), t),
                            None => (Level::Missing, "(none)".into()),
                        })
                        .collect()
                } else {
                    numbers(&df, path)?
                        .into_iter()
                        .map(|v| match v {
                            Some(x) => (Level::Number(NumberKey::of(x)), format!("{x}")),
                            None => (Level::Missing, "(none)".into()),
                        })
                        .collect()
                };
                for (row, (level, shown)) in levels.into_iter().enumerate() {
                    if acc.overflowed {
                        break;
                    }
                    if !acc.levels.contains_key(&level) && acc.levels.len() >= MAX_LEVELS {
                        acc.overflowed = true;
                        break;
                    }
                    let entry = acc.levels.entry(level).or_insert_with(|| {
                        (shown, vec![MeanAccumulator::default(); shape.metrics.len()])
                    });
                    for (m, values) in metric_values.iter().enumerate() {
                        if let Some(x) = values[row] {
                            entry.1[m].sum += x;
                            entry.1[m].count += 1;
                        }
                    }
                }
            }
        }
        Ok(true)
    })?;

    let mut failures: Vec<FailureGroup> = reasons.into_values().collect();
    failures.sort_by(|a, b| {
        b.runs
            .cmp(&a.runs)
            .then(a.first_run_id.cmp(&b.first_run_id))
    });
    failures.extend(other_reasons);

    let mut notes = Vec::new();
    let mut effects = Vec::new();
    if grid {
        for (m, metric) in shape.metrics.iter().enumerate() {
            for ((path, _), acc) in shape.parameters.iter().zip(&means) {
                if acc.overflowed {
                    continue;
                }
                let defined: Vec<(f64, &String)> = acc
                    .levels
                    .values()
                    .filter(|(_, a)| a[m].count > 0)
                    .map(|(shown, a)| (a[m].sum / a[m].count as f64, shown))
                    .collect();
                let lowest = defined.iter().min_by(|a, b| a.0.total_cmp(&b.0));
                let highest = defined.iter().max_by(|a, b| a.0.total_cmp(&b.0));
                effects.push(Effect {
                    parameter: path.clone(),
                    metric: metric.clone(),
                    levels: defined.len(),
                    range: lowest.zip(highest).map(|(l, h)| h.0 - l.0),
                    lowest_mean: lowest.map(|l| l.0),
                    lowest_at: lowest.map(|l| l.1.clone()),
                    highest_mean: highest.map(|h| h.0),
                    highest_at: highest.map(|h| h.1.clone()),
                });
            }
        }
        for ((path, _), acc) in shape.parameters.iter().zip(&means) {
            if acc.overflowed {
                notes.push(format!(
                    "{path}: more than {MAX_LEVELS} distinct values; its effects are left out"
                ));
            }
        }
    }
    let distributions = if whole
        && matches!(
            shape.sampler,
            SamplerKind::Random | SamplerKind::Lhs | SamplerKind::List | SamplerKind::Single
        ) {
        shape
            .metrics
            .iter()
            .map(|m| distribution(&runs_table, m, slice_rows))
            .collect::<Result<_>>()?
    } else {
        Vec::new()
    };
    let sensitivity_path = dir.join("sensitivity.parquet");
    let sensitivity = if whole && shape.indices.is_some() && sensitivity_path.is_file() {
        let mut table = index_table(&read_parquet(&sensitivity_path)?)?;
        table.warnings = stored_warnings(&sensitivity_path)?;
        Some(table)
    } else {
        None
    };
    let shown = shell_word(&dir.display().to_string());
    let next = if whole {
        format!("sweep report {shown}")
    } else {
        notes.push(format!(
            "shard {}/{}: counts of this shard only; `sweep merge` summarises the whole study",
            shape.shard.index, shape.shard.count
        ));
        format!(
            "when all {} shards have finished: sweep merge --out MERGED_FOLDER SHARD_FOLDERS...",
            shape.shard.count
        )
    };
    Ok(Summary {
        version: TOOL_VERSION.to_string(),
        study: shape.study.clone(),
        sampler: shape.sampler.name().to_string(),
        shard: (!whole).then_some(ShardRef {
            index: shape.shard.index,
            count: shape.shard.count,
        }),
        runs,
        ok,
        failed: runs - ok,
        coned: coning.then_some(coned),
        failures,
        effects,
        distributions,
        sensitivity,
        notes,
        next,
    })
}

fn index_table(df: &DataFrame) -> Result<IndexTable> {
    let text_columns = [
        columns::METRIC,
        columns::PARAMETER,
        columns::PARAMETER_2,
        columns::METHOD,
    ];
    let value_columns: Vec<String> = df
        .get_column_names()
        .into_iter()
        .map(|c| c.to_string())
        .filter(|c| !text_columns.contains(&c.as_str()))
        .collect();
    let metric = texts(df, columns::METRIC)?;
    let parameter = texts(df, columns::PARAMETER)?;
    let optional_texts = |name: &str| -> Result<Option<Vec<Option<String>>>> {
        if df.column(name).is_ok() {
            texts(df, name).map(Some)
        } else {
            Ok(None)
        }
    };
    let parameter_2 = optional_texts(columns::PARAMETER_2)?;
    let method = optional_texts(columns::METHOD)?.and_then(|m| m.into_iter().flatten().next());
    let values: Vec<Vec<Option<f64>>> = value_columns
        .iter()
        .map(|c| numbers(df, c))
        .collect::<Result<_>>()?;
    let rows: Vec<IndexRow> = (0..df.height())
        .map(|i| IndexRow {
            metric: metric[i].clone().unwrap_or_default(),
            parameter: parameter[i].clone().unwrap_or_default(),
            parameter_2: parameter_2.as_ref().and_then(|p| p[i].clone()),
            values: values.iter().map(|v| v[i]).collect(),
        })
        .collect();
    let interactions = largest_interactions(&value_columns, &rows);
    Ok(IndexTable {
        columns: value_columns,
        rows,
        method,
        interactions,
        warnings: Vec::new(),
    })
}

/// The [`INTERACTIONS_PER_METRIC`] largest S2 of each metric, largest first (metrics in
/// table order; an S2 that was not computed is left out).
fn largest_interactions(value_columns: &[String], rows: &[IndexRow]) -> Vec<Interaction> {
    let at = |name: &str| value_columns.iter().position(|c| c == name);
    let (Some(s2), conf) = (at(columns::S2), at(columns::S2_CONF)) else {
        return Vec::new();
    };
    let mut metrics: Vec<&str> = Vec::new();
    for r in rows {
        if !metrics.contains(&r.metric.as_str()) {
            metrics.push(&r.metric);
        }
    }
    let mut out = Vec::new();
    for metric in metrics {
        let mut pairs: Vec<Interaction> = rows
            .iter()
            .filter(|r| r.metric == metric)
            .filter_map(|r| {
                let second = r.parameter_2.clone()?;
                let value = r.values[s2]?;
                Some(Interaction {
                    metric: metric.to_string(),
                    parameters: [r.parameter.clone(), second],
                    s2: value,
                    s2_conf: conf.and_then(|c| r.values[c]),
                })
            })
            .collect();
        // Stable: equal values keep the table's pair order.
        pairs.sort_by(|a, b| b.s2.total_cmp(&a.s2));
        out.extend(pairs.into_iter().take(INTERACTIONS_PER_METRIC));
    }
    out
}

/// The warnings a sensitivity table keeps in its metadata (tables with pairs; none before).
fn stored_warnings(path: &Path) -> Result<Vec<String>> {
    let metadata = crate::output::read_key_value_metadata(path)?;
    match metadata.get(columns::WARNINGS_KEY) {
        Some(text) => serde_json::from_str(text).map_err(|e| Error::table(path, e)),
        None => Ok(Vec::new()),
    }
}

/// Summarises `dir` and writes `dir/summary.json` (atomically).
pub fn finish(shape: &StudyShape, dir: &Path) -> Result<Summary> {
    let summary = summarise(shape, dir)?;
    write_json_atomic(&dir.join(FILE), &summary)?;
    Ok(summary)
}

/// [`finish`], where a failure is a warning: the tables are the study's result, and a
/// summary that cannot be made must not turn a finished study into a failed one.
pub fn finish_or_warn(shape: &StudyShape, dir: &Path) {
    if let Err(e) = finish(shape, dir) {
        // An older summary (a merge with --force) must not pass for this one.
        let _ = std::fs::remove_file(dir.join(FILE));
        crate::errln!("warning: {}: no {FILE}: {}", dir.display(), e.chain());
    }
}

impl Summary {
    /// Reads `dir/summary.json`.
    pub fn read(dir: &Path) -> Result<Summary> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path).on(&path, "read")?;
        serde_json::from_str(&text).map_err(|e| Error::table(&path, e))
    }

    /// The summary as lines of text (without the counts line and the next command, which
    /// the command line prints around them).
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(coned) = self.coned {
            out.push(format!(
                "coned: {coned} of {} runs ({CONING_METRIC} defined)",
                self.runs
            ));
        }
        if self.failures.is_empty() {
            out.push("failures: none".into());
        } else {
            out.push(format!("failures by reason ({} runs):", self.failed));
            for f in &self.failures {
                out.push(format!(
                    "  {:>7}  {}  (first: run {})",
                    f.runs, f.reason, f.first_run_id
                ));
            }
        }
        if !self.effects.is_empty() {
            out.push(String::new());
            out.extend(self.effect_table());
        }
        if !self.distributions.is_empty() {
            out.push(String::new());
            out.extend(self.distribution_table());
        }
        if let Some(table) = &self.sensitivity {
            out.push(String::new());
            out.extend(index_lines(table));
        }
        for note in &self.notes {
            out.push(format!("note: {note}"));
        }
        out
    }

    fn effect_table(&self) -> Vec<String> {
        let mut parameters: Vec<&str> = Vec::new();
        let mut metrics: Vec<&str> = Vec::new();
        for e in &self.effects {
            if !parameters.contains(&e.parameter.as_str()) {
                parameters.push(&e.parameter);
            }
            if !metrics.contains(&e.metric.as_str()) {
                metrics.push(&e.metric);
            }
        }
        let labels = short_labels(&parameters);
        let wm = metrics.iter().map(|m| m.len()).max().unwrap_or(6).max(6);
        let widths: Vec<usize> = labels.iter().map(|l| l.len().max(10)).collect();
        let mut out = vec![
            "effect of each parameter on each metric: the range of the metric's mean over the parameter's values, the other parameters averaged".to_string(),
        ];
        let mut header = format!("  {:wm$}", "metric");
        for (label, w) in labels.iter().zip(&widths) {
            header += &format!("  {label:>w$}");
        }
        header += "  largest";
        out.push(header);
        for metric in &metrics {
            let mut row = format!("  {metric:wm$}");
            let mut largest: Option<(f64, usize)> = None;
            for (k, (parameter, w)) in parameters.iter().zip(&widths).enumerate() {
                let range = self
                    .effects
                    .iter()
                    .find(|e| e.metric == *metric && e.parameter == *parameter)
                    .and_then(|e| e.range);
                row += &format!("  {:>w$}", range.map_or("-".into(), significant));
                if let Some(r) = range {
                    if largest.is_none_or(|(best, _)| r > best) {
                        largest = Some((r, k));
                    }
                }
            }
            row += &format!(
                "  {}",
                largest
                    .filter(|(r, _)| *r > 0.0)
                    .map_or("-", |(_, k)| labels[k].as_str())
            );
            out.push(row);
        }
        if labels.iter().zip(&parameters).any(|(l, p)| l != p) {
            let legend: Vec<String> = labels
                .iter()
                .zip(&parameters)
                .filter(|(l, p)| l != p)
                .map(|(l, p)| format!("{l} = {p}"))
                .collect();
            out.push(format!("  ({})", legend.join(", ")));
        }
        out
    }

    fn distribution_table(&self) -> Vec<String> {
        let wm = self
            .distributions
            .iter()
            .map(|d| d.metric.len())
            .max()
            .unwrap_or(6)
            .max(6);
        let mut out =
            vec!["distribution of each metric over the runs where it is defined:".to_string()];
        let names = ["count", "mean", "std", "min", "5%", "50%", "95%", "max"];
        let mut header = format!("  {:wm$}", "metric");
        for n in names {
            header += &format!("  {n:>10}");
        }
        out.push(header);
        for d in &self.distributions {
            let mut row = format!("  {:wm$}  {:>10}", d.metric, d.count);
            for v in [d.mean, d.std, d.min, d.p5, d.p50, d.p95, d.max] {
                row += &format!("  {:>10}", v.map_or("-".into(), significant));
            }
            out.push(row);
        }
        out
    }
}

fn index_lines(table: &IndexTable) -> Vec<String> {
    // Pair rows are summarised as the largest interactions; their S2 columns, and the
    // per-metric leave-one-out error, are left out of the parameters' table.
    let per_pair = [columns::S2, columns::S2_CONF, columns::LOO_ERROR];
    let shown: Vec<usize> = (0..table.columns.len())
        .filter(|&c| !per_pair.contains(&table.columns[c].as_str()))
        .collect();
    let parameter_rows: Vec<&IndexRow> = table
        .rows
        .iter()
        .filter(|r| r.parameter_2.is_none())
        .collect();
    let wm = parameter_rows
        .iter()
        .map(|r| r.metric.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let wp = parameter_rows
        .iter()
        .map(|r| r.parameter.len())
        .max()
        .unwrap_or(9)
        .max(9);
    let mut header = format!("  {:wm$}  {:wp$}", "metric", "parameter");
    for &c in &shown {
        header += &format!("  {:>12}", table.columns[c]);
    }
    let title = match table.method.as_deref() {
        Some("pce") => "sensitivity indices (sensitivity.parquet), from a polynomial chaos expansion of each metric:",
        _ => "sensitivity indices (sensitivity.parquet):",
    };
    let mut out = vec![title.to_string(), header];
    for r in &parameter_rows {
        let mut row = format!("  {:wm$}  {:wp$}", r.metric, r.parameter);
        for &c in &shown {
            row += &format!(
                "  {:>12}",
                r.values[c].map_or("-".into(), |x| format!("{x:.5}"))
            );
        }
        out.push(row);
    }
    if let Some(loo) = table.columns.iter().position(|c| c == columns::LOO_ERROR) {
        out.push(
            "leave-one-out error e of each metric's expansion (1 - Q^2: the share of its variance missed on runs left out); beyond its interval, an index S may be anywhere in (sqrt(S) +- sqrt(e))^2:"
                .to_string(),
        );
        let mut seen: Vec<&str> = Vec::new();
        for r in &parameter_rows {
            if seen.contains(&r.metric.as_str()) {
                continue;
            }
            seen.push(&r.metric);
            let flagged = table
                .warnings
                .iter()
                .any(|w| w.starts_with(&format!("{}: ", r.metric)));
            out.push(format!(
                "  {:wm$}  {:>12}{}",
                r.metric,
                r.values[loo].map_or("-".into(), significant),
                if flagged {
                    "  (see the warning below)"
                } else {
                    ""
                }
            ));
        }
    }
    if !table.interactions.is_empty() {
        out.push(format!(
            "largest interactions (S2, the {INTERACTIONS_PER_METRIC} largest of each metric; every pair is in sensitivity.parquet):"
        ));
        for i in &table.interactions {
            out.push(format!(
                "  {:wm$}  {} x {}  {:.5}{}",
                i.metric,
                i.parameters[0],
                i.parameters[1],
                i.s2,
                i.s2_conf.map_or(String::new(), |c| format!(" +- {c:.5}"))
            ));
        }
    }
    for w in &table.warnings {
        out.push(format!("warning: {w}"));
    }
    out
}

/// The shortest unique tails of dotted paths (`release.spin_rate_rad_s` -> `spin_rate_rad_s`).
pub fn short_labels(paths: &[&str]) -> Vec<String> {
    let tail = |p: &str, n: usize| -> String {
        let parts: Vec<&str> = p.split('.').collect();
        parts[parts.len().saturating_sub(n)..].join(".")
    };
    let mut depth = vec![1usize; paths.len()];
    loop {
        let labels: Vec<String> = paths.iter().zip(&depth).map(|(p, n)| tail(p, *n)).collect();
        let mut changed = false;
        for i in 0..paths.len() {
            if labels.iter().filter(|l| **l == labels[i]).count() > 1
                && tail(paths[i], depth[i] + 1) != labels[i]
            {
                depth[i] += 1;
                changed = true;
            }
        }
        if !changed {
            return labels;
        }
    }
}

/// A number with four significant digits (scientific notation when very large or small).
fn significant(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor();
    if !(-3.0..5.0).contains(&magnitude) {
        return format!("{x:.3e}");
    }
    let decimals = (3.0 - magnitude).max(0.0) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::write_parquet_atomic;

    fn shape(sampler: SamplerKind) -> StudyShape {
        StudyShape {
            study: "t".into(),
            sampler,
            parameters: vec![("a.x_ft".into(), false), ("b.table".into(), true)],
            metrics: vec!["m_s".into(), CONING_METRIC.into()],
            shard: Shard::WHOLE,
            indices: None,
        }
    }

    /// A 2 x 3 grid (a in {1, 2}, b in {p, q, r}), m = 10 a + index of b, coning defined
    /// where b != r, and one run failed.
    fn grid_table(dir: &Path) {
        let mut a = Vec::new();
        let mut b = Vec::new();
        let mut m = Vec::new();
        let mut coning = Vec::new();
        let mut status = Vec::new();
        let mut error: Vec<Option<String>> = Vec::new();
        for (i, x) in [1.0, 2.0].into_iter().enumerate() {
            for (j, t) in ["p", "q", "r"].into_iter().enumerate() {
                a.push(x);
                b.push(t.to_string());
                let failed = i == 1 && j == 2;
                m.push((!failed).then_some(10.0 * x + j as f64));
                coning.push((j != 2).then_some(7.0));
                status.push(if failed { "failed" } else { "ok" });
                error.push(failed.then(|| "step budget: 20 steps used by t = 1.5 s".to_string()));
            }
        }
        let mut df = DataFrame::new(
            6,
            vec![
                Column::new("run_id".into(), (0..6u64).collect::<Vec<_>>()),
                Column::new("status".into(), status),
                Column::new("error".into(), error),
                Column::new("a.x_ft".into(), a),
                Column::new("b.table".into(), b),
                Column::new("m_s".into(), m),
                Column::new(CONING_METRIC.into(), coning),
            ],
        )
        .unwrap();
        write_parquet_atomic(&dir.join("runs.parquet"), &mut df, &[], 4).unwrap();
    }

    #[test]
    fn grid_effects_are_the_range_of_the_level_means() {
        let tmp = tempfile::tempdir().unwrap();
        grid_table(tmp.path());
        // Slices of 4 rows (row groups of 4): the accumulators carry across slices.
        let s = summarise_in_slices(&shape(SamplerKind::Grid), tmp.path(), 4).unwrap();
        assert_eq!(s, summarise(&shape(SamplerKind::Grid), tmp.path()).unwrap());
        assert_eq!((s.runs, s.ok, s.failed, s.coned), (6, 5, 1, Some(4)));
        assert_eq!(s.failures.len(), 1);
        assert_eq!(s.failures[0].reason, "step budget: N steps used by t = N s");
        assert_eq!((s.failures[0].runs, s.failures[0].first_run_id), (1, 5));
        let effect = |p: &str, m: &str| {
            s.effects
                .iter()
                .find(|e| e.parameter == p && e.metric == m)
                .unwrap()
                .clone()
        };
        // m at a = 1: 10, 11, 12 (mean 11); at a = 2: 20, 21 (the third failed; mean 20.5).
        let e = effect("a.x_ft", "m_s");
        assert_eq!(e.levels, 2);
        assert_eq!(e.range, Some(9.5));
        assert_eq!(e.lowest_at.as_deref(), Some("1"));
        assert_eq!(e.highest_at.as_deref(), Some("2"));
        // m at b = p: 10, 20 (15); q: 11, 21 (16); r: 12 (12).
        let e = effect("b.table", "m_s");
        assert_eq!((e.levels, e.range), (3, Some(4.0)));
        assert_eq!(e.lowest_at.as_deref(), Some("r"));
        assert_eq!(e.highest_at.as_deref(), Some("q"));
        // Coning is 7 wherever defined: no effect; at b = r never defined.
        assert_eq!(effect("b.table", CONING_METRIC).levels, 2);
        assert_eq!(effect("a.x_ft", CONING_METRIC).range, Some(0.0));
        assert!(s.distributions.is_empty() && s.sensitivity.is_none());
        assert_eq!(
            s.next,
            format!(
                "sweep report {}",
                shell_word(&tmp.path().display().to_string())
            )
        );
        let text = s.lines().join("\n");
        assert!(text.contains("coned: 4 of 6 runs"), "{text}");
        assert!(text.contains("x_ft"), "{text}");
        assert!(text.contains("9.500"), "{text}");
        // What is written is what is read back.
        finish(&shape(SamplerKind::Grid), tmp.path()).unwrap();
        assert_eq!(Summary::read(tmp.path()).unwrap(), s);
    }

    #[test]
    fn random_designs_get_each_metric_distribution() {
        let tmp = tempfile::tempdir().unwrap();
        // m = 1..=101 in a shuffled order, and a null: quantiles 6, 51, 96.
        let n = 102u64;
        let m: Vec<Option<f64>> = (0..n)
            .map(|i| (i != 50).then(|| ((i * 37) % n) as f64))
            .collect();
        let values: Vec<f64> = m.iter().flatten().copied().collect();
        let mut df = DataFrame::new(
            n as usize,
            vec![
                Column::new("run_id".into(), (0..n).collect::<Vec<_>>()),
                Column::new("status".into(), vec!["ok"; n as usize]),
                Column::new("error".into(), vec![None::<&str>; n as usize]),
                Column::new("a.x_ft".into(), vec![1.0; n as usize]),
                Column::new("b.table".into(), vec!["p"; n as usize]),
                Column::new("m_s".into(), m),
                Column::new(CONING_METRIC.into(), vec![None::<f64>; n as usize]),
            ],
        )
        .unwrap();
        write_parquet_atomic(&tmp.path().join("runs.parquet"), &mut df, &[], 16).unwrap();
        let s = summarise_in_slices(&shape(SamplerKind::Lhs), tmp.path(), 32).unwrap();
        assert_eq!(s.coned, Some(0));
        assert!(s.effects.is_empty());
        let d = &s.distributions[0];
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let var =
            values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (values.len() - 1) as f64;
        assert_eq!(d.count, 101);
        assert!((d.mean.unwrap() - mean).abs() < 1e-12);
        assert!((d.std.unwrap() - var.sqrt()).abs() < 1e-9);
        assert_eq!((d.min, d.max), (Some(sorted[0]), Some(sorted[100])));
        for (got, want) in [(d.p5, sorted[5]), (d.p50, sorted[50]), (d.p95, sorted[95])] {
            assert!((got.unwrap() - want).abs() < 1e-9, "{got:?} vs {want}");
        }
        let undefined = &s.distributions[1];
        assert_eq!(
            (undefined.count, undefined.mean, undefined.p50),
            (0, None, None)
        );
        assert_eq!(quantile(&[1.0, 2.0], 0.25), Some(1.25));
    }

    #[test]
    fn a_shard_gets_its_counts_and_failures_only() {
        let tmp = tempfile::tempdir().unwrap();
        grid_table(tmp.path());
        let mut l = shape(SamplerKind::Grid);
        l.shard = Shard { index: 1, count: 3 };
        let s = summarise(&l, tmp.path()).unwrap();
        assert_eq!(s.shard, Some(ShardRef { index: 1, count: 3 }));
        assert_eq!((s.runs, s.failed, s.failures.len()), (6, 1, 1));
        assert!(s.effects.is_empty() && s.distributions.is_empty());
        assert!(s.next.contains("sweep merge"), "{}", s.next);
    }

    #[test]
    fn numbers_in_reasons_are_masked_but_words_are_kept() {
        assert_eq!(
            mask_numbers(
                "altitude 312000 ft at t = 12.5 s is outside [-16404, 2.6e5] ft (us1976, part-12)"
            ),
            "altitude N ft at t = N s is outside [N, N] ft (us1976, part-12)"
        );
        assert_eq!(mask_numbers("NaN at t = -1.5e-3 s"), "NaN at t = N s");
        assert_eq!(mask_numbers("3d case"), "3d case");
    }

    #[test]
    fn labels_are_the_shortest_unique_tails() {
        assert_eq!(
            short_labels(&["release.spin_rate_rad_s", "a.table", "b.table"]),
            vec!["spin_rate_rad_s", "a.table", "b.table"]
        );
        assert_eq!(significant(1234.5678), "1235");
        assert_eq!(significant(0.012345), "0.01235");
        assert_eq!(significant(1.5e-7), "1.500e-7");
    }
}
