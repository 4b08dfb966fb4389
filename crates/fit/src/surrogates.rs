//! The calibration's surrogates: one Kriging model per target column (and per candidate
//! observation), fitted on the real evaluations that ran and defined every target, and a
//! feasibility model of which evaluations did. The surrogate solver searches with them, the
//! posterior samples with them; both read the cost the objective defines (the same
//! [`ResidualRule`]s) from their predictions.
//!
//! Inputs are the parameters' unit-hypercube coordinates ([`Space::to_unit`]). An output may
//! be warped ([`Warp`]): u = asinh((a - centre) / scale), centred on the target with a scale
//! of [`WARP_TOLERANCES`] tolerances, so that a value within a few tolerances of its goal is
//! modelled as it is while the far values of a canopy that glides (a correlation's standard
//! error of 13,000 ft for a target of 161 +- 60) are compressed instead of setting the
//! model's variance and length scales for the whole box. Whether it is, the likelihood of
//! the values decides ([`fit_warped`]). A failed
//! evaluation (a run diverged, the coning period undefined because the canopy did not cone)
//! is left out of the target models and counted by the feasibility model alone, so it steers
//! away without distorting the fits.

use crate::config::{Goal, ResidualRule};
use crate::objective::{Evaluation, Space};
use rayon::prelude::*;
use serde::Serialize;
use surrogate::{Feasibility, Hyper, Kriging, KrigingConfig, PredictionError, SurrogateError};

/// The warp's scale in tolerances: within it a value is modelled nearly linearly.
pub const WARP_TOLERANCES: f64 = 4.0;

/// An output warp, u = asinh((a - centre) / scale), or none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "warp", rename_all = "lowercase")]
pub enum Warp {
    /// The values as they are.
    Identity,
    /// u = asinh((a - centre) / scale).
    Asinh {
        /// Where the warp is linear.
        centre: f64,
        /// Its scale.
        scale: f64,
    },
}

impl Warp {
    /// The asinh warp of a target column: centred on its value, bound, or range's middle.
    pub fn of_rule(rule: &ResidualRule) -> Warp {
        let centre = match rule.goal {
            Goal::Value(v) => v,
            Goal::Bounds {
                at_least: Some(lo),
                at_most: Some(hi),
            } => 0.5 * (lo + hi),
            Goal::Bounds {
                at_least: Some(b),
                at_most: None,
            }
            | Goal::Bounds {
                at_least: None,
                at_most: Some(b),
            } => b,
            Goal::Bounds { .. } => 0.0,
        };
        Warp::Asinh {
            centre,
            scale: WARP_TOLERANCES * rule.tolerance,
        }
    }

    /// The asinh warp of a candidate observation: centred on the median of its values.
    pub fn of_values(values: &[f64], tolerance: f64) -> Warp {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        Warp::Asinh {
            centre: sorted.get(sorted.len() / 2).copied().unwrap_or(0.0),
            scale: WARP_TOLERANCES * tolerance,
        }
    }

    /// The warped value.
    pub fn to_u(&self, a: f64) -> f64 {
        match *self {
            Warp::Identity => a,
            Warp::Asinh { centre, scale } => ((a - centre) / scale).asinh(),
        }
    }

    /// The value of a warped one.
    pub fn to_value(&self, u: f64) -> f64 {
        match *self {
            Warp::Identity => u,
            Warp::Asinh { centre, scale } => centre + scale * u.sinh(),
        }
    }

    /// The log-Jacobian ln |du/da| at `a` (for comparing likelihoods of warped and plain
    /// models of the same values).
    pub fn log_jacobian(&self, a: f64) -> f64 {
        match *self {
            Warp::Identity => 0.0,
            Warp::Asinh { centre, scale } => {
                -(scale.ln() + 0.5 * (1.0 + ((a - centre) / scale).powi(2)).ln())
            }
        }
    }

    /// The variance in the value's unit of a warped prediction (mean, variance), by the
    /// derivative at the mean.
    pub fn value_variance(&self, mean: f64, variance: f64) -> f64 {
        match *self {
            Warp::Identity => variance,
            Warp::Asinh { scale, .. } => (scale * mean.cosh()).powi(2) * variance,
        }
    }
}

/// Fits `y` (values at `x`) plain and warped by `warp`, and keeps the model whose likelihood
/// of the values themselves is higher (the warped one's with its log-Jacobian): a smooth
/// response (a point mass's fall rate over the box) is modelled as it is, a heavy-tailed one
/// (a correlation's standard error from 100 to 13,000 ft) warped.
fn fit_warped(
    fit_one: &dyn Fn(&[f64], Option<&Hyper>) -> Result<Kriging, SurrogateError>,
    y: &[f64],
    warp: Warp,
    start: Option<&(Hyper, Warp)>,
    keep: bool,
) -> Result<(Kriging, Warp), SurrogateError> {
    if let (true, Some((hyper, chosen))) = (keep, start) {
        let u: Vec<f64> = y.iter().map(|v| chosen.to_u(*v)).collect();
        return Ok((fit_one(&u, Some(hyper))?, *chosen));
    }
    let hyper_of = |w: Warp| start.filter(|(_, c)| *c == w).map(|(h, _)| h);
    let plain = fit_one(y, hyper_of(Warp::Identity))?;
    let u: Vec<f64> = y.iter().map(|v| warp.to_u(*v)).collect();
    let warped = fit_one(&u, hyper_of(warp))?;
    let jacobian: f64 = y.iter().map(|v| warp.log_jacobian(*v)).sum();
    match (plain.log_likelihood(), warped.log_likelihood()) {
        (Some(a), Some(b)) if b + jacobian > a => Ok((warped, warp)),
        (None, Some(_)) => Ok((warped, warp)),
        _ => Ok((plain, Warp::Identity)),
    }
}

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

/// Hyper-parameters (length scales and noise ratio, and each output's warp) to start (or
/// keep) from, one per model, in the order of [`TargetModels::length_scales`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LengthScales {
    /// Per target column.
    pub targets: Vec<Option<(Hyper, Warp)>>,
    /// Per candidate observation.
    pub observations: Vec<Option<(Hyper, Warp)>>,
    /// The feasibility model's.
    pub feasibility: Option<Hyper>,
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
    /// The output warps, one per target column.
    pub warps: Vec<Warp>,
    targets: Vec<Kriging>,
    observations: Vec<Option<(Kriging, Warp)>>,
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
        Self::fit_with_tolerances(evals, space, rules, &[], options, start, tuning)
    }

    /// [`TargetModels::fit`] with the candidates' tolerances (their warps' scales).
    pub fn fit_with_tolerances(
        evals: &[Evaluation],
        space: &Space,
        rules: &[ResidualRule],
        candidate_tolerances: &[f64],
        options: &ModelOptions,
        start: &LengthScales,
        tuning: Tuning,
    ) -> Result<TargetModels, SurrogateError> {
        let keep_hypers = tuning == Tuning::Keep;
        let ok: Vec<&Evaluation> = evals.iter().filter(|e| e.is_ok()).collect();
        let keep = select(&ok, space, options.max_points);
        let points: Vec<Vec<f64>> = keep.iter().map(|&i| space.to_unit(&ok[i].params)).collect();
        let values: Vec<Vec<f64>> = keep
            .iter()
            .map(|&i| {
                ok[i]
                    .achieved
                    .iter()
                    .map(|a| a.unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        let observed: Vec<Vec<Option<f64>>> =
            keep.iter().map(|&i| ok[i].observed.clone()).collect();
        let one =
            |x: &[Vec<f64>], y: &[f64], start: Option<&Hyper>| -> Result<Kriging, SurrogateError> {
                match (tuning, start) {
                    (Tuning::Keep, Some(hyper)) => options.kriging.fit_fixed(x, y, hyper),
                    (_, start) => options.kriging.fit(x, y, start),
                }
            };
        let columns = rules.len();
        let fitted = (0..columns)
            .into_par_iter()
            .map(|j| {
                let y: Vec<f64> = values.iter().map(|v| v[j]).collect();
                let fit_one = |u: &[f64], h: Option<&Hyper>| one(&points, u, h);
                fit_warped(
                    &fit_one,
                    &y,
                    Warp::of_rule(&rules[j]),
                    start.targets.get(j).and_then(Option::as_ref),
                    keep_hypers,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let (targets, warps): (Vec<Kriging>, Vec<Warp>) = fitted.into_iter().unzip();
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
                let tolerance = candidate_tolerances.get(c).copied().unwrap_or(1.0);
                let fit_one = |u: &[f64], h: Option<&Hyper>| one(&x, u, h);
                fit_warped(
                    &fit_one,
                    &y,
                    Warp::of_values(&y, tolerance),
                    start.observations.get(c).and_then(Option::as_ref),
                    keep_hypers,
                )
                .map(Some)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let all: Vec<&Evaluation> = evals.iter().collect();
        let labelled = select(&all, space, options.max_points);
        let label_points: Vec<Vec<f64>> = labelled
            .iter()
            .map(|&i| space.to_unit(&all[i].params))
            .collect();
        let labels: Vec<bool> = labelled.iter().map(|&i| all[i].is_ok()).collect();
        let feasibility = Feasibility::fit(
            &options.kriging,
            &label_points,
            &labels,
            start.feasibility.as_ref(),
        )?;
        Ok(TargetModels {
            space: space.clone(),
            rules: rules.to_vec(),
            warps,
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
            targets: self
                .targets
                .iter()
                .zip(&self.warps)
                .map(|(m, w)| m.hyper().map(|h| (h, *w)))
                .collect(),
            observations: self
                .observations
                .iter()
                .map(|m| m.as_ref().and_then(|(m, w)| m.hyper().map(|h| (h, *w))))
                .collect(),
            feasibility: self.feasibility.hyper(),
        }
    }

    /// Evaluations the target models were fitted on.
    pub fn points(&self) -> usize {
        self.points.len()
    }

    /// Predictive mean and variance of every target column's warped value ([`Warp`]) at each
    /// unit point: `[point][column]`.
    pub fn predict_warped(
        &self,
        units: &[Vec<f64>],
    ) -> Result<Vec<Vec<(f64, f64)>>, SurrogateError> {
        let per_column = self
            .targets
            .par_iter()
            .map(|m| m.predict(units))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((0..units.len())
            .map(|i| per_column.iter().map(|c| c[i]).collect())
            .collect())
    }

    /// Predictive mean and variance of a new evaluation's warped values (the function's
    /// variance and the noise's): `[point][column]`.
    pub fn predict_warped_observation(
        &self,
        units: &[Vec<f64>],
    ) -> Result<Vec<Vec<(f64, f64)>>, SurrogateError> {
        let per_column = self
            .targets
            .par_iter()
            .map(|m| m.predict_observation(units))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((0..units.len())
            .map(|i| per_column.iter().map(|c| c[i]).collect())
            .collect())
    }

    /// The predicted values (the warped prediction's median, in each column's unit):
    /// `[point][column]`.
    pub fn predict_values(&self, units: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, SurrogateError> {
        let per_column = self
            .targets
            .par_iter()
            .zip(&self.warps)
            .map(|(m, w)| {
                Ok(m.predict_mean(units)?
                    .into_iter()
                    .map(|u| w.to_value(u))
                    .collect::<Vec<f64>>())
            })
            .collect::<Result<Vec<_>, SurrogateError>>()?;
        Ok((0..units.len())
            .map(|i| per_column.iter().map(|c| c[i]).collect())
            .collect())
    }

    /// Predicted value and its variance (both in the candidate's unit) of candidate `c`
    /// (`None` if it had too few values).
    pub fn predict_observation(
        &self,
        c: usize,
        units: &[Vec<f64>],
    ) -> Result<Option<Vec<(f64, f64)>>, SurrogateError> {
        match self.observations.get(c).and_then(Option::as_ref) {
            Some((m, w)) => Ok(Some(
                m.predict(units)?
                    .into_iter()
                    .map(|(mu, var)| (w.to_value(mu), w.value_variance(mu, var)))
                    .collect(),
            )),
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
                let error =
                    self.cross_validated(&self.targets[j], self.warps[j], &self.points, &y)?;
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
    pub fn observation_reports(
        &self,
        names: &[String],
    ) -> Result<Vec<ModelReport>, SurrogateError> {
        let mut out = Vec::new();
        for (c, model) in self.observations.iter().enumerate() {
            let Some((model, warp)) = model else { continue };
            let (x, y): (Vec<Vec<f64>>, Vec<f64>) = self
                .points
                .iter()
                .zip(&self.observed)
                .filter_map(|(p, o)| o.get(c).copied().flatten().map(|v| (p.clone(), v)))
                .unzip();
            let error = self.cross_validated(model, *warp, &x, &y)?;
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

    /// Cross-validated error of a model (of warped values) in the value's unit.
    fn cross_validated(
        &self,
        model: &Kriging,
        warp: Warp,
        x: &[Vec<f64>],
        y: &[f64],
    ) -> Result<PredictionError, SurrogateError> {
        if x.len() < 3 {
            return Ok(PredictionError::between(&[], &[]));
        }
        let u: Vec<f64> = y.iter().map(|v| warp.to_u(*v)).collect();
        let predicted: Vec<f64> = model
            .cross_validate(x, &u)?
            .into_iter()
            .map(|u| warp.to_value(u))
            .collect();
        Ok(PredictionError::between(&predicted, y))
    }
}
