//! One run of a study: apply the sample, then the one path from a case to its numbers
//! ([`crate::case_run`]). A run that cannot be built or fails in flight becomes a record with
//! its reason, never an abort.

use crate::case_run;
use crate::metrics::Metric;
use crate::plan::run_seed;
use crate::study::{ParamValue, Study, StudyModel};
use design::ishigami::ishigami;
use sim_core::analysis::Motion;
use sim_core::Trajectory;

/// The outcome of one run: a row of `runs.parquet` (and its trajectory when kept).
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// Index of the run in the study's plan.
    pub run_id: u64,
    /// The run's own seed (derived from the study seed and run_id).
    pub seed: u64,
    /// None when the run succeeded; the reason otherwise.
    pub error: Option<String>,
    /// Parameter values, in the study's order.
    pub values: Vec<ParamValue>,
    /// Metric values, in the study's order; None where undefined or failed.
    pub metrics: Vec<Option<f64>>,
    /// The kind of motion (simulations that finished).
    pub motion: Option<Motion>,
    /// Accepted integration steps (simulations).
    pub steps: Option<u64>,
    /// Right-hand side evaluations (simulations).
    pub rhs_evaluations: Option<u64>,
    /// The trajectory, when the study keeps them.
    pub trajectory: Option<Trajectory>,
}

/// Runs one sample of the study.
pub fn evaluate(
    study: &Study,
    run_id: u64,
    values: &[ParamValue],
    keep_trajectory: bool,
) -> RunRecord {
    let mut record = RunRecord {
        run_id,
        seed: run_seed(study.section.seed, run_id),
        error: None,
        values: values.to_vec(),
        metrics: vec![None; study.metrics.len()],
        motion: None,
        steps: None,
        rhs_evaluations: None,
        trajectory: None,
    };
    let case = match study.case_for(values) {
        Ok(case) => case,
        Err(e) => {
            record.error = Some(format!("invalid sample: {e}"));
            return record;
        }
    };
    match &study.model {
        StudyModel::Ishigami { .. } => {
            let get = |k: &str| {
                case.get(k)
                    .and_then(toml::Value::as_float)
                    .unwrap_or(f64::NAN)
            };
            let y = ishigami(get("x1"), get("x2"), get("x3"), get("a"), get("b"));
            record.metrics = study
                .metrics
                .iter()
                .map(|m| (*m == Metric::Y && y.is_finite()).then_some(y))
                .collect();
        }
        StudyModel::Simulation { .. } => {
            let outcome = case_run::run_case(
                case,
                &study.dir,
                &study.files,
                &study.metrics,
                study.section.window_ft,
            );
            record.error = outcome.error;
            record.metrics = outcome.metrics;
            record.motion = outcome.reduction.as_ref().map(|r| r.motion);
            if let Some(result) = outcome.result {
                record.steps = Some(result.summary.steps);
                record.rhs_evaluations = Some(result.summary.rhs_evaluations);
                if keep_trajectory && record.error.is_none() {
                    record.trajectory = Some(result.trajectory);
                }
            }
        }
    }
    record
}
