//! Sensitivity indices of a sampled study (`sensitivity = "pce"`, sampler `lhs` or `random`)
//! from a sparse polynomial chaos expansion of each metric (the `surrogate` crate), and the
//! table of its leave-one-out predictions, `DIR/pce.parquet`.
//!
//! Every run's unit-cube point is recomputed from the plan and mapped to the germ of its
//! parameter's distribution: uniform and log-uniform (and any bounded continuous) parameters
//! to xi = 2u - 1 on [-1, 1] with Legendre polynomials (for a log-uniform parameter that is a
//! polynomial in its logarithm, whose distribution is uniform), normal and log-normal ones to
//! xi = Phi^-1(u) with Hermite polynomials, categorical `values` to their level with the
//! discrete Chebyshev polynomials. Sobol' indices are invariant under such one-to-one maps
//! of each input, so the indices are those of the parameters themselves.
//!
//! Each metric is fitted on the runs where it is defined (finite), metric by metric in
//! parallel (each fit is deterministic and alone, so the thread count changes nothing). Its
//! S1, ST and S2 come from the coefficients, their intervals from a bootstrap over the runs
//! (Poisson(1) weights drawn per run_id from the study's bootstrap seed, the basis kept,
//! `surrogate::ChaosExpansion::bootstrap`), half-width `Phi^-1(0.5 + conf_level / 2)` times
//! the spread, as the Saltelli intervals. Every metric's leave-one-out error is in the
//! `loo_error` column; a metric above `max_loo_error`, or undefined in some runs, gets a
//! warning.
//!
//! `pce.parquet`: `run_id`, then for every metric its simulated value (`<metric>`, as in
//! `runs.parquet`) and the expansion's leave-one-out prediction (`loo_<metric>`, the same
//! unit: the fit of the chosen terms without that run), null where the metric is undefined
//! or not fitted. Its key-value metadata `chutesweep.pce` is a JSON list with each metric's
//! expansion (degree, q-norm, terms, runs, LOO errors, bootstrap resamples used).

use crate::dataset::{Table, BATCH_ROWS};
use crate::error::{Error, Result};
use crate::indices::MetricIndices;
use crate::output::{file_metadata, write_parquet_atomic, RUNS_ROW_GROUP};
use crate::plan::Plan;
use crate::study::sensitivity::DEFAULT_MAX_LOO_ERROR;
use crate::study::{Domain, Parameter, Study};
use design::sensitivity::streaming::PoissonWeights;
use design::{normal_quantile, Distribution};
use polars::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;
use surrogate::{ChaosExpansion, ChaosSettings, Family};

/// The file name of the leave-one-out table inside an output folder.
pub const FILE: &str = "pce.parquet";

/// The prefix of a metric's leave-one-out prediction column in [`FILE`].
pub const LOO_PREFIX: &str = "loo_";

/// The key-value metadata entry of [`FILE`] that describes each metric's expansion.
pub const METADATA_KEY: &str = "chutesweep.pce";

/// One metric's expansion, as `pce.parquet`'s metadata records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExpansionFacts {
    /// The metric.
    pub metric: String,
    /// Runs it was fitted on (where the metric is defined).
    pub runs: usize,
    /// Runs of the study.
    pub study_runs: usize,
    /// Highest total degree of the chosen candidate set (None: not fitted).
    pub degree: Option<usize>,
    /// q-norm of that set.
    pub q_norm: Option<f64>,
    /// Terms kept, the constant included.
    pub terms: Option<usize>,
    /// Relative leave-one-out error (1 - Q^2).
    pub loo_error: Option<f64>,
    /// The same with the correction for the number of terms (what chose the basis).
    pub corrected_loo_error: Option<f64>,
    /// Bootstrap resamples whose refit was usable.
    pub resamples: usize,
    /// Why the degree search stopped early, or why the metric was not fitted.
    pub note: Option<String>,
}

/// The orthonormal family of a parameter's distribution and its germ at unit coordinate u.
pub fn germ(parameter: &Parameter) -> (Family, Box<dyn Fn(f64) -> f64 + Send + Sync>) {
    match &parameter.domain {
        Domain::Values(values) => {
            let levels = values.len();
            // The level `Parameter::at_unit` picks.
            let level = move |u: f64| ((u * levels as f64) as usize).min(levels - 1) as f64;
            (Family::DiscreteUniform { levels }, Box::new(level))
        }
        Domain::Continuous {
            distribution: Distribution::Normal { .. } | Distribution::LogNormal { .. },
            ..
        } => (Family::Hermite, Box::new(normal_quantile)),
        // Uniform, log-uniform (uniform in its logarithm), and any other distribution through
        // its quantile: a uniform germ on [-1, 1].
        _ => (Family::Legendre, Box::new(|u: f64| 2.0 * u - 1.0)),
    }
}

/// Fits every metric's expansion, writes [`FILE`] into `dir`, and returns the index rows and
/// the warnings.
pub fn write_pce(
    study: &Study,
    plan: &Plan,
    runs: &Table,
    dir: &Path,
    seed: u64,
) -> Result<(Vec<MetricIndices>, Vec<String>)> {
    let d = study.parameters.len();
    let names: Vec<String> = study
        .metrics
        .iter()
        .map(|m| m.name().into_owned())
        .collect();
    let (ids, outputs) = read_outputs(runs, &names)?;
    let germs: Vec<_> = study.parameters.iter().map(germ).collect();
    let families: Vec<Family> = germs.iter().map(|g| g.0).collect();
    let xi: Vec<Vec<f64>> = ids
        .iter()
        .map(|&id| {
            let unit = plan.unit_row(id).ok_or_else(|| {
                Error::Internal(format!("internal error: run {id} has no unit-cube point"))
            })?;
            Ok(unit.iter().zip(&germs).map(|(&u, g)| (g.1)(u)).collect())
        })
        .collect::<Result<_>>()?;
    let resamples = study.section.num_resamples;
    let weights = PoissonWeights::new(seed);
    // Run i's weight in every resample, drawn from its run_id alone.
    let run_weights: Vec<Vec<f64>> = ids
        .iter()
        .map(|&id| {
            let mut w = vec![0.0; resamples];
            weights.block(id, &mut w);
            w
        })
        .collect();
    let mut settings = ChaosSettings::new(families);
    if let Some(degree) = study.section.pce_max_degree {
        settings.max_degree = degree;
    }
    let z = normal_quantile(0.5 + study.section.conf_level / 2.0);
    let limit = study.section.max_loo_error.unwrap_or(DEFAULT_MAX_LOO_ERROR);
    let fits: Vec<MetricFit> = names
        .par_iter()
        .zip(&outputs)
        .map(|(name, y)| fit_metric(name, &settings, &xi, y, &run_weights, z, limit, d))
        .collect();
    let mut warnings = Vec::new();
    for fit in &fits {
        warnings.extend(fit.warnings.iter().cloned());
    }
    write_loo_table(study, dir, &ids, &names, &outputs, &fits)?;
    Ok((fits.into_iter().map(|f| f.indices).collect(), warnings))
}

/// One metric's result.
struct MetricFit {
    indices: MetricIndices,
    /// The LOO prediction per run of the study (None where not fitted).
    loo: Vec<Option<f64>>,
    facts: ExpansionFacts,
    warnings: Vec<String>,
}

#[allow(
    clippy::too_many_arguments,
    reason = "one metric's fit: its data, the shared settings and the warning limit"
)]
fn fit_metric(
    name: &str,
    settings: &ChaosSettings,
    xi: &[Vec<f64>],
    y: &[f64],
    run_weights: &[Vec<f64>],
    z: f64,
    limit: f64,
    d: usize,
) -> MetricFit {
    let defined: Vec<usize> = (0..y.len()).filter(|&i| y[i].is_finite()).collect();
    let mut warnings = Vec::new();
    let undefined = y.len() - defined.len();
    if undefined > 0 {
        warnings.push(format!(
            "{name}: undefined in {undefined} of {} runs (failed, or no value to measure, e.g. a canopy that did not cone); the expansion is fitted to the other {}, whose parameters no longer have the study's independent distributions, so its indices describe only the runs where it is defined",
            y.len(),
            defined.len()
        ));
    }
    let xi_d: Vec<Vec<f64>> = defined.iter().map(|&i| xi[i].clone()).collect();
    let y_d: Vec<f64> = defined.iter().map(|&i| y[i]).collect();
    let mut facts = ExpansionFacts {
        metric: name.to_string(),
        runs: defined.len(),
        study_runs: y.len(),
        degree: None,
        q_norm: None,
        terms: None,
        loo_error: None,
        corrected_loo_error: None,
        resamples: 0,
        note: None,
    };
    let expansion = match settings.fit(&xi_d, &y_d) {
        Ok(e) => e,
        Err(e) => {
            warnings.push(format!("{name}: indices not computed: {e}"));
            facts.note = Some(e.to_string());
            return MetricFit {
                indices: MetricIndices::missing(d, true),
                loo: vec![None; y.len()],
                facts,
                warnings,
            };
        }
    };
    let resamples: Vec<Vec<f64>> = (0..run_weights.first().map_or(0, Vec::len))
        .map(|r| defined.iter().map(|&i| run_weights[i][r]).collect())
        .collect();
    let spread = expansion.bootstrap(&xi_d, &y_d, &resamples);
    let indices = expansion.indices();
    let loo_error = expansion.loo_error();
    // A NaN error (no variance to explain) is flagged too.
    if loo_error.is_nan() || loo_error > limit {
        let band = |index: f64| {
            let (root, error) = (index.sqrt(), loo_error.sqrt());
            ((root - error).max(0.0).powi(2), (root + error).powi(2))
        };
        let (low, high) = band(0.1);
        warnings.push(format!(
            "{name}: the expansion's leave-one-out error is {loo_error:.3}, above max_loo_error = {limit}: it misses {:.1} % of the metric's variance on runs it was not fitted on, so its indices are rough (an index of 0.1 may be anywhere from {low:.3} to {high:.3}); a jumpy or discontinuous metric, or too few runs: compare with a sobol study, or add runs",
            100.0 * loo_error.min(1.0)
        ));
    }
    if spread.resamples < resamples.len() {
        warnings.push(format!(
            "{name}: {} of {} bootstrap resamples had a singular refit and were skipped",
            resamples.len() - spread.resamples,
            resamples.len()
        ));
    }
    let mut loo = vec![None; y.len()];
    for (k, &i) in defined.iter().enumerate() {
        loo[i] = Some(expansion.loo_predictions()[k]);
    }
    facts_of(&mut facts, &expansion, spread.resamples);
    MetricFit {
        indices: MetricIndices {
            parameters: (0..d)
                .map(|i| {
                    [
                        indices.first[i],
                        z * spread.first[i],
                        indices.total[i],
                        z * spread.total[i],
                    ]
                })
                .collect(),
            pairs: indices
                .pairs
                .iter()
                .zip(&spread.pairs)
                .map(|(s2, sd)| [*s2, z * sd])
                .collect(),
            loo_error,
        },
        loo,
        facts,
        warnings,
    }
}

fn facts_of(facts: &mut ExpansionFacts, expansion: &ChaosExpansion, resamples: usize) {
    facts.degree = Some(expansion.degree());
    facts.q_norm = Some(expansion.q_norm());
    facts.terms = Some(expansion.terms().len());
    facts.loo_error = Some(expansion.loo_error());
    facts.corrected_loo_error = Some(expansion.corrected_loo_error());
    facts.resamples = resamples;
    facts.note = expansion.search_note().map(str::to_string);
}

/// The run_ids (0, 1, ... in order) and every metric's values (NaN where null).
fn read_outputs(runs: &Table, metrics: &[String]) -> Result<(Vec<u64>, Vec<Vec<f64>>)> {
    let mut columns = vec!["run_id"];
    columns.extend(metrics.iter().map(String::as_str));
    let mut ids = Vec::new();
    let mut outputs = vec![Vec::new(); metrics.len()];
    for batch in runs.batches(Some(&columns), BATCH_ROWS) {
        let batch = batch?;
        for id in batch.column("run_id")?.u64()?.iter() {
            if id != Some(ids.len() as u64) {
                return Err(Error::table(
                    &runs.path,
                    format!("run_id {id:?} where {} belongs; the expansion needs every run of the design, in order", ids.len()),
                ));
            }
            ids.push(ids.len() as u64);
        }
        for (out, m) in outputs.iter_mut().zip(metrics) {
            let column = batch.column(m)?.cast(&DataType::Float64)?;
            out.extend(column.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)));
        }
    }
    Ok((ids, outputs))
}

/// Writes [`FILE`] (module docs).
fn write_loo_table(
    study: &Study,
    dir: &Path,
    ids: &[u64],
    names: &[String],
    outputs: &[Vec<f64>],
    fits: &[MetricFit],
) -> Result<()> {
    let mut columns = vec![Column::new("run_id".into(), ids.to_vec())];
    for ((name, y), fit) in names.iter().zip(outputs).zip(fits) {
        let simulated: Vec<Option<f64>> = y.iter().map(|v| v.is_finite().then_some(*v)).collect();
        columns.push(Column::new(name.as_str().into(), simulated));
        columns.push(Column::new(
            format!("{LOO_PREFIX}{name}").into(),
            fit.loo.clone(),
        ));
    }
    let mut df = DataFrame::new(ids.len(), columns)?;
    let facts: Vec<&ExpansionFacts> = fits.iter().map(|f| &f.facts).collect();
    let mut metadata = file_metadata(study, "pce");
    metadata.push((
        METADATA_KEY.to_string(),
        serde_json::to_string(&facts).map_err(|e| Error::Internal(e.to_string()))?,
    ));
    write_parquet_atomic(&dir.join(FILE), &mut df, &metadata, RUNS_ROW_GROUP)
}
