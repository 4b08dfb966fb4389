//! The surrogate solver (`solver = "surrogate"`): efficient global optimisation of the
//! calibration's least-squares cost with Kriging models of its target values.
//!
//! 1. A space-filling start: the file's initial point and a maximin Latin hypercube (the
//!    best of [`LHS_TRIES`] seeded hypercubes by their smallest distance), evaluated for real.
//! 2. Then, until the budget is spent or every target is met: Kriging models of each target
//!    column over the evaluations that defined every target, and of which evaluations did
//!    ([`crate::surrogates`]); the next evaluation (or batch) where the expected improvement
//!    of the cost, times the probability of a defined result, is largest.
//!
//! Expected improvement of a composite cost (Jones, Schonlau & Welch 1998, "Efficient global
//! optimization of expensive black-box functions", J. Global Optim. 13; for a cost that is a
//! function of several modelled outputs, as in Astudillo & Frazier 2019, "Bayesian
//! optimization of composite functions", ICML): the cost sum_j r_j(y_j)^2 of the models'
//! predictive distributions has no closed-form improvement, so it is estimated with
//! [`EI_SAMPLES`] common normal draws per column (the same draws for every candidate point, so
//! candidates compare without noise). A batch of more than one point is chosen by the
//! "kriging believer" heuristic (Ginsbourger, Le Riche & Carraro 2010): each chosen point's
//! predicted values join the models as if observed before the next is chosen.
//!
//! Determinism: every random number comes from the calibration's seed and the iteration
//! (`design::rng` streams); the models are functions of the evaluations; so the search
//! follows one path on any thread count, and `--resume` retraces it from the journal.

use crate::objective::{Evaluation, Objective, Space, Stop};
use crate::solvers::Termination;
use crate::surrogates::{distance2, LengthScales, ModelOptions, TargetModels, Tuning};
use design::rng::DesignRng;
use surrogate::KrigingConfig;
use sweep::error::{Error, Result};

/// Seeded Latin hypercubes tried for the start; the one whose closest two points are
/// farthest apart is used.
pub const LHS_TRIES: usize = 20;
/// Normal draws per column for the expected improvement.
pub const EI_SAMPLES: usize = 64;
/// Uniform candidate points per choice.
const GLOBAL_CANDIDATES: usize = 600;
/// Best evaluations around which local candidates are drawn.
const LOCAL_CENTRES: usize = 5;
/// Local candidates per centre and scale.
const LOCAL_CANDIDATES: usize = 40;
/// Scales (in unit coordinates) of the local candidates.
const LOCAL_SCALES: [f64; 3] = [0.1, 0.03, 0.01];
/// A candidate closer than this (unit coordinates) to an evaluated point is not proposed.
const MIN_SEPARATION: f64 = 1e-3;
/// Stream domain of the search's random numbers ("SURROGAT").
const SEARCH_DOMAIN: u64 = 0x5355_5252_4F47_4154;

/// How the search runs.
#[derive(Debug, Clone)]
pub struct SearchSettings {
    /// Evaluations of the space-filling start (including the initial point).
    pub initial_design: usize,
    /// Evaluations chosen per iteration.
    pub batch: usize,
    /// Seed.
    pub seed: u64,
    /// Model options.
    pub models: ModelOptions,
}

impl SearchSettings {
    /// The defaults for `d` parameters, a budget and `scenarios` per evaluation: a start of
    /// 2 d + 1 points (at most half the budget), and batches that keep two cores busy when an
    /// evaluation has fewer than two scenarios to run in parallel.
    pub fn defaults(d: usize, budget: usize, scenarios: usize, seed: u64) -> SearchSettings {
        SearchSettings {
            initial_design: (2 * d + 1).clamp(2, (budget / 2).max(2)),
            batch: if scenarios >= 2 { 1 } else { 2 },
            seed,
            models: ModelOptions::default(),
        }
    }
}

/// The start: the initial point first, then the most spread of [`LHS_TRIES`] hypercubes.
pub fn start_design(space: &Space, n: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    let d = space.dim();
    let mut points = vec![space.initial.clone()];
    if n <= 1 {
        return Ok(points);
    }
    let initial = space.to_unit(&space.initial);
    let mut best: Option<(f64, Vec<Vec<f64>>)> = None;
    for t in 0..LHS_TRIES as u64 {
        let lhs = design::lhs(n - 1, d, design::rng::stream_seed(seed, SEARCH_DOMAIN, t))
            .map_err(|e| Error::Internal(format!("start design: {e}")))?;
        let mut all = lhs.clone();
        all.push(initial.clone());
        let closest = min_distance2(&all);
        if best.as_ref().is_none_or(|(c, _)| closest > *c) {
            best = Some((closest, lhs));
        }
    }
    let (_, lhs) = best.expect("at least one try");
    points.extend(lhs.iter().map(|u| space.from_unit(u)));
    Ok(points)
}

fn min_distance2(points: &[Vec<f64>]) -> f64 {
    let mut closest = f64::INFINITY;
    for i in 0..points.len() {
        for j in 0..i {
            closest = closest.min(distance2(&points[i], &points[j]));
        }
    }
    closest
}

/// Runs the search on `objective` until its budget is spent or every target is met.
pub fn run(objective: &Objective, settings: &SearchSettings) -> Result<Termination> {
    let space = objective.space();
    let rules = objective.rules();
    let start = start_design(
        &space,
        settings.initial_design.min(objective.max_evaluations()),
        settings.seed,
    )?;
    if let Err(stop) = objective.evaluations_at(&start) {
        return Ok(stopped(stop, objective));
    }
    let mut scales = LengthScales::default();
    let mut searched_at: Option<usize> = None;
    let d = space.dim();
    for iteration in 0u64.. {
        let evals = objective.evaluations();
        let ok = evals.iter().filter(|e| e.is_ok()).count();
        // The length scales are searched at the start and again after every d new defined
        // evaluations; in between they are kept (one factorisation per model).
        let tuning = match searched_at {
            Some(n) if ok < n + d.max(2) => Tuning::Keep,
            _ => Tuning::Search,
        };
        let next = if ok >= 2 {
            let options = ModelOptions {
                kriging: KrigingConfig {
                    restarts: if searched_at.is_none() {
                        settings.models.kriging.restarts
                    } else {
                        2
                    },
                    ..settings.models.kriging.clone()
                },
                ..settings.models.clone()
            };
            let models = TargetModels::fit(&evals, &space, &rules, &options, &scales, tuning)
                .map_err(|e| Error::Internal(format!("surrogate models: {e}")))?;
            if tuning == Tuning::Search {
                searched_at = Some(ok);
            }
            scales = models.length_scales();
            choose(&models, &evals, settings, iteration)?
        } else {
            // Too few defined evaluations for a model: fill the space.
            fill(&space, &evals, settings.batch, settings.seed, iteration)
        };
        if next.is_empty() {
            return Ok(Termination {
                reason: "surrogate search: no new point left to evaluate".into(),
                targets_met: objective.best().is_some_and(|b| b.within_tolerance),
            });
        }
        if let Err(stop) = objective.evaluations_at(&next) {
            return Ok(stopped(stop, objective));
        }
    }
    unreachable!("the loop ends by its returns")
}

/// The models of the search's end, fitted on all its evaluations, with their
/// cross-validated errors (for `fit.json`).
pub fn final_models(
    objective: &Objective,
    settings: &SearchSettings,
) -> Result<Vec<crate::surrogates::ModelReport>> {
    let evals = objective.evaluations();
    if evals.iter().filter(|e| e.is_ok()).count() < 3 {
        return Ok(Vec::new());
    }
    let models = TargetModels::fit(
        &evals,
        &objective.space(),
        &objective.rules(),
        &settings.models,
        &LengthScales::default(),
        Tuning::Search,
    )
    .map_err(|e| Error::Internal(format!("surrogate models: {e}")))?;
    models
        .target_reports(&objective.column_names())
        .map_err(|e| Error::Internal(format!("surrogate models: {e}")))
}

fn stopped(stop: Stop, objective: &Objective) -> Termination {
    match stop {
        Stop::TargetsMet => Termination {
            reason: "targets met: every target within its tolerance".into(),
            targets_met: true,
        },
        Stop::Budget => Termination {
            reason: "max_evaluations reached".into(),
            targets_met: objective.best().is_some_and(|b| b.within_tolerance),
        },
    }
}

/// Points farthest from every evaluation (when no model can be fitted yet).
fn fill(
    space: &Space,
    evals: &[Evaluation],
    count: usize,
    seed: u64,
    iteration: u64,
) -> Vec<Vec<f64>> {
    let mut rng = DesignRng::for_stream(seed, SEARCH_DOMAIN ^ 0xF111, iteration);
    let mut taken: Vec<Vec<f64>> = evals.iter().map(|e| space.to_unit(&e.params)).collect();
    let mut out = Vec::new();
    for _ in 0..count {
        let best = (0..GLOBAL_CANDIDATES)
            .map(|_| {
                (0..space.dim())
                    .map(|_| rng.unit_f64())
                    .collect::<Vec<f64>>()
            })
            .max_by(|a, b| nearest(a, &taken).total_cmp(&nearest(b, &taken)))
            .expect("candidates");
        taken.push(best.clone());
        out.push(space.from_unit(&best));
    }
    out
}

fn nearest(u: &[f64], points: &[Vec<f64>]) -> f64 {
    points
        .iter()
        .map(|p| distance2(u, p))
        .fold(f64::INFINITY, f64::min)
}

/// Standard normal draws for the expected improvement: `[sample][column]`, the same for
/// every candidate of one iteration.
fn normal_draws(columns: usize, rng: &mut DesignRng) -> Vec<Vec<f64>> {
    (0..EI_SAMPLES)
        .map(|_| {
            (0..columns)
                .map(|_| {
                    // (0, 1) open: the quantile of 0 is -inf.
                    let u = (rng.unit_f64() + 0.5 / (1u64 << 53) as f64).min(1.0 - f64::EPSILON);
                    design::normal_quantile(u)
                })
                .collect()
        })
        .collect()
}

/// What an evaluation is chosen for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Aim {
    /// The expected improvement of its cost over the best observed.
    Improvement,
    /// The probability that it meets every target some evaluation has met.
    Meeting,
}

/// The acquisition at each unit point, times P(feasible): the expected improvement of a new
/// evaluation's cost over `best_cost` ([`Aim::Improvement`]), or the probability that it
/// meets every target in `reached` ([`Aim::Meeting`]); both with the scatter a fitted noise
/// ratio says a new evaluation carries.
fn acquisition(
    models: &TargetModels,
    units: &[Vec<f64>],
    aim: Aim,
    best_cost: f64,
    reached: &[bool],
    draws: &[Vec<f64>],
) -> Result<Vec<f64>> {
    let internal =
        |e: surrogate::SurrogateError| Error::Internal(format!("surrogate prediction: {e}"));
    let predicted = models.predict_warped_observation(units).map_err(internal)?;
    let feasible = models.feasibility(units).map_err(internal)?;
    let mut values = vec![0.0; models.rules.len()];
    let windows: Vec<(f64, f64)> = models
        .rules
        .iter()
        .zip(&models.warps)
        .map(|(rule, warp)| {
            let (lo, hi) = met_interval(rule);
            (warp.to_u(lo), warp.to_u(hi))
        })
        .collect();
    Ok(predicted
        .iter()
        .zip(&feasible)
        .map(|(columns, p)| match aim {
            Aim::Improvement => {
                let improvement: f64 = draws
                    .iter()
                    .map(|z| {
                        for (j, ((m, v), z)) in columns.iter().zip(z).enumerate() {
                            values[j] = models.warps[j].to_value(m + v.max(0.0).sqrt() * z);
                        }
                        (best_cost - models.cost_of(&values)).max(0.0)
                    })
                    .sum::<f64>()
                    / draws.len() as f64;
                p * improvement
            }
            Aim::Meeting => {
                let meeting: f64 = columns
                    .iter()
                    .zip(&windows)
                    .zip(reached)
                    .filter(|(_, r)| **r)
                    .map(|(((m, v), (lo, hi)), _)| {
                        let s = v.max(1e-300).sqrt();
                        design::normal_cdf((hi - m) / s) - design::normal_cdf((lo - m) / s)
                    })
                    .product();
                p * meeting
            }
        })
        .collect())
}

/// The values that meet a rule's goal, as an interval (open ends infinite).
fn met_interval(rule: &crate::config::ResidualRule) -> (f64, f64) {
    match rule.goal {
        crate::config::Goal::Value(v) => (v - rule.tolerance, v + rule.tolerance),
        crate::config::Goal::Bounds { at_least, at_most } => (
            at_least.unwrap_or(f64::NEG_INFINITY),
            at_most.unwrap_or(f64::INFINITY),
        ),
    }
}

/// How many of its targets an evaluation meets (-1 when it failed).
pub fn targets_met(e: &Evaluation, rules: &[crate::config::ResidualRule]) -> i64 {
    if !e.is_ok() {
        return -1;
    }
    e.achieved
        .iter()
        .zip(rules)
        .filter(|(a, r)| a.is_some_and(|a| r.met(a)))
        .count() as i64
}

/// The next batch of points to evaluate. Picks alternate between the two aims: the cost's
/// improvement keeps the search global; meeting the targets already reached (each reached
/// by some evaluation, perhaps not together) aims at the calibration's success criterion,
/// and, where a target scatters, at the middle of its tolerance rather than the edge the
/// cost's slope toward an unreachable target leans on.
fn choose(
    models: &TargetModels,
    evals: &[Evaluation],
    settings: &SearchSettings,
    iteration: u64,
) -> Result<Vec<Vec<f64>>> {
    let space = &models.space;
    let d = space.dim();
    let mut rng = DesignRng::for_stream(settings.seed, SEARCH_DOMAIN, 1_000_000 + iteration);
    let draws = normal_draws(models.rules.len(), &mut rng);
    let rules = &models.rules;
    let mut ok: Vec<&Evaluation> = evals.iter().filter(|e| e.is_ok()).collect();
    ok.sort_by(|a, b| {
        a.cost
            .total_cmp(&b.cost)
            .then(a.evaluation.cmp(&b.evaluation))
    });
    // The improvement is that of a new evaluation's cost over the best observed, with the
    // scatter a fitted noise ratio says an evaluation carries: the calibration's answer is a
    // real evaluation, and where a target scatters (a pooled correlation of 25 chaotic
    // descents) a new one near a good point can read better by that scatter alone.
    let best_cost = ok.first().map_or(f64::INFINITY, |e| e.cost);
    let reached: Vec<bool> = (0..rules.len())
        .map(|j| {
            ok.iter()
                .any(|e| e.achieved[j].is_some_and(|a| rules[j].met(a)))
        })
        .collect();
    let mut most_met: Vec<&Evaluation> = ok.clone();
    most_met.sort_by(|a, b| {
        targets_met(b, rules)
            .cmp(&targets_met(a, rules))
            .then(a.cost.total_cmp(&b.cost))
            .then(a.evaluation.cmp(&b.evaluation))
    });
    let mut taken: Vec<Vec<f64>> = evals.iter().map(|e| space.to_unit(&e.params)).collect();
    let mut believed = models.clone();
    let mut believed_evals: Vec<Evaluation> = evals.to_vec();
    let mut out = Vec::new();
    for pick in 0..settings.batch {
        let aim = if (iteration + pick as u64) % 2 == 1 && reached.iter().any(|r| *r) {
            Aim::Meeting
        } else {
            Aim::Improvement
        };
        let mut candidates: Vec<Vec<f64>> = (0..GLOBAL_CANDIDATES)
            .map(|_| (0..d).map(|_| rng.unit_f64()).collect())
            .collect();
        let centres = match aim {
            Aim::Improvement => &ok,
            Aim::Meeting => &most_met,
        };
        for centre in centres.iter().take(LOCAL_CENTRES) {
            let c = space.to_unit(&centre.params);
            for scale in LOCAL_SCALES {
                for _ in 0..LOCAL_CANDIDATES {
                    candidates.push(perturbed(&c, scale, &mut rng));
                }
            }
        }
        let min_sep2 = MIN_SEPARATION * MIN_SEPARATION;
        candidates.retain(|u| nearest(u, &taken) > min_sep2);
        if candidates.is_empty() {
            break;
        }
        let score = |units: &[Vec<f64>]| -> Result<Vec<f64>> {
            if best_cost.is_finite() {
                acquisition(&believed, units, aim, best_cost, &reached, &draws)
            } else {
                believed
                    .feasibility(units)
                    .map_err(|e| Error::Internal(format!("surrogate prediction: {e}")))
            }
        };
        let scores = score(&candidates)?;
        let mut best = argmax(&scores);
        let mut best_u = candidates[best].clone();
        let mut best_score = scores[best];
        // Polish around the winner at shrinking scales.
        for scale in [0.02, 0.005, 0.001] {
            let local: Vec<Vec<f64>> = (0..LOCAL_CANDIDATES)
                .map(|_| perturbed(&best_u, scale, &mut rng))
                .filter(|u| nearest(u, &taken) > min_sep2)
                .collect();
            if local.is_empty() {
                continue;
            }
            let s = score(&local)?;
            best = argmax(&s);
            if s[best] > best_score {
                best_score = s[best];
                best_u = local[best].clone();
            }
        }
        let x = space.from_unit(&best_u);
        taken.push(best_u.clone());
        out.push(x.clone());
        if pick + 1 < settings.batch {
            // Kriging believer: the prediction joins the models as an observation.
            let means = believed
                .predict_values(std::slice::from_ref(&best_u))
                .map_err(|e| Error::Internal(format!("surrogate prediction: {e}")))?;
            believed_evals.push(Evaluation::scored(
                x,
                means[0].iter().map(|m| Some(*m)).collect(),
                Vec::new(),
                &believed.rules,
                None,
                &[],
            ));
            believed = TargetModels::fit(
                &believed_evals,
                space,
                &believed.rules,
                &settings.models,
                &believed.length_scales(),
                Tuning::Keep,
            )
            .map_err(|e| Error::Internal(format!("surrogate models: {e}")))?;
        }
    }
    Ok(out)
}

fn perturbed(centre: &[f64], scale: f64, rng: &mut DesignRng) -> Vec<f64> {
    centre
        .iter()
        .map(|c| {
            let u = (rng.unit_f64() + 0.5 / (1u64 << 53) as f64).min(1.0 - f64::EPSILON);
            (c + scale * design::normal_quantile(u)).clamp(0.0, 1.0)
        })
        .collect()
}

/// The index of the largest value (the first of equals).
fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, v) in values.iter().enumerate() {
        if *v > values[best] {
            best = i;
        }
    }
    best
}
