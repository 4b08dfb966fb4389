//! `sensitivity.parquet`: Sobol (S1, ST, and with `second_order` S2), Morris (mu, mu_star,
//! sigma) or polynomial chaos (S1, ST, S2 from a surrogate, with its leave-one-out error)
//! indices of every metric for every parameter and pair, with SALib's column names.
//!
//! Sobol and Morris indices are computed from the runs table read batch by batch, a fixed
//! number of passes over its metric columns through the `design` crate's one pass driver
//! (`sensitivity::streaming::run_passes`), so memory does not grow with the number of runs
//! and a merged table of a 10^8-run study is analysed like a small one. The bootstrap weights
//! depend on the seed and the block alone, so a study run in one process and the same study
//! merged from shards give the same bytes. Polynomial chaos indices need every run in memory
//! (`pce_indices`; such studies are capped at `study::limits::PCE_MAX_RUNS` runs).
//!
//! Layouts (the column names are in [`columns`]):
//!
//! | kind | columns |
//! |---|---|
//! | sobol | `metric, parameter, S1, S1_conf, ST, ST_conf` |
//! | sobol, `second_order = true` | `metric, parameter, parameter_2, S1, S1_conf, ST, ST_conf, S2, S2_conf` |
//! | morris | `metric, parameter, mu, mu_star, sigma, mu_star_conf` |
//! | `sensitivity = "pce"` | the second-order columns, then `method, loo_error` |
//!
//! With pairs, each metric has its d parameter rows (`parameter_2`, `S2`, `S2_conf` null)
//! and then its d (d - 1) / 2 pair rows (`S1` to `ST_conf` null), pairs (i, j), i < j, in
//! parameter order. The warnings of such tables are also kept in the file's key-value metadata
//! (`chutesweep.warnings`, a JSON list), so `summary.json` and the report repeat them.

use crate::dataset::{Table, BATCH_ROWS};
use crate::error::{Error, Result};
use crate::output::{file_metadata, write_parquet_atomic};
use crate::pce_indices;
use crate::plan::Plan;
use crate::study::{IndexKind, Study};
use design::sensitivity::parameter_pairs;
use design::sensitivity::streaming::{
    run_passes, Block, MorrisStream, SobolStream, StreamEstimator,
};
use design::SaltelliOrder;
use polars::prelude::*;
use std::path::Path;

/// The column names of `sensitivity.parquet` (and the metadata key of its warnings).
pub mod columns {
    /// The metric.
    pub const METRIC: &str = "metric";
    /// The parameter (the first of a pair).
    pub const PARAMETER: &str = "parameter";
    /// The second parameter of a pair row (null on a parameter's row).
    pub const PARAMETER_2: &str = "parameter_2";
    /// First-order index.
    pub const S1: &str = "S1";
    /// Its interval half-width.
    pub const S1_CONF: &str = "S1_conf";
    /// Total-order index.
    pub const ST: &str = "ST";
    /// Its interval half-width.
    pub const ST_CONF: &str = "ST_conf";
    /// Second-order index of a pair.
    pub const S2: &str = "S2";
    /// Its interval half-width.
    pub const S2_CONF: &str = "S2_conf";
    /// Morris: mean elementary effect.
    pub const MU: &str = "mu";
    /// Morris: mean absolute elementary effect.
    pub const MU_STAR: &str = "mu_star";
    /// Morris: standard deviation of the elementary effects.
    pub const SIGMA: &str = "sigma";
    /// Morris: half-width of mu_star's interval.
    pub const MU_STAR_CONF: &str = "mu_star_conf";
    /// How the indices were computed (`pce`).
    pub const METHOD: &str = "method";
    /// The surrogate's relative leave-one-out error (per metric).
    pub const LOO_ERROR: &str = "loo_error";
    /// Sobol: the four value columns of a parameter row, in table order.
    pub const SOBOL: [&str; 4] = [S1, S1_CONF, ST, ST_CONF];
    /// Morris: the four value columns, in SALib's order.
    pub const MORRIS: [&str; 4] = [MU, MU_STAR, SIGMA, MU_STAR_CONF];
    /// The key-value metadata entry with the table's warnings (a JSON list of strings).
    pub const WARNINGS_KEY: &str = "chutesweep.warnings";
}

/// Feeds every block (base sample or trajectory) of a runs table to `block`, in run_id
/// order: its index and, per metric, its outputs (NaN where null). The table must hold
/// run_ids 0, 1, 2, ... in order; a last, incomplete block is passed as it is.
fn for_each_block(
    runs: &Table,
    metrics: &[&str],
    per_block: usize,
    mut block: impl FnMut(u64, &[Vec<f64>]) -> Result<()>,
) -> Result<()> {
    let mut columns = vec!["run_id"];
    columns.extend_from_slice(metrics);
    let mut buffers: Vec<Vec<f64>> = vec![Vec::with_capacity(per_block); metrics.len()];
    let mut next_id = 0u64;
    for batch in runs.batches(Some(&columns), BATCH_ROWS) {
        let batch = batch?;
        let ids: Vec<Option<u64>> = batch.column("run_id")?.u64()?.iter().collect();
        let values: Vec<Vec<f64>> = metrics
            .iter()
            .map(|m| -> Result<Vec<f64>> {
                let column = batch.column(m)?.cast(&DataType::Float64)?;
                Ok(column
                    .f64()?
                    .iter()
                    .map(|v| v.unwrap_or(f64::NAN))
                    .collect())
            })
            .collect::<Result<_>>()?;
        for (row, id) in ids.iter().enumerate() {
            if *id != Some(next_id) {
                return Err(Error::table(
                    &runs.path,
                    format!("run_id {id:?} where {next_id} belongs; the sensitivity indices need every run of the design, in order"),
                ));
            }
            next_id += 1;
            for (buffer, column) in buffers.iter_mut().zip(&values) {
                buffer.push(column[row]);
            }
            if buffers[0].len() == per_block {
                block((next_id - 1) / per_block as u64, &buffers)?;
                buffers.iter_mut().for_each(Vec::clear);
            }
        }
    }
    if !buffers[0].is_empty() {
        block(next_id / per_block as u64, &buffers)?;
    }
    Ok(())
}

/// One metric's indices: a row of four values per parameter (Sobol S1, S1_conf, ST, ST_conf
/// or Morris mu, mu_star, sigma, mu_star_conf), (S2, S2_conf) per pair, and the surrogate's
/// LOO error.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricIndices {
    /// Per parameter, in study order.
    pub parameters: Vec<[f64; 4]>,
    /// Per pair (i, j), i < j (empty without pairs).
    pub pairs: Vec<[f64; 2]>,
    /// The surrogate's relative leave-one-out error (NaN for the other kinds).
    pub loo_error: f64,
}

impl MetricIndices {
    /// NaN rows for `d` parameters (and their pairs): a metric whose indices could not be
    /// computed keeps its rows.
    pub fn missing(d: usize, pairs: bool) -> MetricIndices {
        MetricIndices {
            parameters: vec![[f64::NAN; 4]; d],
            pairs: if pairs {
                vec![[f64::NAN; 2]; d * d.saturating_sub(1) / 2]
            } else {
                Vec::new()
            },
            loo_error: f64::NAN,
        }
    }
}

/// The metrics' names, in their columns' order.
fn metric_names(study: &Study) -> Vec<String> {
    study
        .metrics
        .iter()
        .map(|m| m.name().into_owned())
        .collect()
}

/// Runs the streaming estimators over `runs` in blocks of `block_len` (Morris: each block's
/// trajectory rows recomputed from the plan), through the one pass driver.
fn stream_indices<E: StreamEstimator>(
    estimators: &mut [E],
    plan: Option<&Plan>,
    runs: &Table,
    metrics: &[&str],
    block_len: usize,
    seed: u64,
    resamples: usize,
) -> Result<Vec<Option<String>>> {
    let failures = run_passes(estimators, seed, resamples, |visit| {
        for_each_block(runs, metrics, block_len, |b, outputs| {
            let rows = match plan {
                Some(plan) => plan
                    .morris_trajectory(b)
                    .ok_or_else(|| Error::Internal("internal error: not a Morris plan".into()))?,
                None => Vec::new(),
            };
            visit(Block {
                index: b,
                rows: &rows,
                outputs,
            });
            Ok(())
        })
    })?;
    Ok(failures
        .into_iter()
        .map(|f| f.map(|e| e.to_string()))
        .collect())
}

fn sobol_rows(
    study: &Study,
    runs: &Table,
    seed: u64,
    order: SaltelliOrder,
) -> Result<(Vec<MetricIndices>, Vec<String>)> {
    let d = study.parameters.len();
    let (conf, resamples) = (study.section.conf_level, study.section.num_resamples);
    let names = metric_names(study);
    let metrics: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut streams = metrics
        .iter()
        .map(|_| SobolStream::of_order(d, order, conf, resamples))
        .collect::<Result<Vec<_>, _>>()?;
    let block_len = streams.first().map_or(d + 2, SobolStream::block_len);
    stream_indices(
        &mut streams,
        None,
        runs,
        &metrics,
        block_len,
        seed,
        resamples,
    )?;
    let pairs = order == SaltelliOrder::Second;
    let mut warnings = Vec::new();
    let rows = streams
        .iter()
        .zip(&metrics)
        .map(|(stream, name)| {
            dropped_warning(&mut warnings, name, stream.blocks(), "base samples");
            match stream.finish_all() {
                Ok(indices) => MetricIndices {
                    parameters: indices
                        .first
                        .iter()
                        .map(|i| [i.s1, i.s1_conf, i.st, i.st_conf])
                        .collect(),
                    pairs: indices.pairs.iter().map(|p| [p.s2, p.s2_conf]).collect(),
                    loo_error: f64::NAN,
                },
                Err(e) => missing_warning(&mut warnings, name, e.to_string(), d, pairs),
            }
        })
        .collect();
    Ok((rows, warnings))
}

fn morris_rows(
    study: &Study,
    plan: &Plan,
    runs: &Table,
    seed: u64,
) -> Result<(Vec<MetricIndices>, Vec<String>)> {
    let d = study.parameters.len();
    let (conf, resamples) = (study.section.conf_level, study.section.num_resamples);
    let names = metric_names(study);
    let metrics: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut streams = metrics
        .iter()
        .map(|_| MorrisStream::new(d, study.levels, conf, resamples))
        .collect::<Result<Vec<_>, _>>()?;
    let failures = stream_indices(
        &mut streams,
        Some(plan),
        runs,
        &metrics,
        d + 1,
        seed,
        resamples,
    )?;
    let mut warnings = Vec::new();
    let rows = streams
        .iter()
        .zip(&metrics)
        .zip(failures)
        .map(|((stream, name), failure)| {
            dropped_warning(&mut warnings, name, stream.blocks(), "trajectories");
            match failure.map_or_else(|| stream.finish().map_err(|e| e.to_string()), Err) {
                Ok(v) => MetricIndices {
                    parameters: v
                        .iter()
                        .map(|i| [i.mu, i.mu_star, i.sigma, i.mu_star_conf])
                        .collect(),
                    pairs: Vec::new(),
                    loo_error: f64::NAN,
                },
                Err(e) => missing_warning(&mut warnings, name, e, d, false),
            }
        })
        .collect();
    Ok((rows, warnings))
}

/// A metric whose estimator failed: a warning, and NaN rows for its `d` parameters (and
/// pairs), so the table keeps every metric's rows.
fn missing_warning(
    warnings: &mut Vec<String>,
    metric: &str,
    why: String,
    d: usize,
    pairs: bool,
) -> MetricIndices {
    warnings.push(format!("{metric}: indices not computed: {why}"));
    MetricIndices::missing(d, pairs)
}

/// A failed run (or an undefined metric, e.g. no coning to time) would void every index, so
/// the whole blocks it belongs to are dropped (a Saltelli base sample's d + 2 runs, a Morris
/// trajectory's d + 1): what remains is a smaller design of the same kind, so the estimators
/// stay unbiased; the count is reported.
fn dropped_warning(warnings: &mut Vec<String>, metric: &str, blocks: (usize, usize), what: &str) {
    let (total, kept) = blocks;
    if kept < total {
        warnings.push(format!(
            "{metric}: {} of {total} {what} dropped for failed runs or undefined values; indices from the other {kept}",
            total - kept
        ));
    }
}

/// The seed of a study's bootstrap weights.
pub fn bootstrap_seed(study: &Study) -> u64 {
    crate::plan::splitmix64(study.section.seed ^ 0x5E45_1717)
}

/// Computes and writes the indices of a finished study that has them (no-op otherwise),
/// reading `runs` (either layout): `sensitivity.parquet`, and for a polynomial chaos study
/// its leave-one-out table (`pce_indices::FILE`). The table is printed unless `quiet`; the
/// warnings of sobol and morris tables always are, those of tables with pairs (kept in the
/// file's metadata and printed by the summary) only when the table is.
pub fn write_sensitivity(
    study: &Study,
    plan: &Plan,
    runs: &Table,
    dir: &Path,
    quiet: bool,
) -> Result<()> {
    let Some(kind) = study.index_kind() else {
        return Ok(());
    };
    let seed = bootstrap_seed(study);
    let (rows, warnings) = match kind {
        IndexKind::Sobol => sobol_rows(study, runs, seed, SaltelliOrder::First)?,
        IndexKind::SobolSecondOrder => sobol_rows(study, runs, seed, SaltelliOrder::Second)?,
        IndexKind::Morris => morris_rows(study, plan, runs, seed)?,
        IndexKind::Pce => pce_indices::write_pce(study, plan, runs, dir, seed)?,
    };
    let mut df = index_frame(study, kind, &rows)?;
    let mut metadata = file_metadata(study, "sensitivity");
    if kind.has_pairs() {
        // Not for the first-order and Morris tables, which stay byte for byte as they were.
        metadata.push((
            columns::WARNINGS_KEY.to_string(),
            serde_json::to_string(&warnings).map_err(|e| Error::Internal(e.to_string()))?,
        ));
    }
    write_parquet_atomic(
        &dir.join("sensitivity.parquet"),
        &mut df,
        &metadata,
        crate::output::RUNS_ROW_GROUP,
    )?;
    if !quiet {
        crate::errln!("{}", format_table(&df)?);
    }
    if !kind.has_pairs() || !quiet {
        // Tables with pairs keep their warnings in the file: the summary prints them beside
        // the table they qualify (crate::summary), so they are not printed twice.
        for w in warnings {
            crate::errln!("warning: {w}");
        }
    }
    Ok(())
}

/// The table of `rows` (one [`MetricIndices`] per metric) in the layout of `kind`.
fn index_frame(study: &Study, kind: IndexKind, rows: &[MetricIndices]) -> Result<DataFrame> {
    let names: [&str; 4] = match kind {
        IndexKind::Morris => columns::MORRIS,
        _ => columns::SOBOL,
    };
    let parameters: Vec<&str> = study.parameters.iter().map(|p| p.path.as_str()).collect();
    if !kind.has_pairs() {
        // The layout of every sobol and morris table before second-order indices existed.
        let mut metric_col = Vec::new();
        let mut param_col = Vec::new();
        let mut values: [Vec<f64>; 4] = Default::default();
        for (m, metric_rows) in study.metrics.iter().zip(rows) {
            for (p, row) in parameters.iter().zip(&metric_rows.parameters) {
                metric_col.push(m.name().to_string());
                param_col.push(p.to_string());
                for (c, v) in values.iter_mut().zip(row) {
                    c.push(*v);
                }
            }
        }
        let height = metric_col.len();
        let mut frame = vec![
            Column::new(columns::METRIC.into(), metric_col),
            Column::new(columns::PARAMETER.into(), param_col),
        ];
        for (name, v) in names.iter().zip(values) {
            frame.push(Column::new((*name).into(), v));
        }
        return Ok(DataFrame::new(height, frame)?);
    }
    let mut metric_col: Vec<String> = Vec::new();
    let mut first_col: Vec<String> = Vec::new();
    let mut second_col: Vec<Option<String>> = Vec::new();
    let mut values: [Vec<Option<f64>>; 6] = Default::default();
    let mut loo: Vec<f64> = Vec::new();
    let pairs: Vec<(usize, usize)> = parameter_pairs(parameters.len()).collect();
    for (m, metric_rows) in study.metrics.iter().zip(rows) {
        for (p, row) in parameters.iter().zip(&metric_rows.parameters) {
            metric_col.push(m.name().to_string());
            first_col.push(p.to_string());
            second_col.push(None);
            for (c, v) in values.iter_mut().zip(row) {
                c.push(Some(*v));
            }
            values[4].push(None);
            values[5].push(None);
            loo.push(metric_rows.loo_error);
        }
        for (&(i, j), pair) in pairs.iter().zip(&metric_rows.pairs) {
            metric_col.push(m.name().to_string());
            first_col.push(parameters[i].to_string());
            second_col.push(Some(parameters[j].to_string()));
            for c in values.iter_mut().take(4) {
                c.push(None);
            }
            values[4].push(Some(pair[0]));
            values[5].push(Some(pair[1]));
            loo.push(metric_rows.loo_error);
        }
    }
    let height = metric_col.len();
    let mut frame = vec![
        Column::new(columns::METRIC.into(), metric_col),
        Column::new(columns::PARAMETER.into(), first_col),
        Column::new(columns::PARAMETER_2.into(), second_col),
    ];
    let value_names = [
        columns::S1,
        columns::S1_CONF,
        columns::ST,
        columns::ST_CONF,
        columns::S2,
        columns::S2_CONF,
    ];
    for (name, v) in value_names.iter().zip(values) {
        frame.push(Column::new((*name).into(), v));
    }
    if kind == IndexKind::Pce {
        let method = study
            .section
            .sensitivity
            .map_or("pce", crate::study::SensitivityMethod::name);
        frame.push(Column::new(columns::METHOD.into(), vec![method; height]));
        frame.push(Column::new(columns::LOO_ERROR.into(), loo));
    }
    Ok(DataFrame::new(height, frame)?)
}

/// A plain-text table of the indices (polars's own printing needs its `fmt` feature): every
/// column, numbers with five decimals, null as `-`.
fn format_table(df: &DataFrame) -> Result<String> {
    let names: Vec<String> = df
        .get_column_names()
        .iter()
        .map(|c| c.to_string())
        .collect();
    let cells: Vec<Vec<String>> = df
        .columns()
        .iter()
        .map(|c| {
            (0..df.height())
                .map(|i| match c.get(i) {
                    Ok(AnyValue::Float64(v)) => format!("{v:.5}"),
                    Ok(AnyValue::String(s)) => s.to_string(),
                    Ok(AnyValue::Null) | Err(_) => "-".into(),
                    Ok(v) => v.to_string(),
                })
                .collect()
        })
        .collect();
    let widths: Vec<usize> = names
        .iter()
        .zip(&cells)
        .map(|(n, c)| c.iter().map(String::len).max().unwrap_or(0).max(n.len()))
        .collect();
    let line = |texts: Vec<&str>| -> String {
        texts
            .iter()
            .zip(&widths)
            .map(|(t, w)| format!("{t:>w$}"))
            .collect::<Vec<_>>()
            .join("  ")
    };
    let mut out = line(names.iter().map(String::as_str).collect());
    for i in 0..df.height() {
        out.push('\n');
        out += &line(cells.iter().map(|c| c[i].as_str()).collect());
    }
    Ok(out)
}
