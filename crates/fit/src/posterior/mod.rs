//! `fit FILE --posterior`: the parameters given the targets, sampled on the calibration's
//! surrogates and checked on the real model.
//!
//! The posterior is p(x) ~ prior(x) P(feasible | x) exp(-cost(x) / 2): the cost the
//! objective defines (each residual weight x distance / tolerance, zero inside a bound), so a
//! tolerance acts as one standard deviation; the targets named in `[posterior] leave_out` are
//! left out of it; P(feasible) is the surrogates' probability that the runs finish and define
//! every target (a region where the canopy does not cone has no likelihood). On the Kriging
//! models of the target values ([`crate::surrogates`]) it costs no run to evaluate, so an
//! ensemble sampler ([`sampler`]) draws from it, after real evaluations have been added where
//! it lives (`refine_rounds` rounds of `refine_points`, spread over the draws) and the models
//! refitted. Then `check_draws` draws are re-run through the real model: the surrogates'
//! error there, and how many draws meet the targets, are reported with the posterior, and a
//! warning where the error is large.

pub mod candidates;
pub mod sampler;
pub mod summary;

use crate::config::{Calibration, PosteriorSettings, Prior};
use crate::objective::{Evaluation, Objective};
use crate::surrogates::{distance2, LengthScales, ModelOptions, ModelReport, TargetModels, Tuning};
use candidates::CandidateReport;
use design::rng::DesignRng;
use serde::Serialize;
use summary::{Correlations, ParameterPosterior, TradeOff};
use surrogate::{KrigingConfig, PredictionError};
use sweep::error::{Error, Result};

/// A surrogate whose RMSE on the checked draws exceeds this fraction of its target's
/// tolerance moves the likelihood by more than the tolerance's own weight allows: warned.
pub const LARGE_ERROR_OVER_TOLERANCE: f64 = 0.5;
/// A chain shorter than this many autocorrelation times gives rough estimates (emcee's
/// advice): warned.
pub const CHAIN_AUTOCORRELATION_TIMES: f64 = 50.0;
/// Prior draws per walker from which the walkers' start is resampled.
const START_DRAWS_PER_WALKER: usize = 64;
/// Stream domain of the posterior's own random numbers ("POSTERIO").
const POSTERIOR_DOMAIN: u64 = 0x504F_5354_4552_494F;

/// What the posterior needs of a calibration (or of a test's known problem).
#[derive(Debug, Clone)]
pub struct PosteriorProblem {
    /// Parameter paths.
    pub paths: Vec<String>,
    /// Their priors.
    pub priors: Vec<Prior>,
    /// Which target columns the likelihood uses (the others are left out).
    pub used: Vec<bool>,
    /// The options.
    pub settings: PosteriorSettings,
    /// The candidates' names and tolerances.
    pub candidates: Vec<(String, f64)>,
}

impl PosteriorProblem {
    /// The problem of a calibration.
    pub fn of(cal: &Calibration) -> PosteriorProblem {
        let columns = cal.target_columns();
        PosteriorProblem {
            paths: cal.parameters.iter().map(|p| p.path.clone()).collect(),
            priors: cal.parameters.iter().map(|p| p.prior).collect(),
            used: columns
                .iter()
                .map(|c| !cal.posterior.leave_out.contains(c))
                .collect(),
            settings: cal.posterior.clone(),
            candidates: cal
                .candidates
                .iter()
                .map(|c| (c.name.clone(), c.tolerance))
                .collect(),
        }
    }
}

/// The kept draws, in (chain, step) order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Draws {
    /// The walker of each draw.
    pub chain: Vec<usize>,
    /// Its step after burn-in.
    pub step: Vec<usize>,
    /// Its parameters (original units).
    pub params: Vec<Vec<f64>>,
}

impl Draws {
    /// Number of draws.
    pub fn len(&self) -> usize {
        self.params.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }
}

/// The sampler's own figures.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SamplerReport {
    /// Walkers.
    pub walkers: usize,
    /// Burn-in steps per walker.
    pub burn_in: usize,
    /// Kept steps per walker.
    pub kept_steps: usize,
    /// Fraction of moves accepted.
    pub acceptance_fraction: f64,
    /// The largest autocorrelation time of any parameter (steps).
    pub max_autocorrelation_time: Option<f64>,
    /// The smallest effective sample size of any parameter.
    pub min_effective_sample_size: Option<f64>,
    /// The largest split R-hat of any parameter.
    pub max_r_hat: Option<f64>,
}

/// One target column on the checked draws.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ColumnCheck {
    /// The column.
    pub column: String,
    /// Whether the likelihood uses it.
    pub in_likelihood: bool,
    /// Surrogate against real, RMSE (the column's unit).
    pub rmse: f64,
    /// Largest absolute error.
    pub max_abs_error: f64,
    /// RMSE over the target's tolerance.
    pub rmse_over_tolerance: f64,
}

/// The posterior's draws re-run through the real model.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RealCheck {
    /// Draws re-run.
    pub draws: usize,
    /// Of them, runs that failed or left a target undefined.
    pub failed: usize,
    /// Of them, draws that meet every target of the likelihood.
    pub meet_targets: usize,
    /// Per target column, the surrogate's error on the draws that ran.
    pub columns: Vec<ColumnCheck>,
    /// Per candidate, the surrogate's error on those draws.
    pub candidates: Vec<ColumnCheck>,
    /// Mean absolute difference of the log-likelihood, surrogate against real.
    pub mean_abs_log_likelihood_error: f64,
}

/// The posterior in `fit.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PosteriorReport {
    /// Draws kept (rows of `posterior.parquet`).
    pub draws: usize,
    /// Seed.
    pub seed: u64,
    /// Target columns left out of the likelihood.
    pub left_out: Vec<String>,
    /// Per parameter.
    pub parameters: Vec<ParameterPosterior>,
    /// The correlation matrix.
    pub correlation: Correlations,
    /// The parameters the targets fix (sd under a third of the prior's).
    pub fixed: Vec<String>,
    /// The parameters they leave loose.
    pub loose: Vec<String>,
    /// The pairs that trade off.
    pub trade_offs: Vec<TradeOff>,
    /// The plain table, in words.
    pub table: Vec<String>,
    /// The sampler.
    pub sampler: SamplerReport,
    /// The surrogates the draws came from: evaluations and cross-validated error.
    pub surrogates: Vec<ModelReport>,
    /// Real evaluations added where the posterior lives.
    pub refinement_evaluations: usize,
    /// The check on the real model.
    pub real_check: RealCheck,
    /// Candidate observations, best first.
    pub candidates: Vec<CandidateReport>,
    /// What to be wary of.
    pub warnings: Vec<String>,
}

/// The posterior's report and its draws.
#[derive(Debug, Clone)]
pub struct PosteriorOutcome {
    /// For `fit.json`.
    pub report: PosteriorReport,
    /// For `posterior.parquet`.
    pub draws: Draws,
}

/// The posterior of a calibration, on `objective` (whose evaluations so far are the search's).
pub fn run(
    cal: &Calibration,
    objective: &Objective,
    bar: &indicatif::ProgressBar,
) -> Result<PosteriorOutcome> {
    run_on(&PosteriorProblem::of(cal), objective, bar)
}

fn internal(e: surrogate::SurrogateError) -> Error {
    Error::Internal(format!("posterior surrogates: {e}"))
}

/// The surrogates' log-posterior at points `xs` (original units).
struct Density<'m> {
    models: &'m TargetModels,
    problem: &'m PosteriorProblem,
}

impl Density<'_> {
    fn log_density(&self, xs: &[Vec<f64>]) -> Vec<f64> {
        let space = &self.models.space;
        let prior: Vec<f64> = xs
            .iter()
            .map(|x| {
                x.iter()
                    .enumerate()
                    .map(|(i, v)| {
                        self.problem.priors[i].log_density(*v, space.low[i], space.high[i])
                    })
                    .sum()
            })
            .collect();
        let inside: Vec<usize> = (0..xs.len()).filter(|&i| prior[i].is_finite()).collect();
        let units: Vec<Vec<f64>> = inside.iter().map(|&i| space.to_unit(&xs[i])).collect();
        let mut out = vec![f64::NEG_INFINITY; xs.len()];
        if units.is_empty() {
            return out;
        }
        let (Ok(means), Ok(feasible)) = (
            self.models.predict_values(&units),
            self.models.feasibility(&units),
        ) else {
            return out;
        };
        for (n, &i) in inside.iter().enumerate() {
            out[i] = prior[i] + feasible[n].ln() - 0.5 * self.cost_used(&means[n]);
        }
        out
    }

    /// The cost of predicted values over the columns the likelihood uses.
    fn cost_used(&self, values: &[f64]) -> f64 {
        values
            .iter()
            .zip(&self.models.rules)
            .zip(&self.problem.used)
            .filter(|(_, used)| **used)
            .map(|((v, r), _)| r.residual(*v).powi(2))
            .sum()
    }
}

/// The posterior of any problem on `objective`.
pub fn run_on(
    problem: &PosteriorProblem,
    objective: &Objective,
    bar: &indicatif::ProgressBar,
) -> Result<PosteriorOutcome> {
    let s = &problem.settings;
    let space = objective.space();
    let rules = objective.rules();
    let columns = objective.column_names();
    let d = space.dim();
    objective.open_for_sampling(s.refine_rounds * s.refine_points + s.check_draws);
    let options = ModelOptions {
        kriging: KrigingConfig::default(),
        max_points: s.surrogate_points,
    };
    let say = |line: String| {
        if bar.is_hidden() {
            return;
        }
        bar.println(line);
    };
    let tolerances: Vec<f64> = problem.candidates.iter().map(|c| c.1).collect();
    let fit = |scales: &LengthScales| {
        TargetModels::fit_with_tolerances(
            &objective.evaluations(),
            &space,
            &rules,
            &tolerances,
            &options,
            scales,
            Tuning::Search,
        )
        .map_err(internal)
    };
    let mut models = fit(&LengthScales::default())?;
    let search_evaluations = objective.len();
    let short = (s.burn_in / 2).clamp(100, 500);
    for round in 0..s.refine_rounds {
        let density = Density {
            models: &models,
            problem,
        };
        let walkers = start_walkers(&density, problem, &space, s.walkers, s.seed, round as u64)?;
        let chains = sampler::sample(
            &|xs| density.log_density(xs),
            walkers,
            short,
            short,
            stream(s.seed, 10 + round as u64),
        );
        let flat: Vec<Vec<f64>> = chains.points.iter().flatten().cloned().collect();
        let lp: Vec<f64> = chains.log_density.iter().flatten().copied().collect();
        let points = spread_over(
            &flat,
            &lp,
            &objective.evaluations(),
            &space,
            s.refine_points,
        );
        say(format!(
            "posterior: refinement round {} of {}: {} real evaluations where the draws are",
            round + 1,
            s.refine_rounds,
            points.len()
        ));
        objective
            .evaluations_at(&points)
            .map_err(|stop| Error::Internal(format!("posterior refinement stopped: {stop}")))?;
        models = fit(&models.length_scales())?;
    }
    let refinement_evaluations = objective.len() - search_evaluations;
    let density = Density {
        models: &models,
        problem,
    };
    let kept = s.draws.div_ceil(s.walkers);
    let walkers = start_walkers(&density, problem, &space, s.walkers, s.seed, 1_000)?;
    say(format!(
        "posterior: {} walkers, {} burn-in and {kept} kept steps on the surrogates",
        s.walkers, s.burn_in
    ));
    let chains = sampler::sample(
        &|xs| density.log_density(xs),
        walkers,
        s.burn_in,
        kept,
        stream(s.seed, 2_000),
    );
    let draws = Draws {
        chain: (0..s.walkers)
            .flat_map(|w| std::iter::repeat_n(w, kept))
            .collect(),
        step: (0..s.walkers).flat_map(|_| 0..kept).collect(),
        params: chains.points.iter().flatten().cloned().collect(),
    };
    let mut warnings = Vec::new();
    let (parameters, sampler_report) = describe(problem, &space, &chains, &draws, &mut warnings);
    let correlation = summary::correlations(&problem.paths, &draws.params);
    let trade_offs = summary::trade_offs(&correlation);
    let table = summary::table(&parameters, &trade_offs);
    let surrogates = models.target_reports(&columns).map_err(internal)?;
    // The check: draws spread evenly through a seeded shuffle, re-run for real.
    let check = check_points(&draws, s.check_draws, s.seed);
    say(format!(
        "posterior: {} draws re-run through the real model",
        check.len()
    ));
    let real = objective
        .evaluations_at(&check)
        .map_err(|stop| Error::Internal(format!("posterior check stopped: {stop}")))?;
    let real_check = compare(
        &models,
        problem,
        &rules,
        &columns,
        &check,
        &real,
        &mut warnings,
    )?;
    let loose: Vec<String> = parameters
        .iter()
        .filter(|p| p.identified == "loose")
        .map(|p| p.path.clone())
        .collect();
    let fixed: Vec<String> = parameters
        .iter()
        .filter(|p| p.identified == "fixed")
        .map(|p| p.path.clone())
        .collect();
    let candidates = candidates::rank(
        &models,
        problem,
        &draws,
        &parameters,
        &real_check,
        stream(s.seed, 3_000),
    )
    .map_err(internal)?;
    for w in candidates.iter().flat_map(|c| c.warning.clone()) {
        warnings.push(w);
    }
    let _ = d;
    Ok(PosteriorOutcome {
        report: PosteriorReport {
            draws: draws.len(),
            seed: s.seed,
            left_out: s.leave_out.clone(),
            parameters,
            correlation,
            fixed,
            loose,
            trade_offs,
            table,
            sampler: sampler_report,
            surrogates,
            refinement_evaluations,
            real_check,
            candidates,
            warnings,
        },
        draws,
    })
}

fn stream(seed: u64, index: u64) -> u64 {
    design::rng::stream_seed(seed, POSTERIOR_DOMAIN, index)
}

/// The walkers' start: prior draws resampled by their posterior weight (sampling
/// importance resampling), each walker at a distinct draw, so the burn-in starts in the
/// posterior's region rather than a ball the user chose.
fn start_walkers(
    density: &Density,
    problem: &PosteriorProblem,
    space: &crate::objective::Space,
    walkers: usize,
    seed: u64,
    round: u64,
) -> Result<Vec<Vec<f64>>> {
    let mut rng = DesignRng::for_stream(seed, POSTERIOR_DOMAIN, 100_000 + round);
    let n = walkers * START_DRAWS_PER_WALKER;
    let candidates: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            (0..space.dim())
                .map(|i| {
                    let p = (rng.unit_f64() + 0.5 / (1u64 << 53) as f64).min(1.0 - f64::EPSILON);
                    summary::prior_quantile(problem.priors[i], space.low[i], space.high[i], p)
                })
                .collect()
        })
        .collect();
    let lp = density.log_density(&candidates);
    let top = lp
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return Err(Error::Internal(
            "posterior: no prior draw has a finite posterior density on the surrogates (every region predicted to fail?)".into(),
        ));
    }
    let weights: Vec<f64> = lp
        .iter()
        .map(|v| if v.is_finite() { (v - top).exp() } else { 0.0 })
        .collect();
    let total: f64 = weights.iter().sum();
    // Systematic resampling without repeats: walk the cumulative weights at even steps.
    let mut chosen: Vec<usize> = Vec::with_capacity(walkers);
    let offset = rng.unit_f64();
    let mut cumulative = 0.0;
    let mut next = offset * total / walkers as f64;
    for (i, w) in weights.iter().enumerate() {
        cumulative += w;
        while cumulative > next && chosen.len() < walkers {
            if chosen.last() != Some(&i) {
                chosen.push(i);
            }
            next += total / walkers as f64;
        }
    }
    // Fill with the next-best distinct draws where the weight sat on few.
    let mut order: Vec<usize> = (0..n).filter(|&i| weights[i] > 0.0).collect();
    order.sort_by(|&a, &b| lp[b].total_cmp(&lp[a]).then(a.cmp(&b)));
    for i in order {
        if chosen.len() >= walkers {
            break;
        }
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    if chosen.len() < walkers {
        return Err(Error::Internal(format!(
            "posterior: only {} of {n} prior draws have a finite density on the surrogates, fewer than the {walkers} walkers",
            chosen.len()
        )));
    }
    chosen.sort_unstable();
    Ok(chosen.into_iter().map(|i| candidates[i].clone()).collect())
}

/// `count` of the draws to evaluate for real: the most probable one, then again and again
/// the one farthest (unit coordinates) from every evaluation and every draw chosen.
fn spread_over(
    draws: &[Vec<f64>],
    lp: &[f64],
    evals: &[Evaluation],
    space: &crate::objective::Space,
    count: usize,
) -> Vec<Vec<f64>> {
    let step = (draws.len() / 2_000).max(1);
    let pool: Vec<usize> = (0..draws.len()).step_by(step).collect();
    let units: Vec<Vec<f64>> = pool.iter().map(|&i| space.to_unit(&draws[i])).collect();
    let mut taken: Vec<Vec<f64>> = evals.iter().map(|e| space.to_unit(&e.params)).collect();
    let mut out = Vec::new();
    if let Some(best) =
        (0..pool.len()).max_by(|&a, &b| lp[pool[a]].total_cmp(&lp[pool[b]]).then(b.cmp(&a)))
    {
        if taken.iter().all(|t| distance2(t, &units[best]) > 1e-12) {
            taken.push(units[best].clone());
            out.push(draws[pool[best]].clone());
        }
    }
    let mut nearest: Vec<f64> = units
        .iter()
        .map(|u| {
            taken
                .iter()
                .map(|t| distance2(u, t))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    while out.len() < count {
        let Some(far) = (0..pool.len())
            .filter(|&i| nearest[i] > 1e-12)
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)))
        else {
            break;
        };
        out.push(draws[pool[far]].clone());
        for i in 0..pool.len() {
            nearest[i] = nearest[i].min(distance2(&units[i], &units[far]));
        }
    }
    out
}

/// Per-parameter summaries and the sampler's figures, with warnings for short chains.
fn describe(
    problem: &PosteriorProblem,
    space: &crate::objective::Space,
    chains: &sampler::Chains,
    draws: &Draws,
    warnings: &mut Vec<String>,
) -> (Vec<ParameterPosterior>, SamplerReport) {
    let kept = chains.points.first().map_or(0, Vec::len);
    let mut parameters = Vec::new();
    for (i, path) in problem.paths.iter().enumerate() {
        let mut values: Vec<f64> = draws.params.iter().map(|x| x[i]).collect();
        let (mean, sd) = summary::mean_sd(&values);
        values.sort_by(f64::total_cmp);
        let prior = problem.priors[i];
        let prior_sd = summary::prior_sd(prior, space.low[i], space.high[i]);
        let series = sampler::coordinate(chains, i);
        let tau = sampler::autocorrelation_time(&series);
        let ratio = sd / prior_sd;
        parameters.push(ParameterPosterior {
            path: path.clone(),
            low: space.low[i],
            high: space.high[i],
            mean,
            sd,
            q05: summary::quantile(&values, 0.05),
            q50: summary::quantile(&values, 0.5),
            q95: summary::quantile(&values, 0.95),
            prior: prior.name().into(),
            prior_sd,
            sd_ratio: ratio,
            identified: summary::identified(ratio).into(),
            autocorrelation_time: tau,
            effective_sample_size: tau.map(|t| draws.len() as f64 / t),
            r_hat: sampler::split_r_hat(&series),
        });
    }
    let max_tau = parameters
        .iter()
        .filter_map(|p| p.autocorrelation_time)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.max(t))));
    let min_ess = parameters
        .iter()
        .filter_map(|p| p.effective_sample_size)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
    let max_r = parameters
        .iter()
        .filter_map(|p| p.r_hat)
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.max(t))));
    if let Some(tau) = max_tau {
        if (kept as f64) < CHAIN_AUTOCORRELATION_TIMES * tau {
            warnings.push(format!("the chains are {kept} steps long, under {CHAIN_AUTOCORRELATION_TIMES} autocorrelation times ({tau:.0} steps): the quantiles are rough; raise [posterior] draws"));
        }
    }
    if let Some(r) = max_r.filter(|r| *r > 1.05) {
        warnings.push(format!("split R-hat {r:.3} (above 1.05): the walkers have not mixed; raise [posterior] burn_in"));
    }
    (
        parameters,
        SamplerReport {
            walkers: chains.points.len(),
            burn_in: problem.settings.burn_in,
            kept_steps: kept,
            acceptance_fraction: chains.acceptance,
            max_autocorrelation_time: max_tau,
            min_effective_sample_size: min_ess,
            max_r_hat: max_r,
        },
    )
}

/// `count` distinct draws to re-run: the first of a seeded permutation of the draws (a
/// walker that stayed put repeats its point; a repeat is skipped).
fn check_points(draws: &Draws, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut order: Vec<usize> = (0..draws.len()).collect();
    DesignRng::for_stream(seed, POSTERIOR_DOMAIN, 200_000).shuffle(&mut order);
    let mut seen = std::collections::HashSet::new();
    let mut out: Vec<Vec<f64>> = Vec::new();
    for i in order {
        if out.len() == count {
            break;
        }
        let key: Vec<u64> = draws.params[i].iter().map(|v| v.to_bits()).collect();
        if seen.insert(key) {
            out.push(draws.params[i].clone());
        }
    }
    out
}

/// The surrogates' predictions at the checked draws against the real runs.
fn compare(
    models: &TargetModels,
    problem: &PosteriorProblem,
    rules: &[crate::config::ResidualRule],
    columns: &[String],
    points: &[Vec<f64>],
    real: &[Evaluation],
    warnings: &mut Vec<String>,
) -> Result<RealCheck> {
    let space = &models.space;
    let ran: Vec<usize> = (0..real.len()).filter(|&i| real[i].is_ok()).collect();
    let units: Vec<Vec<f64>> = ran.iter().map(|&i| space.to_unit(&points[i])).collect();
    let predicted = models.predict_values(&units).map_err(internal)?;
    let mut column_checks = Vec::new();
    for (j, column) in columns.iter().enumerate() {
        let p: Vec<f64> = predicted.iter().map(|v| v[j]).collect();
        let a: Vec<f64> = ran
            .iter()
            .map(|&i| real[i].achieved[j].unwrap_or(f64::NAN))
            .collect();
        let e = PredictionError::between(&p, &a);
        let over = e.rmse / rules[j].tolerance;
        if problem.used[j] && over > LARGE_ERROR_OVER_TOLERANCE {
            warnings.push(format!("the surrogate of {column} is off by {:.3} (RMSE) on the real runs of the checked draws, {over:.2} of its tolerance: the posterior is rough along it", e.rmse));
        }
        column_checks.push(ColumnCheck {
            column: column.clone(),
            in_likelihood: problem.used[j],
            rmse: e.rmse,
            max_abs_error: e.max_abs,
            rmse_over_tolerance: over,
        });
    }
    let mut candidate_checks = Vec::new();
    for (c, (name, tolerance)) in problem.candidates.iter().enumerate() {
        let Some(pred) = models.predict_observation(c, &units).map_err(internal)? else {
            continue;
        };
        let pairs: Vec<(f64, f64)> = pred
            .iter()
            .zip(&ran)
            .filter_map(|((m, _), &i)| real[i].observed.get(c).copied().flatten().map(|a| (*m, a)))
            .collect();
        let (p, a): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        let e = PredictionError::between(&p, &a);
        candidate_checks.push(ColumnCheck {
            column: name.clone(),
            in_likelihood: false,
            rmse: e.rmse,
            max_abs_error: e.max_abs,
            rmse_over_tolerance: e.rmse / tolerance,
        });
    }
    let failed = real.len() - ran.len();
    if failed * 4 > real.len() {
        warnings.push(format!("{failed} of {} checked draws failed on the real model (the feasibility surrogate missed them): the posterior reaches into a region where the runs fail", real.len()));
    }
    let used_cost = |values: &[f64]| -> f64 {
        values
            .iter()
            .zip(rules)
            .zip(&problem.used)
            .filter(|(_, u)| **u)
            .map(|((v, r), _)| r.residual(*v).powi(2))
            .sum()
    };
    let meet_targets = ran
        .iter()
        .filter(|&&i| {
            real[i]
                .achieved
                .iter()
                .zip(rules)
                .zip(&problem.used)
                .all(|((a, r), u)| !*u || a.is_some_and(|a| r.met(a)))
        })
        .count();
    let ll_errors: Vec<f64> = ran
        .iter()
        .zip(&predicted)
        .map(|(&i, p)| {
            let a: Vec<f64> = real[i]
                .achieved
                .iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect();
            0.5 * (used_cost(&a) - used_cost(p)).abs()
        })
        .collect();
    Ok(RealCheck {
        draws: real.len(),
        failed,
        meet_targets,
        columns: column_checks,
        candidates: candidate_checks,
        mean_abs_log_likelihood_error: ll_errors.iter().sum::<f64>()
            / ll_errors.len().max(1) as f64,
    })
}
