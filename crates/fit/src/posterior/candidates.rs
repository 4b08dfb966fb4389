//! Which candidate observation would fix what the targets leave loose: for each
//! `[[candidate]]`, the posterior standard deviation each parameter is expected to keep if
//! the observation were added, predicted before it is made.
//!
//! Preposterior analysis by reweighting (the expected posterior of a design, as in Chaloner
//! & Verdinelli 1995, "Bayesian experimental design: a review", Statist. Sci. 10): for a
//! hypothetical truth x* drawn from the current posterior, the observation would read
//! y = g(x*) + e with e ~ N(0, tolerance^2), g the candidate's Kriging model (built on the
//! real runs that measured it). The posterior with that observation is the current one
//! reweighted by its likelihood, N(y; g(x), tolerance^2 + s^2(x)) with s^2 the model's
//! variance; the predicted sd of each parameter is the reweighted draws' sd, averaged over
//! [`HYPOTHETICAL_TRUTHS`] truths. A candidate is ranked by the mean ratio of predicted to
//! current sd over the loose parameters (all parameters when none is loose): the smaller,
//! the more it would fix.

use super::summary::ParameterPosterior;
use super::{Draws, PosteriorProblem, RealCheck};
use crate::surrogates::TargetModels;
use design::rng::DesignRng;
use serde::Serialize;
use std::collections::BTreeMap;
use surrogate::SurrogateError;

/// Hypothetical truths per candidate.
pub const HYPOTHETICAL_TRUTHS: usize = 64;
/// Draws the reweighting uses (evenly spaced through the kept draws).
const REWEIGHTED_DRAWS: usize = 2_000;
/// Below this many effective reweighted draws (median over the truths) the prediction is
/// rough: the observation would narrow the posterior to fewer draws than it has.
const ROUGH_BELOW_DRAWS: f64 = 30.0;

/// One candidate, as ranked.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CandidateReport {
    /// 1 for the most useful.
    pub rank: usize,
    /// Its name (its column of `evaluations.parquet`).
    pub name: String,
    /// The tolerance it would be measured to.
    pub tolerance: f64,
    /// Predicted posterior sd over the current one, per parameter.
    pub predicted_sd_ratio: BTreeMap<String, f64>,
    /// Its mean over the loose parameters (the ranking's key).
    pub mean_ratio_over_loose: f64,
    /// The loose parameters it would fix (predicted sd ratio times their current sd ratio to
    /// the prior under a third).
    pub would_fix: Vec<String>,
    /// Its model's cross-validated RMSE on the real runs that measured it.
    pub surrogate_cv_rmse: Option<f64>,
    /// Its model's RMSE on the posterior's checked draws.
    pub surrogate_check_rmse: Option<f64>,
    /// Median effective number of reweighted draws.
    pub effective_draws: f64,
    /// What makes the prediction rough, if anything.
    pub warning: Option<String>,
}

/// Ranks the candidates (those whose model could be fitted), best first.
pub fn rank(
    models: &TargetModels,
    problem: &PosteriorProblem,
    draws: &Draws,
    parameters: &[ParameterPosterior],
    check: &RealCheck,
    seed: u64,
) -> Result<Vec<CandidateReport>, SurrogateError> {
    if problem.candidates.is_empty() || draws.is_empty() {
        return Ok(Vec::new());
    }
    let step = (draws.len() / REWEIGHTED_DRAWS).max(1);
    let pool: Vec<&Vec<f64>> = draws.params.iter().step_by(step).collect();
    let units: Vec<Vec<f64>> = pool.iter().map(|x| models.space.to_unit(x)).collect();
    let d = problem.paths.len();
    let current_sd: Vec<f64> = (0..d)
        .map(|i| weighted_sd(&pool, i, &vec![1.0; pool.len()]))
        .collect();
    let loose: Vec<usize> = (0..d)
        .filter(|&i| parameters[i].identified == "loose")
        .collect();
    let judged: Vec<usize> = if loose.is_empty() {
        (0..d).collect()
    } else {
        loose.clone()
    };
    let names: Vec<String> = problem.candidates.iter().map(|c| c.0.clone()).collect();
    let cv = models.observation_reports(&names)?;
    let mut out = Vec::new();
    for (c, (name, tolerance)) in problem.candidates.iter().enumerate() {
        let Some(predicted) = models.predict_observation(c, &units)? else {
            continue;
        };
        let mut rng = DesignRng::for_stream(seed, c as u64, 0);
        let mut ratios = vec![0.0; d];
        let mut effective = Vec::with_capacity(HYPOTHETICAL_TRUTHS);
        for k in 0..HYPOTHETICAL_TRUTHS {
            let truth = (k * pool.len()) / HYPOTHETICAL_TRUTHS;
            let u = (rng.unit_f64() + 0.5 / (1u64 << 53) as f64).min(1.0 - f64::EPSILON);
            let y = predicted[truth].0 + tolerance * design::normal_quantile(u);
            let log_w: Vec<f64> = predicted
                .iter()
                .map(|(g, s2)| {
                    let var = tolerance * tolerance + s2.max(0.0);
                    -0.5 * (g - y).powi(2) / var - 0.5 * var.ln()
                })
                .collect();
            let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let w: Vec<f64> = log_w.iter().map(|l| (l - top).exp()).collect();
            let (sum, sum2): (f64, f64) = w.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
            effective.push(sum * sum / sum2);
            for i in 0..d {
                ratios[i] += weighted_sd(&pool, i, &w) / current_sd[i] / HYPOTHETICAL_TRUTHS as f64;
            }
        }
        effective.sort_by(f64::total_cmp);
        let median = effective[effective.len() / 2];
        let mean_loose = judged.iter().map(|&i| ratios[i]).sum::<f64>() / judged.len() as f64;
        let would_fix = loose
            .iter()
            .filter(|&&i| ratios[i] * parameters[i].sd_ratio < super::summary::FIXED_BELOW)
            .map(|&i| problem.paths[i].clone())
            .collect();
        out.push(CandidateReport {
            rank: 0,
            name: name.clone(),
            tolerance: *tolerance,
            predicted_sd_ratio: problem.paths.iter().cloned().zip(ratios.iter().copied()).collect(),
            mean_ratio_over_loose: mean_loose,
            would_fix,
            surrogate_cv_rmse: cv.iter().find(|r| &r.column == name).map(|r| r.cv_rmse),
            surrogate_check_rmse: check.candidates.iter().find(|r| &r.column == name).map(|r| r.rmse),
            effective_draws: median,
            warning: (median < ROUGH_BELOW_DRAWS).then(|| {
                format!("candidate {name}: it would narrow the posterior to about {median:.0} of {} draws, so its predicted shrinkage is rough", pool.len())
            }),
        });
    }
    out.sort_by(|a, b| {
        a.mean_ratio_over_loose
            .total_cmp(&b.mean_ratio_over_loose)
            .then(a.name.cmp(&b.name))
    });
    for (i, c) in out.iter_mut().enumerate() {
        c.rank = i + 1;
    }
    Ok(out)
}

fn weighted_sd(points: &[&Vec<f64>], i: usize, w: &[f64]) -> f64 {
    let total: f64 = w.iter().sum();
    let mean = points.iter().zip(w).map(|(p, w)| p[i] * w).sum::<f64>() / total;
    let var = points
        .iter()
        .zip(w)
        .map(|(p, w)| w * (p[i] - mean).powi(2))
        .sum::<f64>()
        / total;
    var.sqrt()
}
