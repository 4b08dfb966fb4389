//! The objective: coefficients in, weighted residuals and cost out, every evaluation
//! logged. One evaluation runs every scenario of the calibration (in parallel) and combines
//! each target's metric over them.
//!
//! Residual of a target value: r = weight (achieved - value) / tolerance, so "every target
//! within its tolerance" is |r| <= weight for all r, and the cost is sum(r^2). A failed run
//! (diverged, coning undefined, ...) gets the penalty cost [`FAILED_COST`] and its reason
//! in the log; the optimiser moves on. Candidate observations (`[[candidate]]`) are measured
//! in every evaluation too, outside the cost, so the posterior's suggestions learn from every
//! real run.

use crate::config::{Calibration, ResidualRule, Statistic, TargetKind};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim_core::analysis::{campaign, Reduction};
use sim_core::RunResult;
use std::collections::HashMap;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use sweep::case_run;
use sweep::error::{Error, IoContext, Result};
use sweep::metrics::Metric;
use sweep::paths;
use sweep::study::apply::leaf_value;
use sweep::study::ParamValue;
use toml::Value;

/// One scenario run at one point: what the targets need of it.
#[derive(Debug, Default)]
struct ScenarioRun {
    /// The calibration's metrics, in its order.
    metrics: Vec<Option<f64>>,
    /// The run reduced.
    reduction: Option<Reduction>,
    /// The run itself (C_D,eff profiles read its trajectory).
    result: Option<RunResult>,
    /// Why it failed.
    error: Option<String>,
}

/// What is measured over the scenario runs: a target's values or a candidate observation.
#[derive(Debug, Clone, Copy)]
enum Measure<'m> {
    /// A metric combined over scenarios by a statistic.
    Scalar(Metric, Statistic),
    /// C_D,eff at the altitudes (ft), averaged over scenarios.
    CdEff(&'m [[f64; 2]]),
    /// C_D,eff over its value at 150,000 ft, averaged over scenarios.
    CdEffRatio(&'m [[f64; 2]]),
}

impl<'m> Measure<'m> {
    fn of(kind: &'m TargetKind) -> Measure<'m> {
        match kind {
            TargetKind::Scalar {
                metric, statistic, ..
            } => Measure::Scalar(*metric, *statistic),
            TargetKind::CdEff(points) => Measure::CdEff(points),
            TargetKind::CdEffRatio(points) => Measure::CdEffRatio(points),
        }
    }
}

/// Cost given to an evaluation whose runs failed.
pub const FAILED_COST: f64 = 1e12;
/// Residual given to each target of a failed evaluation (least squares).
pub const FAILED_RESIDUAL: f64 = 1e6;
/// Altitude the C_D,eff ratio is referred to (the report's Figure 7).
const CD_REFERENCE_FT: f64 = 150_000.0;

/// One evaluation of the objective.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// 0-based order in which it was first computed.
    pub evaluation: usize,
    /// Parameter values (original units), in the calibration's order.
    pub params: Vec<f64>,
    /// Achieved values, one per residual column; None where undefined.
    pub achieved: Vec<Option<f64>>,
    /// The candidate observations' values (outside the cost), one per candidate.
    #[serde(default)]
    pub observed: Vec<Option<f64>>,
    /// Weighted, tolerance-normalised residuals.
    pub residuals: Vec<f64>,
    /// Sum of squared residuals (or the failure penalty).
    pub cost: f64,
    /// None when every scenario ran and every target was defined.
    pub error: Option<String>,
    /// Whether every target is within its tolerance.
    pub within_tolerance: bool,
}

impl Evaluation {
    /// An evaluation of `achieved` values under `rules` (one per column): residuals, cost
    /// and whether every goal is met; `error` (a failed run, an undefined value) makes it a
    /// failed evaluation with the penalty cost.
    pub fn scored(
        params: Vec<f64>,
        achieved: Vec<Option<f64>>,
        observed: Vec<Option<f64>>,
        rules: &[ResidualRule],
        mut error: Option<String>,
        columns: &[String],
    ) -> Evaluation {
        if error.is_none() {
            if let Some(j) = achieved.iter().position(Option::is_none) {
                error = Some(format!(
                    "{} is undefined in a scenario (e.g. no coning to time)",
                    columns.get(j).map_or("a target", String::as_str)
                ));
            }
        }
        let ok = error.is_none();
        let residuals: Vec<f64> = achieved
            .iter()
            .zip(rules)
            .map(|(a, rule)| match a {
                Some(a) if ok => rule.residual(*a),
                _ => FAILED_RESIDUAL,
            })
            .collect();
        let within_tolerance = ok
            && achieved
                .iter()
                .zip(rules)
                .all(|(a, rule)| a.is_some_and(|a| rule.met(a)));
        let cost = if ok {
            residuals.iter().map(|r| r * r).sum()
        } else {
            FAILED_COST
        };
        Evaluation {
            evaluation: 0,
            params,
            achieved,
            observed,
            residuals,
            cost,
            error,
            within_tolerance,
        }
    }

    /// Whether every scenario ran and every target value is defined.
    pub fn is_ok(&self) -> bool {
        self.error.is_none()
    }
}

/// Why the optimiser was stopped from inside the objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Stop {
    /// The evaluation budget is spent.
    #[error("max_evaluations reached")]
    Budget,
    /// Every target is within its tolerance.
    #[error("every target within its tolerance")]
    TargetsMet,
}

#[derive(Debug, Default)]
struct Log {
    evaluations: Vec<Evaluation>,
    by_params: HashMap<Vec<u64>, usize>,
    /// Evaluations of an interrupted attempt (the journal), by their parameters: each joins
    /// `evaluations` only when a solver asks for it, so the solver sees the evaluations in the
    /// order it made them, not the ones it made after the point it has retraced to.
    replayed: HashMap<Vec<u64>, Evaluation>,
    met: Option<usize>,
    journal: Option<std::fs::File>,
    /// Evaluations allowed in all.
    budget: usize,
    /// Whether an evaluation that meets every target stops the search.
    stop_when_met: bool,
}

/// What replaying a journal found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Replay {
    /// Evaluations the journal holds, ready to be answered from it.
    pub replayed: usize,
    /// Lines that could not be read (1-based), each dropped (cut short by a kill, or
    /// edited): what they held is computed again when the solver asks for it.
    pub dropped_lines: Vec<usize>,
}

/// The parameter space a solver searches: bounds and the starting point (original units).
#[derive(Debug, Clone, PartialEq)]
pub struct Space {
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
    /// Starting point.
    pub initial: Vec<f64>,
}

impl Space {
    /// Unit-hypercube coordinates of `x` (the surrogates' inputs).
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(x, (lo, hi))| (x - lo) / (hi - lo))
            .collect()
    }

    /// The point at unit-hypercube coordinates `u` (clamped into the box).
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(u, (lo, hi))| lo + (hi - lo) * u.clamp(0.0, 1.0))
            .collect()
    }

    /// Number of parameters.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
}

/// What the solvers minimise, behind one small trait (as argmin's own tests put known
/// problems behind `CostFunction`): the calibration's targets in `fit`, functions with a
/// known minimum in the solvers' tests.
pub trait Scoring: Send + Sync {
    /// The evaluation at `x` (pure: no logging, no counting).
    fn score(&self, x: &[f64]) -> Evaluation;
    /// Names of the achieved-value columns, one per residual.
    fn column_names(&self) -> Vec<String>;
    /// How each column's achieved value becomes its residual (the surrogates' cost).
    fn rules(&self) -> Vec<ResidualRule>;
    /// Names of the candidate observations' columns.
    fn observation_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Bounds and start.
    fn space(&self) -> Space;
    /// Budget of evaluations.
    fn max_evaluations(&self) -> usize;
}

/// A calibration's targets, scored by running its scenarios.
pub struct CalibrationScoring<'a> {
    /// The calibration (its twin's targets already simulated).
    pub calibration: &'a Calibration,
}

/// The objective a solver sees: a [`Scoring`] with an evaluation log, a cache (an
/// evaluation is never computed twice), the budget and the targets-met stop, and a journal
/// for --resume.
pub struct Objective<'a> {
    scoring: Box<dyn Scoring + 'a>,
    log: Mutex<Log>,
    progress: indicatif::ProgressBar,
    replay: Replay,
}

fn key(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl<'a> Objective<'a> {
    /// The objective of `calibration`; see [`Objective::of`]. Its targets must all have
    /// their goals (a twin's are simulated first).
    pub fn new(
        calibration: &'a Calibration,
        journal: Option<PathBuf>,
        progress: indicatif::ProgressBar,
    ) -> Result<Self> {
        if !calibration.goals_known() {
            return Err(Error::Internal(
                "a twin experiment's targets were not simulated before the calibration".into(),
            ));
        }
        Objective::of(
            Box::new(CalibrationScoring { calibration }),
            journal,
            progress,
        )
    }

    /// An objective with an empty log; `journal` (if given) receives every new evaluation as
    /// a JSON line, and the lines already in it answer the solver's requests for the same
    /// parameters (for --resume; [`Objective::replay`] says what they held).
    pub fn of(
        scoring: Box<dyn Scoring + 'a>,
        journal: Option<PathBuf>,
        progress: indicatif::ProgressBar,
    ) -> Result<Self> {
        let mut log = Log {
            budget: scoring.max_evaluations(),
            stop_when_met: true,
            ..Log::default()
        };
        let mut replay = Replay::default();
        if let Some(path) = journal {
            if let Ok(text) = std::fs::read_to_string(&path) {
                let mut good = Vec::new();
                for (i, line) in text.lines().enumerate() {
                    match serde_json::from_str::<Evaluation>(line) {
                        Ok(e) if e.params.iter().all(|p| p.is_finite()) => {
                            if log.replayed.insert(key(&e.params), e.clone()).is_none() {
                                good.push(e);
                            }
                        }
                        // A damaged line: dropped (computed again, the same way, when the
                        // solver asks for it).
                        _ => replay.dropped_lines.push(i + 1),
                    }
                }
                replay.replayed = good.len();
                // Rewrite the journal with only the good lines (atomically: a kill now
                // leaves the old journal or the new one), so appends stay parseable.
                let mut clean = String::new();
                for e in &good {
                    clean += &serde_json::to_string(e).map_err(|e| {
                        Error::Internal(format!("cannot encode an evaluation: {e}"))
                    })?;
                    clean.push('\n');
                }
                sweep::output::write_bytes_atomic(&path, clean.as_bytes())?;
            }
            log.journal = Some(
                std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(&path)
                    .on(&path, "open")?,
            );
        }
        Ok(Objective {
            scoring,
            log: Mutex::new(log),
            progress,
            replay,
        })
    }

    /// What replaying the journal found (nothing without one).
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The evaluation at `x`, computed (pure; not logged).
    pub fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.scoring.score(x)
    }

    /// Names of the achieved-value columns.
    pub fn column_names(&self) -> Vec<String> {
        self.scoring.column_names()
    }

    /// How each column's value becomes its residual.
    pub fn rules(&self) -> Vec<ResidualRule> {
        self.scoring.rules()
    }

    /// Names of the candidate observations' columns.
    pub fn observation_names(&self) -> Vec<String> {
        self.scoring.observation_names()
    }

    /// Bounds and start of the search.
    pub fn space(&self) -> Space {
        self.scoring.space()
    }

    /// Budget of evaluations in effect.
    pub fn max_evaluations(&self) -> usize {
        self.log.lock().expect("log lock").budget
    }

    /// Allows `extra` evaluations more, which do not stop when every target is met (the
    /// posterior's refinement and check: real runs chosen by the sampler, not a search).
    pub fn open_for_sampling(&self, extra: usize) {
        let mut log = self.log.lock().expect("log lock");
        log.budget = log.evaluations.len().max(log.budget) + extra;
        log.stop_when_met = false;
    }

    /// Number of evaluations so far.
    pub fn len(&self) -> usize {
        self.log.lock().expect("log lock").evaluations.len()
    }

    /// Whether no evaluation was made.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The evaluation at `x` made so far, if any.
    fn cached(&self, x: &[f64]) -> Option<Evaluation> {
        let log = self.log.lock().expect("log lock");
        log.by_params
            .get(&key(x))
            .map(|&i| log.evaluations[i].clone())
    }

    /// The evaluation at `x` of an interrupted attempt, if its journal holds one; it joins
    /// the log now, numbered in the order it is asked for (the uninterrupted order).
    fn from_journal(&self, x: &[f64]) -> Option<Evaluation> {
        let mut log = self.log.lock().expect("log lock");
        let e = log.replayed.remove(&key(x))?;
        drop(log);
        Some(self.record_as(e, false))
    }

    /// Records a new evaluation (assigning its number); returns the stored copy.
    fn record(&self, e: Evaluation) -> Evaluation {
        self.record_as(e, true)
    }

    fn record_as(&self, mut e: Evaluation, journal: bool) -> Evaluation {
        let mut log = self.log.lock().expect("log lock");
        if let Some(&i) = log.by_params.get(&key(&e.params)) {
            return log.evaluations[i].clone();
        }
        e.evaluation = log.evaluations.len();
        if let (true, Some(journal)) = (journal, log.journal.as_mut()) {
            // Best effort: a journal write error loses only resumability, reported at the end.
            if let Ok(line) = serde_json::to_string(&e) {
                let _ = writeln!(journal, "{line}").and_then(|_| journal.flush());
            }
        }
        log.by_params.insert(key(&e.params), e.evaluation);
        log.evaluations.push(e.clone());
        if e.within_tolerance && log.met.is_none() {
            log.met = Some(e.evaluation);
        }
        drop(log);
        self.progress.inc(1);
        self.progress.set_message(format!(
            "eval {}: cost {:.4e}{}",
            e.evaluation,
            e.cost,
            self.column_names()
                .iter()
                .zip(&e.achieved)
                .map(|(n, a)| format!(", {n} {}", a.map_or("-".into(), |v| format!("{v:.4}"))))
                .collect::<String>()
        ));
        e
    }

    /// Evaluations left in the budget.
    fn remaining(&self) -> usize {
        let log = self.log.lock().expect("log lock");
        log.budget.saturating_sub(log.evaluations.len())
    }

    fn check_stop(&self, new: usize) -> Result<(), Stop> {
        let log = self.log.lock().expect("log lock");
        if log.stop_when_met && log.met.is_some() {
            return Err(Stop::TargetsMet);
        }
        if log.evaluations.len() + new > log.budget {
            return Err(Stop::Budget);
        }
        Ok(())
    }

    /// The evaluation at `x`: from the cache, or computed, logged and counted (an
    /// interrupted attempt's journal answers first, counted as it was then).
    pub fn evaluation_at(&self, x: &[f64]) -> Result<Evaluation, Stop> {
        if let Some(e) = self.cached(x) {
            return Ok(e);
        }
        self.check_stop(1)?;
        if let Some(e) = self.from_journal(x) {
            return Ok(e);
        }
        Ok(self.record(self.scoring.score(x)))
    }

    /// Evaluations at many points, computed in parallel and logged in the given order.
    pub fn evaluations_at(&self, xs: &[Vec<f64>]) -> Result<Vec<Evaluation>, Stop> {
        let missing: Vec<&Vec<f64>> = {
            let mut seen = std::collections::HashSet::new();
            xs.iter()
                .filter(|x| self.cached(x).is_none() && seen.insert(key(x)))
                .collect()
        };
        // With too little budget left for all of them, the ones that fit are still
        // computed and logged (a swarm larger than the budget is not lost), then the budget
        // stop is reported.
        let mut short = None;
        let mut missing = missing;
        if !missing.is_empty() {
            if let Err(stop) = self.check_stop(missing.len()) {
                if stop == Stop::TargetsMet {
                    return Err(stop);
                }
                let left = self.remaining();
                missing.truncate(left);
                short = Some(stop);
            }
        }
        // In the order asked: the journal's answers and the new evaluations interleave as
        // an uninterrupted attempt numbered them.
        let journalled: Vec<Option<Evaluation>> = {
            let mut log = self.log.lock().expect("log lock");
            missing
                .iter()
                .map(|x| log.replayed.remove(&key(x)))
                .collect()
        };
        let computed: Vec<(Evaluation, bool)> = missing
            .par_iter()
            .zip(journalled)
            .map(|(x, j)| match j {
                Some(e) => (e, false),
                None => (self.scoring.score(x), true),
            })
            .collect();
        for (e, new) in computed {
            self.record_as(e, new);
        }
        if let Some(stop) = short {
            return Err(stop);
        }
        Ok(xs
            .iter()
            .map(|x| self.cached(x).expect("just recorded"))
            .collect())
    }

    /// Every evaluation so far, in order.
    pub fn evaluations(&self) -> Vec<Evaluation> {
        self.log.lock().expect("log lock").evaluations.clone()
    }

    /// The best of the first `limit` evaluations: the first that met every target, else the
    /// one that meets the most targets, at the lowest cost among those (`None` if there were
    /// none).
    pub fn best_of_first(&self, limit: usize) -> Option<Evaluation> {
        let rules = self.scoring.rules();
        let log = self.log.lock().expect("log lock");
        if let Some(i) = log.met.filter(|i| *i < limit) {
            return Some(log.evaluations[i].clone());
        }
        // The user's targets are the measure: an evaluation meeting 7 of 8 beats one meeting
        // 6 with a lower cost (the cost is how the solvers search, not what they are for).
        log.evaluations
            .iter()
            .take(limit)
            .min_by(|a, b| {
                crate::search::targets_met(b, &rules)
                    .cmp(&crate::search::targets_met(a, &rules))
                    .then(a.cost.total_cmp(&b.cost))
                    .then(a.evaluation.cmp(&b.evaluation))
            })
            .cloned()
    }

    /// The best evaluation: the first that met every target, else the one that meets the
    /// most targets (the lowest cost among those).
    pub fn best(&self) -> Option<Evaluation> {
        self.best_of_first(usize::MAX)
    }
}

impl CalibrationScoring<'_> {
    /// The achieved values of the targets and candidates at `x`, with the first failure;
    /// the scenarios run in parallel. Pure.
    pub fn measure(&self, x: &[f64]) -> (Vec<Option<f64>>, Vec<Option<f64>>, Option<String>) {
        let cal = self.calibration;
        let runs: Vec<ScenarioRun> = (0..cal.scenarios.len())
            .into_par_iter()
            .map(|i| self.run_scenario(x, &cal.scenario_cases[i], &[], &cal.metrics))
            .collect();
        let error = runs
            .iter()
            .enumerate()
            .find_map(|(i, r)| r.error.as_ref().map(|e| format!("scenario {i}: {e}")));
        let achieved: Vec<Option<f64>> = cal
            .targets
            .iter()
            .flat_map(|t| self.combine(Measure::of(&t.kind), &runs))
            .collect();
        let observed: Vec<Option<f64>> = cal
            .candidates
            .par_iter()
            .map(|c| match &c.own_case {
                None => self.combine(Measure::Scalar(c.metric, c.statistic), &runs)[0],
                Some(case) => {
                    let metrics = std::slice::from_ref(&c.metric);
                    let run = self.run_scenario(x, case, &c.own_overrides, metrics);
                    run.metrics.first().copied().flatten()
                }
            })
            .collect();
        (achieved, observed, error)
    }

    /// Runs every scenario at `x` (original units) and scores the targets; pure. Scenario
    /// values are combined by each target's statistic with the campaign statistics `sweep
    /// report` uses (`sim_core::analysis::campaign`).
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let (achieved, observed, error) = self.measure(x);
        Evaluation::scored(
            x.to_vec(),
            achieved,
            observed,
            &self.rules(),
            error,
            &self.calibration.target_columns(),
        )
    }

    /// A measure's values (one per residual) over the scenario runs; `None` where a
    /// scenario failed or the value is undefined in one.
    fn combine(&self, measure: Measure, runs: &[ScenarioRun]) -> Vec<Option<f64>> {
        let cal = self.calibration;
        let every = |values: Vec<Option<f64>>| -> Option<Vec<f64>> { values.into_iter().collect() };
        match measure {
            Measure::Scalar(metric, Statistic::Pooled) => {
                let Some(reductions) = runs
                    .iter()
                    .map(|r| r.reduction.as_ref())
                    .collect::<Option<Vec<_>>>()
                else {
                    return vec![None];
                };
                let c = campaign::pooled_correlation(reductions.iter().map(|r| &r.points[..]));
                vec![c.map(|c| match metric {
                    Metric::CorrelationSlope => c.slope,
                    _ => c.standard_error_ft,
                })]
            }
            Measure::Scalar(metric, statistic) => {
                let i = cal
                    .metrics
                    .iter()
                    .position(|m| *m == metric)
                    .expect("metric listed");
                let Some(values) = every(
                    runs.iter()
                        .map(|r| r.metrics.get(i).copied().flatten())
                        .collect(),
                ) else {
                    return vec![None];
                };
                vec![match statistic {
                    Statistic::Mean => campaign::mean(&values),
                    Statistic::Spread => campaign::spread(&values),
                    Statistic::Min => campaign::min(&values),
                    Statistic::Max => campaign::max(&values),
                    Statistic::Pooled => unreachable!("handled above"),
                }]
            }
            Measure::CdEff(points) | Measure::CdEffRatio(points) => {
                let ratio = matches!(measure, Measure::CdEffRatio(_));
                let mut altitudes: Vec<f64> = points.iter().map(|p| p[0]).collect();
                if ratio {
                    altitudes.push(CD_REFERENCE_FT);
                }
                let per_run: Vec<Option<Vec<f64>>> = runs
                    .iter()
                    .map(|r| {
                        let (red, res) = (r.reduction.as_ref()?, r.result.as_ref()?);
                        let cd = every(red.cd_eff_at(&res.trajectory, &altitudes))?;
                        Some(if ratio {
                            let reference = *cd.last()?;
                            (reference > 0.0).then(|| {
                                cd[..points.len()].iter().map(|v| v / reference).collect()
                            })?
                        } else {
                            cd
                        })
                    })
                    .collect();
                (0..points.len())
                    .map(|k| {
                        let values =
                            every(per_run.iter().map(|v| v.as_ref().map(|v| v[k])).collect())?;
                        campaign::mean(&values)
                    })
                    .collect()
            }
        }
    }

    /// One case (a scenario's, or a candidate's own) at coefficients `x`, then `fixed`
    /// overrides (a candidate's experiment), through the one path of `sweep::case_run`: a
    /// panic or failure is a failed run with its reason.
    fn run_scenario(
        &self,
        x: &[f64],
        case: &Value,
        fixed: &[(String, Value)],
        metrics: &[Metric],
    ) -> ScenarioRun {
        let cal = self.calibration;
        let mut case = case.clone();
        for (p, v) in cal.parameters.iter().zip(x) {
            match leaf_value(&p.path, &ParamValue::Number(*v), false) {
                Ok(value) => {
                    paths::set(&mut case, &p.path, value);
                }
                Err(e) => {
                    return ScenarioRun {
                        error: Some(e),
                        ..ScenarioRun::default()
                    }
                }
            }
        }
        for (path, value) in fixed {
            paths::set(&mut case, path, value.clone());
        }
        let outcome =
            case_run::run_case(case, &cal.dir, &cal.files, metrics, cal.section.window_ft);
        ScenarioRun {
            metrics: outcome.metrics,
            reduction: outcome.reduction,
            result: outcome.result,
            error: outcome
                .error
                .map(|e| e.replace("invalid sample: ", "invalid case: ")),
        }
    }
}

impl Scoring for CalibrationScoring<'_> {
    fn score(&self, x: &[f64]) -> Evaluation {
        self.evaluate(x)
    }

    fn column_names(&self) -> Vec<String> {
        self.calibration.target_columns()
    }

    fn rules(&self) -> Vec<ResidualRule> {
        self.calibration
            .targets
            .iter()
            .flat_map(|t| t.rules())
            .map(|r| r.expect("Objective::new checks every goal is known"))
            .collect()
    }

    fn observation_names(&self) -> Vec<String> {
        self.calibration
            .candidates
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    fn space(&self) -> Space {
        let p = &self.calibration.parameters;
        Space {
            low: p.iter().map(|p| p.low).collect(),
            high: p.iter().map(|p| p.high).collect(),
            initial: p.iter().map(|p| p.initial).collect(),
        }
    }

    fn max_evaluations(&self) -> usize {
        self.calibration.section.max_evaluations
    }
}
