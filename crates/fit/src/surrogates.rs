//! The calibration's surrogates: one Kriging model per target column (and per candidate
//! observation), fitted on the real evaluations that ran and defined every target, and a
//! feasibility model of which evaluations did. The surrogate solver searches with them, the
//! posterior samples with them; both read the cost the objective defines (the same
//! [`ResidualRule`]s) from their predictions.
//!
//! Inputs are the parameters' unit-hypercube coordinates ([`Space::to_unit`]). A failed
//! evaluation (a run diverged, the coning period undefined because the canopy did not cone)
//! is left out of the target models and counted by the feasibility model alone, so it steers
//! away without distorting the fits.

use crate::config::ResidualRule;
use crate::objective::{Evaluation, Space};
use serde::Serialize;
use surrogate::{Feasibility, Kriging, KrigingConfig, PredictionError, SurrogateError};

/// How the models are fitted.
#[derive(Debug, Clone)]
pub struct ModelOptions {
    /// The Kriging settings.
    pub kriging: KrigingConfig,
    /// Most evaluations a model is fitted on.
    pub max_points: usize,
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions {
            kriging: KrigingConfig::default(),
            max_points: 400,
        }
    }
}

/// Length scales to start (or keep) from: one list per model, in the order of
/// [`TargetModels::length_scales`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LengthScales {
    /// Per target column.
    pub targets: Vec<Option<Vec<f64>>>,
    /// Per candidate observation.
    pub observations: Vec<Option<Vec<f64>>>,
    /// The feasibility model's.
    pub feasibility: Option<Vec<f64>>,
}

/// Whether a fit searches the length scales by maximum likelihood or keeps given ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tuning {
    /// Search (from the given scales, plus the configured restarts).
    Search,
    /// Keep the given scales (one factorisation per model).
    Keep,
}

/// The fitted models.
#[derive(Debug, Clone)]
pub struct TargetModels {
    /// The parameter box.
    pub space: Space,
    /// The residual rules, one per target column.
    pub rules: Vec<ResidualRule>,
    targets: Vec<Kriging>,
    observations: Vec<Option<Kriging>>,
    feasibility: Feasibility,
    /// Unit coordinates of the evaluations the target models were fitted on.
    points: Vec<Vec<f64>>,
    /// Their achieved values (per point, per column).
    values: Vec<Vec<f64>>,
    /// Their candidate observations (per point, per candidate).
    observed: Vec<Vec<Option<f64>>>,
}

/// A model's fit, for `fit.json`: how many evaluations it had and its cross-validated error
/// (leave-one-out up to 20 evaluations, 20-fold above).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ModelReport {
    /// The column it models.
    pub column: String,
    /// Evaluations it was fitted on.
    pub evaluations: usize,
    /// Cross-validated root-mean-square error, in the column's unit.
    pub cv_rmse: f64,
    /// Cross-validated RMSE over the values' standard deviation (0 perfect, 1 no better than
    /// their mean).
    pub cv_relative_rmse: f64,
    /// Cross-validated RMSE over the target's tolerance (the likelihood's standard deviation);
    /// `None` for candidates (their tolerance is in `candidate_tolerance`).
    pub cv_rmse_over_tolerance: Option<f64>,
}

/// The evaluations to fit on when there are more than `cap`: the lowest-cost half, then, of
/// the rest, the one farthest from those chosen, again and again (space filling), in a fixed
/// order so the same evaluations always give the same models.
pub fn select(evals: &[&Evaluation], space: &Space, cap: usize) -> Vec<usize> {
    let n = evals.len();
    if n <= cap {
        return (0..n).collect();
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        evals[a]
            .cost
            .total_cmp(&evals[b].cost)
            .then(evals[a].evaluation.cmp(&evals[b].evaluation))
    });
    let mut chosen: Vec<usize> = order[..cap / 2].to_vec();
    let units: Vec<Vec<f64>> = evals.iter().map(|e| space.to_unit(&e.params)).collect();
    let mut nearest: Vec<f64> = (0..n)
        .map(|i| {
            chosen
                .iter()
                .map(|&c| distance2(&units[i], &units[c]))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    while chosen.len() < cap {
        let far = (0..n)
            .filter(|i| !chosen.contains(i))
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)))
            .expect("more evaluations than chosen");
        chosen.push(far);
        for i in 0..n {
            nearest[i] = nearest[i].min(distance2(&units[i], &units[far]));
        }
    }
    chosen.sort_unstable();
    chosen
}

/// Squared Euclidean distance.
pub fn distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl TargetModels {
    /// Fits every model on `evals` (in their order). `start` gives length scales to start
    /// from or keep; `Keep` with a model that has none searches it.
    pub fn fit(
        evals: &[Evaluation],
        space: &Space,
        rules: &[ResidualRule],
        options: &ModelOptions,
        start: &LengthScales,
        tuning: Tuning,
    ) -> Result<TargetModels, SurrogateError> {
        let ok: Vec<&Evaluation> = evals.iter().filter(|e| e.is_ok()).collect();
        let keep = select(&ok, space, options.max_points);
        let points: Vec<Vec<f64>> = keep.iter().map(|&i| space.to_unit(&ok[i].params)).collect();
        let values: Vec<Vec<f64>> = keep
            .iter()
            .map(|&i| ok[i].achieved.iter().map(|a| a.unwrap_or(f64::NAN)).collect())
            .collect();
        let observed: Vec<Vec<Option<f64>>> = keep.iter().map(|&i| ok[i].observed.clone()).collect();
        let one = |x: &[Vec<f64>], y: &[f64], scales: Option<&Vec<f64>>| -> Result<Kriging, SurrogateError> {
            match (tuning, scales) {
                (Tuning::Keep, Some(theta)) => options.kriging.fit_fixed(x, y, theta),
                (_, scales) => options.kriging.fit(x, y, scales.map(Vec::as_slice)),
            }
        };
        let columns = rules.len();
        let targets = (0..columns)
            .map(|j| {
                let y: Vec<f64> = values.iter().map(|v| v[j]).collect();
                one(&points, &y, start.targets.get(j).and_then(Option::as_ref))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let candidates = ok.first().map_or(0, |e| e.observed.len());
        let observations = (0..candidates)
            .map(|c| {
                let (x, y): (Vec<Vec<f64>>, Vec<f64>) = points
                    .iter()
                    .zip(&observed)
                    .filter_map(|(p, o)| o.get(c).copied().flatten().map(|v| (p.clone(), v)))
                    .unzip();
                if x.len() < 3 {
                    return Ok(None);
                }
                one(&x, &y, start.observations.get(c).and_then(Option::as_ref)).map(Some)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let all: Vec<&Evaluation> = evals.iter().collect();
        let labelled = select(&all, space, options.max_points);
        let label_points: Vec<Vec<f64>> = labelled.iter().map(|&i| space.to_unit(&all[i].params)).collect();
        let labels: Vec<bool> = labelled.iter().map(|&i| all[i].is_ok()).collect();
        let feasibility = Feasibility::fit(&options.kriging, &label_points, &labels, start.feasibility.as_deref())?;
        Ok(TargetModels {
            space: space.clone(),
            rules: rules.to_vec(),
            targets,
            observations,
            feasibility,
            points,
            values,
            observed,
        })
    }

    /// The length scales of every model, to start the next fit from.
    pub fn length_scales(&self) -> LengthScales {
        LengthScales {
            targets: self.targets.iter().map(Kriging::theta).collect(),
            observations: self
                .observations
                .iter()
                .map(|m| m.as_ref().and_then(Kriging::theta))
                .collect(),
            feasibility: self.feasibility.theta(),
        }
    }

    /// Evaluations the target models were fitted on.
    pub fn points(&self) -> usize {
        self.points.len()
    }

    /// Predictive mean and variance of every target column at each unit point:
    /// `[point][column]`.
    pub fn predict(&self, units: &[Vec<f64>]) -> Result<Vec<Vec<(f64, f64)>>, SurrogateError> {
        let per_column = self
            .targets
            .iter()
            .map(|m| m.predict(units))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((0..units.len())
            .map(|i| per_column.iter().map(|c| c[i]).collect())
            .collect())
    }

    /// Predictive means only: `[point][column]`.
    pub fn predict_means(&self, units: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, SurrogateError> {
        let per_column = self
            .targets
            .iter()
            .map(|m| m.predict_mean(units))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((0..units.len())
            .map(|i| per_column.iter().map(|c| c[i]).collect())
            .collect())
    }

    /// Predictive mean and variance of candidate `c` (`None` if it had too few values).
    pub fn predict_observation(
        &self,
        c: usize,
        units: &[Vec<f64>],
    ) -> Result<Option<Vec<(f64, f64)>>, SurrogateError> {
        match self.observations.get(c).and_then(Option::as_ref) {
            Some(m) => m.predict(units).map(Some),
            None => Ok(None),
        }
    }

    /// P(feasible) at each unit point.
    pub fn feasibility(&self, units: &[Vec<f64>]) -> Result<Vec<f64>, SurrogateError> {
        self.feasibility.probability(units)
    }

    /// The cost the objective would give these achieved values.
    pub fn cost_of(&self, achieved: &[f64]) -> f64 {
        achieved
            .iter()
            .zip(&self.rules)
            .map(|(a, r)| r.residual(*a).powi(2))
            .sum()
    }

    /// Each target model's cross-validated error, with its column name and tolerance.
    pub fn target_reports(&self, columns: &[String]) -> Result<Vec<ModelReport>, SurrogateError> {
        (0..self.targets.len())
            .map(|j| {
                let y: Vec<f64> = self.values.iter().map(|v| v[j]).collect();
                let error = self.cross_validated(&self.targets[j], &self.points, &y)?;
                Ok(ModelReport {
                    column: columns.get(j).cloned().unwrap_or_default(),
                    evaluations: self.points.len(),
                    cv_rmse: error.rmse,
                    cv_relative_rmse: error.relative_rmse,
                    cv_rmse_over_tolerance: Some(error.rmse / self.rules[j].tolerance),
                })
            })
            .collect()
    }

    /// Each candidate model's cross-validated error (candidates with too few values left out).
    pub fn observation_reports(&self, names: &[String]) -> Result<Vec<ModelReport>, SurrogateError> {
        let mut out = Vec::new();
        for (c, model) in self.observations.iter().enumerate() {
            let Some(model) = model else { continue };
            let (x, y): (Vec<Vec<f64>>, Vec<f64>) = self
                .points
                .iter()
                .zip(&self.observed)
                .filter_map(|(p, o)| o.get(c).copied().flatten().map(|v| (p.clone(), v)))
                .unzip();
            let error = self.cross_validated(model, &x, &y)?;
            out.push(ModelReport {
                column: names.get(c).cloned().unwrap_or_default(),
                evaluations: x.len(),
                cv_rmse: error.rmse,
                cv_relative_rmse: error.relative_rmse,
                cv_rmse_over_tolerance: None,
            });
        }
        Ok(out)
    }

    fn cross_validated(&self, model: &Kriging, x: &[Vec<f64>], y: &[f64]) -> Result<PredictionError, SurrogateError> {
        if x.len() < 3 {
            return Ok(PredictionError::between(&[], &[]));
        }
        let predicted = model.cross_validate(x, y)?;
        Ok(PredictionError::between(&predicted, y))
    }
}
