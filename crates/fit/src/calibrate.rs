//! Running a calibration into its output folder: `evaluations.parquet` (every evaluation),
//! `best.toml` (the calibrated parachute file), `fit.json` (targets, parameters, counts,
//! solver, termination, surrogates, confidence intervals, the posterior).
//!
//! While running, `.fit/evaluations.jsonl` holds one line per evaluation, flushed. `--resume`
//! runs the solver again from its start and answers every evaluation already made from that
//! journal: every solver here is deterministic (seeded, and a function of the evaluations it
//! has seen), so the resumed calibration retraces the interrupted one's path exactly and then
//! goes on. A damaged journal line (cut short by a kill, edited by hand) is dropped and said;
//! what it held is computed again, the same way. A missing journal means every evaluation is
//! computed again, and is said too. Nothing is mixed: the journal is the only state.

use crate::config::{Calibration, Goal, SolverKind, TargetKind};
use crate::objective::{CalibrationScoring, Evaluation, Objective};
use crate::outputs;
use crate::posterior::{self, PosteriorReport};
use crate::search::SearchSettings;
use crate::solvers::{self, SolverOptions};
use crate::surrogates::ModelReport;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Instant, SystemTime};
use sweep::errln;
use sweep::error::{Error, IoContext, Result};
use sweep::folder::{claim, Intent, CALIBRATION};
use sweep::output::TOOL_VERSION;

/// Most worker threads: beyond this the threads cost memory and start-up, not speed (a
/// calibration runs at most one evaluation's scenarios, or one batch, at a time).
pub const MAX_THREADS: usize = 1_024;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct FitOptions {
    /// Output folder.
    pub out_dir: PathBuf,
    /// Continue an interrupted calibration.
    pub resume: bool,
    /// Replace an existing output folder.
    pub force: bool,
    /// No progress bar.
    pub quiet: bool,
    /// Worker threads (None: one per core).
    pub threads: Option<usize>,
    /// Sample the posterior after the search (`--posterior`).
    pub posterior: bool,
}

/// `fit.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// Tool version.
    pub version: String,
    /// Calibration name.
    pub name: String,
    /// The calibration file (absolute).
    pub file: String,
    /// Solver name.
    pub solver: String,
    /// Why it stopped.
    pub termination: String,
    /// Whether every target was met.
    pub targets_met: bool,
    /// Each target value with what was achieved.
    pub targets: Vec<TargetReport>,
    /// Fitted value of each parameter path (empty when every evaluation failed).
    pub parameters: BTreeMap<String, f64>,
    /// Standard errors and 95 % half-widths from the Jacobian (gauss-newton), by path.
    pub confidence_intervals: Option<BTreeMap<String, Option<Interval>>>,
    /// Objective evaluations of the search.
    pub evaluations: usize,
    /// Simulation runs of the search (evaluations times runs per evaluation).
    pub simulation_runs: usize,
    /// Evaluations that failed (a run failed, or a target was undefined), of the search.
    pub failed_evaluations: usize,
    /// Why they failed, by reason, most frequent first.
    pub failures: Vec<FailureCount>,
    /// The evaluation chosen as best (none when every evaluation failed).
    pub best_evaluation: Option<usize>,
    /// Its cost.
    pub best_cost: Option<f64>,
    /// Seed.
    pub seed: u64,
    /// The surrogate solver's models at its end: evaluations and cross-validated error.
    pub surrogates: Option<Vec<ModelReport>>,
    /// A twin experiment's true values, by path.
    pub twin: Option<BTreeMap<String, f64>>,
    /// The posterior (`--posterior`).
    pub posterior: Option<PosteriorReport>,
    /// Start and end (RFC 3339, UTC), wall time (s).
    pub start_time: String,
    /// End time.
    pub end_time: String,
    /// Wall time of this attempt (s).
    pub wall_time_s: f64,
}

/// How many evaluations failed for one reason.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FailureCount {
    /// The reason.
    pub reason: String,
    /// How many evaluations.
    pub evaluations: usize,
}

/// A parameter's uncertainty.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Interval {
    /// Standard error.
    pub standard_error: f64,
    /// Half-width of the 95 % interval (normal approximation).
    pub half_width_95: f64,
}

/// One target in `fit.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    /// What is measured (`cd_eff_ratio_at_230000_ft` for profile points).
    pub metric: String,
    /// How scenarios are combined: mean, spread, min, max or pooled.
    pub statistic: String,
    /// The achieved value's column in `evaluations.parquet`.
    pub column: String,
    /// The value to reach (two-sided targets).
    pub value: Option<f64>,
    /// The lower bound (one-sided or range targets).
    pub at_least: Option<f64>,
    /// The upper bound (one-sided or range targets).
    pub at_most: Option<f64>,
    /// What the best evaluation achieved.
    pub achieved: Option<f64>,
    /// The tolerance.
    pub tolerance: f64,
    /// Whether it is met.
    pub within_tolerance: bool,
}

pub(crate) const WORK: &str = ".fit";

/// Runs a calibration; returns its report. A twin experiment first simulates its true
/// coefficients to make the target values.
pub fn calibrate(cal: &Calibration, opts: &FitOptions) -> Result<FitReport> {
    let threads = match opts.threads {
        Some(0) => return Err(Error::input("--threads: expected at least 1")),
        Some(n) if n > MAX_THREADS => {
            return Err(Error::input(format!("--threads {n}: at most {MAX_THREADS} (a calibration runs one evaluation's scenarios, or one batch, at a time; more threads than that only cost memory)")))
        }
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start worker threads: {e}")))?;
    let cal = pool.install(|| with_twin_targets(cal))?;
    let started = SystemTime::now();
    let clock = Instant::now();
    // The folder is this process's until the calibration returns (docs/reliability.md).
    let _folder = claim(
        &opts.out_dir,
        Intent::of_flags(opts.resume, opts.force),
        &CALIBRATION,
    )?;
    let journal = prepare_work(&cal, opts)?;
    let bar = progress_bar(&cal, opts);
    let objective = Objective::new(&cal, Some(journal.path.clone()), bar.clone())?;
    journal.report(objective.replay(), &bar);
    let termination =
        pool.install(|| solvers::run(&solver_options(&cal), &objective, bar.clone()))?;
    let search_evaluations = objective.len();
    let best = objective
        .best_of_first(search_evaluations)
        .filter(Evaluation::is_ok);
    let confidence = match (&best, cal.section.solver) {
        (Some(best), SolverKind::GaussNewton) => {
            // Up to n more evaluations; allowed past the budget, since they are reported.
            let extra = Objective::new(&cal, None, indicatif::ProgressBar::hidden())?;
            pool.install(|| solvers::confidence(&extra, &best.params))
                .ok()
        }
        _ => None,
    };
    let surrogates = match cal.section.solver {
        SolverKind::Surrogate => {
            Some(pool.install(|| crate::search::final_models(&objective, &search_settings(&cal)))?)
        }
        _ => None,
    };
    let posterior = match (opts.posterior, &best) {
        (true, Some(_)) => Some(pool.install(|| posterior::run(&cal, &objective, &bar))?),
        (true, None) => {
            errln!("warning: no evaluation of the search ran: the posterior needs at least one that defined every target; none sampled");
            None
        }
        (false, _) => None,
    };
    bar.finish_and_clear();
    let evaluations = objective.evaluations();
    outputs::write_evaluations(
        &cal,
        &objective,
        &evaluations,
        search_evaluations,
        &opts.out_dir,
    )?;
    if let Some(best) = &best {
        outputs::write_best_toml(&cal, best, search_evaluations, &termination, &opts.out_dir)?;
    }
    if let Some(p) = &posterior {
        outputs::write_posterior(&cal, &p.draws, &opts.out_dir)?;
        outputs::draw_corner(&cal, &p.draws, best.as_ref(), &opts.out_dir)?;
    }
    let report = FitReport {
        version: TOOL_VERSION.into(),
        name: cal.section.name.clone(),
        file: std::fs::canonicalize(&cal.file)
            .unwrap_or_else(|_| cal.file.clone())
            .display()
            .to_string(),
        solver: cal.section.solver.name().into(),
        termination: match &best {
            Some(_) => termination.reason.clone(),
            None => format!(
                "every evaluation failed ({}); no calibrated parachute was written",
                termination.reason
            ),
        },
        targets_met: termination.targets_met && best.is_some(),
        targets: target_reports(&cal, best.as_ref()),
        parameters: best
            .iter()
            .flat_map(|b| cal.parameters.iter().zip(&b.params))
            .map(|(p, v)| (p.path.clone(), *v))
            .collect(),
        confidence_intervals: confidence.map(|c| {
            cal.parameters
                .iter()
                .zip(c)
                .map(|(p, ci)| {
                    let interval = ci.map(|(se, hw)| Interval {
                        standard_error: se,
                        half_width_95: hw,
                    });
                    (p.path.clone(), interval)
                })
                .collect()
        }),
        evaluations: search_evaluations,
        simulation_runs: search_evaluations * cal.runs_per_evaluation(),
        failed_evaluations: evaluations[..search_evaluations]
            .iter()
            .filter(|e| !e.is_ok())
            .count(),
        failures: failure_counts(&evaluations[..search_evaluations]),
        best_evaluation: best.as_ref().map(|b| b.evaluation),
        best_cost: best.as_ref().map(|b| b.cost),
        seed: cal.section.seed,
        surrogates,
        twin: cal.twin.as_ref().map(|t| {
            cal.parameters
                .iter()
                .zip(t)
                .map(|(p, v)| (p.path.clone(), *v))
                .collect()
        }),
        posterior: posterior.map(|p| p.report),
        start_time: humantime::format_rfc3339_seconds(started).to_string(),
        end_time: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
        wall_time_s: clock.elapsed().as_secs_f64(),
    };
    sweep::output::write_json_atomic(&opts.out_dir.join("fit.json"), &report)?;
    std::fs::remove_dir_all(opts.out_dir.join(WORK)).ok();
    Ok(report)
}

/// The calibration with a twin experiment's targets made by simulating its truth.
fn with_twin_targets(cal: &Calibration) -> Result<Calibration> {
    let mut cal = cal.clone();
    if let Some(truth) = cal.twin.clone() {
        let (achieved, _, error) = CalibrationScoring { calibration: &cal }.measure(&truth);
        if let Some(e) = error {
            return Err(Error::input(format!(
                "{}: fit.twin: the true values do not give a valid run: {e}",
                cal.file.display()
            )));
        }
        cal.set_twin_targets(&achieved)?;
    }
    Ok(cal)
}

/// The journal of this attempt, and what to say about it.
struct Journal {
    path: PathBuf,
    resumed: bool,
    existed: bool,
}

impl Journal {
    /// Says what replaying the journal found: dropped lines, or no journal to resume.
    fn report(&self, replay: &crate::objective::Replay, bar: &indicatif::ProgressBar) {
        let say = |line: String| {
            if bar.is_hidden() {
                errln!("{line}");
            } else {
                bar.suspend(|| errln!("{line}"));
            }
        };
        if self.resumed && !self.existed {
            say(format!("warning: --resume: no journal ({}); every evaluation is computed again (the result is the same, only slower)", self.path.display()));
        }
        if let Some(first) = replay.dropped_lines.first() {
            say(format!(
                "warning: {}: line {first} could not be read (cut short by a kill, or edited){}; {} evaluation(s) replayed, the rest computed again the same way",
                self.path.display(),
                match replay.dropped_lines.len() {
                    1 => String::new(),
                    n => format!(", and {} line(s) after it were dropped with it", n - 1),
                },
                replay.replayed
            ));
        }
    }
}

/// The work folder: refuses a finished calibration or a changed file on `--resume`, and
/// records which calibration the journal belongs to.
fn prepare_work(cal: &Calibration, opts: &FitOptions) -> Result<Journal> {
    let work = opts.out_dir.join(WORK);
    if opts.resume && opts.out_dir.join("fit.json").is_file() && !work.is_dir() {
        return Err(Error::input(format!("{}: --resume: this calibration already finished (fit.json); use --force to run it again", opts.out_dir.display())));
    }
    std::fs::create_dir_all(&work).on(&work, "create")?;
    // The journal records which calibration it belongs to; resuming another one is refused.
    let identity = work.join("calibration.toml");
    if opts.resume && identity.is_file() {
        let before = std::fs::read_to_string(&identity).on(&identity, "read")?;
        if before != cal.text {
            return Err(Error::input(format!("{}: --resume: the calibration file changed since the interrupted run; use --force to start over", opts.out_dir.display())));
        }
    }
    sweep::output::write_bytes_atomic(&identity, cal.text.as_bytes())?;
    let path = work.join("evaluations.jsonl");
    Ok(Journal {
        existed: path.is_file(),
        resumed: opts.resume,
        path,
    })
}

fn progress_bar(cal: &Calibration, opts: &FitOptions) -> indicatif::ProgressBar {
    let bar = if opts.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(cal.section.max_evaluations as u64)
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "[{elapsed_precise}] {bar:30} {pos}/{len} evaluations  {msg}",
        )
        .expect("valid template"),
    );
    bar
}

/// The surrogate solver's settings of this calibration: the file's, or the defaults.
pub(crate) fn search_settings(cal: &Calibration) -> SearchSettings {
    let d = cal.parameters.len();
    let mut s = SearchSettings::defaults(
        d,
        cal.section.max_evaluations,
        cal.runs_per_evaluation(),
        cal.section.seed,
    );
    if let Some(n) = cal.section.initial_design {
        s.initial_design = n;
    }
    if let Some(b) = cal.section.batch {
        s.batch = b;
    }
    s.models.max_points = cal.posterior.surrogate_points;
    s
}

fn solver_options(cal: &Calibration) -> SolverOptions {
    SolverOptions {
        kind: cal.section.solver,
        seed: cal.section.seed,
        particles: cal.section.particles,
        search: (cal.section.solver == SolverKind::Surrogate).then(|| search_settings(cal)),
    }
}

fn target_reports(cal: &Calibration, best: Option<&Evaluation>) -> Vec<TargetReport> {
    let mut targets = Vec::new();
    let mut j = 0;
    for t in &cal.targets {
        for (goal, name) in t.goals().into_iter().zip(t.columns()) {
            let goal = goal.expect("twin targets simulated before the calibration");
            let achieved = best.and_then(|b| b.achieved[j]);
            let (value, at_least, at_most) = match goal {
                Goal::Value(v) => (Some(v), None, None),
                Goal::Bounds { at_least, at_most } => (None, at_least, at_most),
            };
            targets.push(TargetReport {
                metric: if matches!(t.kind, TargetKind::Scalar { .. }) {
                    t.metric_name()
                } else {
                    name.clone()
                },
                statistic: t.statistic_name().into(),
                column: name,
                value,
                at_least,
                at_most,
                achieved,
                tolerance: t.tolerance,
                within_tolerance: achieved.is_some_and(|a| goal.met(a, t.tolerance)),
            });
            j += 1;
        }
    }
    targets
}

/// Failed evaluations by reason, most frequent first (then by reason, for a fixed order).
fn failure_counts(evals: &[Evaluation]) -> Vec<FailureCount> {
    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    for e in evals {
        if let Some(reason) = &e.error {
            *counts.entry(reason.as_str()).or_default() += 1;
        }
    }
    let mut out: Vec<FailureCount> = counts
        .into_iter()
        .map(|(reason, evaluations)| FailureCount {
            reason: reason.to_string(),
            evaluations,
        })
        .collect();
    out.sort_by(|a, b| {
        b.evaluations
            .cmp(&a.evaluations)
            .then(a.reason.cmp(&b.reason))
    });
    out
}
