//! `sensitivity.parquet`: Sobol (S1, ST) or Morris (mu, mu_star, sigma) indices of every
//! metric for every parameter, with SALib's column names, also printed as a table.
//!
//! The indices are computed from the runs table read batch by batch
//! (`sensitivity::streaming`), a fixed number of passes over its metric columns, so memory
//! does not grow with the number of runs and a merged table of a 10^8-run study is analysed
//! like a small one. The bootstrap weights depend on the seed and the block alone, so a study
//! run in one process and the same study merged from shards give the same bytes.

use crate::dataset::{Table, BATCH_ROWS};
use crate::error::{Error, Result};
use crate::output::{file_metadata, write_parquet_atomic};
use crate::plan::Plan;
use crate::study::{SamplerKind, Study};
use design::sensitivity::streaming::{
    MorrisStream, PoissonWeights, SobolStream, MORRIS_PASSES, SOBOL_PASSES,
};
use polars::prelude::*;
use std::path::Path;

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

/// The indices of every metric (one `[f64; 4]` per parameter, in the table's column order)
/// and the warnings to print.
type MetricIndices = (Vec<Vec<[f64; 4]>>, Vec<String>);

fn sobol_rows(study: &Study, runs: &Table, seed: u64) -> Result<MetricIndices> {
    let d = study.parameters.len();
    let (conf, resamples) = (study.section.conf_level, study.section.num_resamples);
    let names: Vec<_> = study.metrics.iter().map(|m| m.name()).collect();
    let metrics: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    let mut streams = metrics
        .iter()
        .map(|_| SobolStream::new(d, conf, resamples))
        .collect::<Result<Vec<_>, _>>()?;
    let weights = PoissonWeights::new(seed);
    let mut w = vec![0.0; resamples];
    for pass in 0..SOBOL_PASSES {
        for_each_block(runs, &metrics, d + 2, |b, outputs| {
            if SobolStream::needs_weights(pass) {
                weights.block(b, &mut w);
            }
            for (stream, y) in streams.iter_mut().zip(outputs) {
                stream.block(pass, y, &w);
            }
            Ok(())
        })?;
        streams.iter_mut().for_each(|s| s.end_pass(pass));
    }
    let mut warnings = Vec::new();
    let rows = streams
        .iter()
        .zip(&metrics)
        .map(|(stream, name)| {
            dropped_warning(&mut warnings, name, stream.blocks(), "base samples");
            let rows = stream.finish().map_err(|e| e.to_string()).map(|v| {
                v.iter()
                    .map(|i| [i.s1, i.s1_conf, i.st, i.st_conf])
                    .collect()
            });
            rows_or_warning(&mut warnings, name, rows, d)
        })
        .collect();
    Ok((rows, warnings))
}

fn morris_rows(study: &Study, plan: &Plan, runs: &Table, seed: u64) -> Result<MetricIndices> {
    let d = study.parameters.len();
    let (conf, resamples) = (study.section.conf_level, study.section.num_resamples);
    let names: Vec<_> = study.metrics.iter().map(|m| m.name()).collect();
    let metrics: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    let mut streams = metrics
        .iter()
        .map(|_| MorrisStream::new(d, study.levels, conf, resamples))
        .collect::<Result<Vec<_>, _>>()?;
    let weights = PoissonWeights::new(seed);
    let mut w = vec![0.0; resamples];
    let mut failures: Vec<Option<String>> = vec![None; metrics.len()];
    for pass in 0..MORRIS_PASSES {
        for_each_block(runs, &metrics, d + 1, |t, outputs| {
            if MorrisStream::needs_weights(pass) {
                weights.block(t, &mut w);
            }
            // The trajectory's unit-cube rows, recomputed from the seed and t.
            let x = plan
                .morris_trajectory(t)
                .ok_or_else(|| Error::Internal("internal error: not a Morris plan".into()))?;
            for ((stream, y), failure) in streams.iter_mut().zip(outputs).zip(&mut failures) {
                if let Err(e) = stream.block(pass, &x, y, &w) {
                    failure.get_or_insert(e.to_string());
                }
            }
            Ok(())
        })?;
        streams.iter_mut().for_each(|s| s.end_pass(pass));
    }
    let mut warnings = Vec::new();
    let rows = streams
        .iter()
        .zip(&metrics)
        .zip(failures)
        .map(|((stream, name), failure)| {
            dropped_warning(&mut warnings, name, stream.blocks(), "trajectories");
            let rows = failure
                .map_or_else(|| stream.finish().map_err(|e| e.to_string()), Err)
                .map(|v| {
                    v.iter()
                        .map(|i| [i.mu, i.mu_star, i.sigma, i.mu_star_conf])
                        .collect()
                });
            rows_or_warning(&mut warnings, name, rows, d)
        })
        .collect();
    Ok((rows, warnings))
}

/// A metric's index rows, or, when its estimator failed, a warning and NaN rows for its `d`
/// parameters (the table keeps every metric's rows either way).
fn rows_or_warning(
    warnings: &mut Vec<String>,
    metric: &str,
    rows: std::result::Result<Vec<[f64; 4]>, String>,
    d: usize,
) -> Vec<[f64; 4]> {
    rows.unwrap_or_else(|e| {
        warnings.push(format!("{metric}: indices not computed: {e}"));
        vec![[f64::NAN; 4]; d]
    })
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

/// Computes and writes the indices of a finished sobol or morris study (no-op otherwise),
/// reading `runs` (either layout) batch by batch.
pub fn write_sensitivity(
    study: &Study,
    plan: &Plan,
    runs: &Table,
    dir: &Path,
    quiet: bool,
) -> Result<()> {
    if !matches!(study.sampler, SamplerKind::Sobol | SamplerKind::Morris) {
        return Ok(());
    }
    let seed = crate::plan::splitmix64(study.section.seed ^ 0x5E45_1717);
    let (rows, warnings) = if study.sampler == SamplerKind::Sobol {
        sobol_rows(study, runs, seed)?
    } else {
        morris_rows(study, plan, runs, seed)?
    };
    let mut metric_col = Vec::new();
    let mut param_col = Vec::new();
    let mut values: [Vec<f64>; 4] = Default::default();
    for (m, metric_rows) in study.metrics.iter().zip(rows) {
        for (p, row) in study.parameters.iter().zip(metric_rows) {
            metric_col.push(m.name().to_string());
            param_col.push(p.path.clone());
            for (c, v) in values.iter_mut().zip(row) {
                c.push(v);
            }
        }
    }
    let names: [&str; 4] = match study.sampler {
        SamplerKind::Sobol => ["S1", "S1_conf", "ST", "ST_conf"],
        _ => ["mu", "mu_star", "sigma", "mu_star_conf"],
    };
    let height = metric_col.len();
    let mut columns = vec![
        Column::new("metric".into(), metric_col),
        Column::new("parameter".into(), param_col),
    ];
    let (mu, mu_star, sigma, conf_col) = {
        let [a, b, c, e] = values;
        (a, b, c, e)
    };
    // Morris's SALib order is mu, mu_star, sigma, mu_star_conf; Sobol's S1, S1_conf, ST, ST_conf.
    for (name, v) in names.iter().zip([mu, mu_star, sigma, conf_col]) {
        columns.push(Column::new((*name).into(), v));
    }
    let mut df = DataFrame::new(height, columns)?;
    write_parquet_atomic(
        &dir.join("sensitivity.parquet"),
        &mut df,
        &file_metadata(study, "sensitivity"),
        crate::output::RUNS_ROW_GROUP,
    )?;
    if !quiet {
        crate::errln!("{}", format_table(&df, &names)?);
    }
    for w in warnings {
        crate::errln!("warning: {w}");
    }
    Ok(())
}

/// A plain-text table of the indices (polars's own printing needs its `fmt` feature).
fn format_table(df: &DataFrame, names: &[&str; 4]) -> Result<String> {
    let metric = df.column("metric")?.str()?;
    let parameter = df.column("parameter")?.str()?;
    let cols: Vec<Vec<f64>> = names
        .iter()
        .map(|n| -> Result<Vec<f64>> {
            Ok(df
                .column(n)?
                .f64()?
                .iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect())
        })
        .collect::<Result<_, _>>()?;
    let wm = metric
        .iter()
        .flatten()
        .map(str::len)
        .max()
        .unwrap_or(6)
        .max(6);
    let wp = parameter
        .iter()
        .flatten()
        .map(str::len)
        .max()
        .unwrap_or(9)
        .max(9);
    let mut out = format!("{:wm$}  {:wp$}", "metric", "parameter");
    for n in names {
        out += &format!("  {n:>12}");
    }
    out.push('\n');
    for i in 0..df.height() {
        out += &format!(
            "{:wm$}  {:wp$}",
            metric.get(i).unwrap_or(""),
            parameter.get(i).unwrap_or("")
        );
        for c in &cols {
            out += &format!("  {:>12.5}", c[i]);
        }
        out.push('\n');
    }
    Ok(out)
}
