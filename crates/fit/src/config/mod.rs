//! Calibration files: the case (as in a study), the coefficients to tune with their bounds
//! and priors, the targets to reach, the posterior's options and the candidate observations.
//! Everything is checked before the first simulation, and every problem is reported at once,
//! each at its key, as a study file's are.

mod schema;
mod targets;

pub use schema::{
    CandidateSpec, FitFile, FitSection, ParameterSpec, PosteriorSpec, SolverKind, Statistic,
    TargetSpec,
};
pub use targets::{scalar_column, Goal, ResidualRule, Target, TargetKind};

use sim_core::inputs::InputFiles;
use sim_core::{ModelKind, Problem};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use sweep::metrics::Metric;
use sweep::paths;
use sweep::study::{prepare_model, InputError, StudyModel};
use toml::Value;

/// Most particles of a swarm: each is an evaluation of every scenario per step, and a swarm
/// larger than this costs more per step than the budgets calibrations use in all.
pub const MAX_PARTICLES: usize = 10_000;
/// Most walkers of the posterior's ensemble sampler.
pub const MAX_WALKERS: usize = 4_096;
/// Most draws kept from the posterior (each a row of `posterior.parquet`).
pub const MAX_DRAWS: usize = 10_000_000;
/// Fewest draws kept from the posterior, so quantiles and correlations are estimated.
pub const MIN_DRAWS: usize = 1_000;
/// Fewest posterior draws checked against the real model.
pub const MIN_CHECK_DRAWS: usize = 20;

/// The prior of a parameter, within its bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Prior {
    /// Uniform between the bounds (the default).
    Uniform,
    /// Uniform in the logarithm (bounds positive).
    LogUniform,
    /// Normal, truncated to the bounds.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

impl Prior {
    /// The log-density at `x` within [low, high], up to a constant (`-inf` outside).
    pub fn log_density(&self, x: f64, low: f64, high: f64) -> f64 {
        if !(x >= low && x <= high) {
            return f64::NEG_INFINITY;
        }
        match *self {
            Prior::Uniform => 0.0,
            Prior::LogUniform => -x.ln(),
            Prior::Normal { mean, sd } => -0.5 * ((x - mean) / sd).powi(2),
        }
    }

    /// The name in files.
    pub fn name(&self) -> &'static str {
        match self {
            Prior::Uniform => "uniform",
            Prior::LogUniform => "log-uniform",
            Prior::Normal { .. } => "normal",
        }
    }
}

/// A checked parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Dotted path.
    pub path: String,
    /// Starting value.
    pub initial: f64,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
    /// The posterior's prior.
    pub prior: Prior,
}

/// The options of `--posterior`, defaults filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct PosteriorSettings {
    /// Draws kept after burn-in.
    pub draws: usize,
    /// Walkers.
    pub walkers: usize,
    /// Burn-in steps per walker.
    pub burn_in: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// Target columns left out of the likelihood.
    pub leave_out: Vec<String>,
    /// Rounds of refinement.
    pub refine_rounds: usize,
    /// Real evaluations per round.
    pub refine_points: usize,
    /// Draws re-run through the real model.
    pub check_draws: usize,
    /// Most evaluations a surrogate is fitted on.
    pub surrogate_points: usize,
}

/// A checked candidate observation.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Its column name.
    pub name: String,
    /// The metric it observes.
    pub metric: Metric,
    /// How the calibration's scenarios combine (a candidate of its own scenario: its one run).
    pub statistic: Statistic,
    /// The standard deviation it would be measured to.
    pub tolerance: f64,
    /// Its own scenario's case (the base case with its overrides), if it has one.
    pub own_case: Option<Value>,
    /// Its own scenario's overrides. They may set a tuned parameter (an experiment at a
    /// known release spin, say): applied after the parameters, they win.
    pub own_overrides: Vec<(String, Value)>,
}

/// A calibration ready to run.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The file.
    pub file: PathBuf,
    /// Its folder.
    pub dir: PathBuf,
    /// Its text.
    pub text: String,
    /// `[fit]`.
    pub section: FitSection,
    /// The model the case runs.
    pub model: ModelKind,
    /// The prepared base case (parachute loaded, defaults written out).
    pub base: Value,
    /// Scenario overrides (at least one, possibly empty).
    pub scenarios: Vec<Vec<(String, Value)>>,
    /// The base case with each scenario's overrides applied, built once.
    pub scenario_cases: Vec<Value>,
    /// Every file a run can read, read once at load and frozen.
    pub files: Arc<InputFiles>,
    /// Parameters.
    pub parameters: Vec<Parameter>,
    /// Targets.
    pub targets: Vec<Target>,
    /// The sweep metrics the targets and candidates need of the calibration's scenarios.
    pub metrics: Vec<Metric>,
    /// The parachute file the case loads (for best.toml).
    pub parachute_file: Option<PathBuf>,
    /// The true parameter values of a twin experiment, in parameter order.
    pub twin: Option<Vec<f64>>,
    /// The options of `--posterior`.
    pub posterior: PosteriorSettings,
    /// Candidate observations.
    pub candidates: Vec<Candidate>,
}

/// Every problem of one file, collected as the checks go, each at its key.
struct Problems {
    list: Vec<Problem>,
}

impl Problems {
    fn at(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.list.push(Problem::at_key(key, message));
    }

    /// The problems of a check done by code shared with studies (its own `InputError`):
    /// those of this file are kept with their locations; those of another file (a broken
    /// parachute file) at `key`, naming that file.
    fn absorb(&mut self, file: &Path, key: &str, e: InputError) {
        match &e.file {
            Some(other) if other != file => {
                for p in e.problems {
                    self.at(key, format!("{}: {p}", other.display()));
                }
            }
            _ => self.list.extend(e.problems),
        }
    }
}

/// A finite number, as TOML writes it (an integer where a float is meant is accepted).
fn number(v: &Value) -> Option<f64> {
    v.as_float().or(v.as_integer().map(|i| i as f64))
}

/// Metrics that need an attitude: a point mass (Appendix A) has none, so these are never
/// defined for it.
fn needs_attitude(metric: Metric) -> bool {
    matches!(
        metric,
        Metric::MeanAlphaDeg
            | Metric::MaxAlphaDeg
            | Metric::ConingPeriodS
            | Metric::ConingPeriodSpread
            | Metric::OscillationPeriodS
            | Metric::ConingHalfAngleDeg
            | Metric::AlphaSpreadDeg
            | Metric::HelixRadiusFt
    )
}

/// Checks a metric named at `key` for this model: known, a simulation metric, defined for
/// the model, and (with `pooled`) a correlation metric.
fn check_metric(
    problems: &mut Problems,
    key: &str,
    name: &str,
    statistic: Statistic,
    model: Option<ModelKind>,
) -> Option<Metric> {
    let Some(metric) = Metric::parse(name).filter(|m| *m != Metric::Y) else {
        problems.at(
            format!("{key}.metric"),
            format!(
                "unknown metric {name:?}; valid: {}, cd_eff, cd_eff_ratio",
                Metric::names_for_messages(false)
            ),
        );
        return None;
    };
    let correlation = matches!(
        metric,
        Metric::CorrelationSlope | Metric::CorrelationStandardErrorFt
    );
    if statistic == Statistic::Pooled && !correlation {
        problems.at(format!("{key}.statistic"), format!("\"pooled\" pools steady-state points, so it applies to correlation_slope and correlation_standard_error_ft only, not {name:?}; valid statistics: mean, spread, min, max"));
        return None;
    }
    if model == Some(ModelKind::PointMass) && needs_attitude(metric) {
        problems.at(format!("{key}.metric"), format!("{name:?} needs the canopy's attitude, which the point-mass model (Appendix A) does not have, so it is never defined; use model = \"rigid-body\" or another metric"));
        return None;
    }
    Some(metric)
}

impl Calibration {
    /// Reads and checks a calibration file; every problem found is in the error.
    pub fn load(file: &Path) -> Result<Calibration, InputError> {
        if file.is_dir() {
            return Err(InputError::whole(
                file,
                "is a directory; expected a calibration file (.toml)",
            ));
        }
        // read_text: a non-UTF-8 file is reported with its line and column.
        let text = sim_core::files::read_text(file).map_err(|e| {
            InputError::new(format!(
                "cannot read calibration file {}: {e}",
                file.display()
            ))
        })?;
        let raw: FitFile = toml::from_str(&text).map_err(|e| InputError::toml(file, &text, &e))?;
        let mut problems = Problems { list: Vec::new() };
        let calibration = Self::check(file, text, &raw, &mut problems);
        match calibration {
            Some(c) if problems.list.is_empty() => Ok(c),
            _ => Err(InputError {
                file: Some(file.to_path_buf()),
                problems: problems.list,
            }),
        }
    }

    /// The checks, in the file's order; returns the calibration when every part could be
    /// built (the caller still refuses it if any problem was found).
    fn check(
        file: &Path,
        text: String,
        raw: &FitFile,
        problems: &mut Problems,
    ) -> Option<Calibration> {
        let dir = sweep::study::folder_of(file);
        let s = &raw.fit;
        check_section(file, s, problems);
        let files = Arc::new(InputFiles::new());
        let base = match prepare_model(file, &dir, raw.case.clone(), &files) {
            Ok(StudyModel::Simulation { base }) => Some(base),
            Ok(StudyModel::Ishigami { .. }) => {
                problems.at(
                    "case.model",
                    "calibration needs a simulation (point-mass or rigid-body)",
                );
                None
            }
            Err(e) => {
                problems.absorb(file, "case.parachute", e);
                None
            }
        };
        let model = base
            .as_ref()
            .and_then(|b| b.get("model"))
            .and_then(|m| m.clone().try_into::<ModelKind>().ok());
        let parameters = check_parameters(raw, base.as_ref(), problems);
        let (targets, mut metrics) = check_targets(raw, model, problems);
        let scenarios = check_scenarios(raw, base.as_ref(), problems);
        let twin = check_twin(s, &parameters, &targets, problems);
        let posterior = check_posterior(raw, &parameters, &targets, problems);
        let candidates = check_candidates(raw, base.as_ref(), model, &targets, problems);
        for c in candidates.iter().filter(|c| c.own_case.is_none()) {
            if !metrics.contains(&c.metric) {
                metrics.push(c.metric);
            }
        }
        let (base, model) = (base?, model?);
        let scenario_cases: Vec<Value> = scenarios
            .iter()
            .map(|overrides| {
                let mut case = base.clone();
                for (path, value) in overrides {
                    paths::set(&mut case, path, value.clone());
                }
                case
            })
            .collect();
        // Each scenario is a case a run would build: check it now, not at the first run.
        for (i, case) in scenario_cases.iter().enumerate() {
            if let Err(e) = sweep::case_run::spec_of(case.clone(), &dir, &files) {
                problems.at(
                    format!("scenario[{i}]"),
                    format!("makes an invalid case: {e}"),
                );
            }
        }
        for (i, c) in candidates.iter().enumerate() {
            if let Some(case) = &c.own_case {
                if let Err(e) = sweep::case_run::spec_of(case.clone(), &dir, &files) {
                    problems.at(
                        format!("candidate[{i}].scenario"),
                        format!("makes an invalid case: {e}"),
                    );
                }
            }
        }
        let parachute_file = raw
            .case
            .get("parachute")
            .and_then(Value::as_str)
            .map(|p| dir.join(p));
        // Every file a run can use is in the store now: no evaluation reads the disk.
        files.freeze();
        Some(Calibration {
            file: file.to_path_buf(),
            dir,
            text,
            section: s.clone(),
            model,
            scenario_cases,
            files,
            base,
            scenarios,
            parameters: parameters?,
            targets: targets?,
            metrics,
            parachute_file,
            twin: twin?,
            posterior: posterior?,
            candidates,
        })
    }

    /// Fills a twin experiment's target values from `achieved` (the truth's values, one
    /// per residual column).
    pub fn set_twin_targets(&mut self, achieved: &[Option<f64>]) -> Result<(), InputError> {
        let mut column = 0;
        for t in &mut self.targets {
            let width = t.columns().len();
            if let TargetKind::Scalar {
                metric,
                statistic,
                goal: goal @ None,
            } = &mut t.kind
            {
                let value = achieved.get(column).copied().flatten().ok_or_else(|| {
                    InputError::at_key(
                        &self.file,
                        "fit.twin",
                        format!(
                            "{} is undefined at the true values",
                            scalar_column(*metric, *statistic)
                        ),
                    )
                })?;
                *goal = Some(Goal::Value(value));
            }
            column += width;
        }
        Ok(())
    }

    /// Whether every target has its goal (a twin's are made by simulating the truth).
    pub fn goals_known(&self) -> bool {
        self.targets
            .iter()
            .all(|t| t.goals().iter().all(Option::is_some))
    }

    /// Number of residuals (one per scalar target, one per profile point).
    pub fn residual_count(&self) -> usize {
        self.targets.iter().map(|t| t.goals().len()).sum()
    }

    /// Simulation runs per evaluation: one per scenario, one per candidate with a scenario
    /// of its own.
    pub fn runs_per_evaluation(&self) -> usize {
        self.scenarios.len()
            + self
                .candidates
                .iter()
                .filter(|c| c.own_case.is_some())
                .count()
    }

    /// Column names of the achieved values, one per residual, in target order.
    pub fn target_columns(&self) -> Vec<String> {
        self.targets.iter().flat_map(Target::columns).collect()
    }
}

fn check_section(file: &Path, s: &FitSection, problems: &mut Problems) {
    if let Err(e) = sweep::study::check_folder_name(file, "fit.name", &s.name) {
        problems.absorb(file, "fit.name", e);
    }
    if s.max_evaluations == 0 {
        problems.at("fit.max_evaluations", "expected at least 1");
    }
    match s.particles {
        Some(_) if s.solver != SolverKind::ParticleSwarm => problems.at(
            "fit.particles",
            "a swarm size, only for solver = \"particle-swarm\"",
        ),
        Some(0) => problems.at("fit.particles", "expected a positive swarm size"),
        // argmin's swarm holds every particle's position, velocity and best point: 10^9
        // particles asked for 24 GB and aborted instead of saying so.
        Some(n) if n > MAX_PARTICLES => problems.at(
            "fit.particles",
            format!("{n} is more than {MAX_PARTICLES}: the swarm keeps every particle's position, velocity and best point in memory and evaluates them all at each iteration (usual swarms hold 10 to 100)"),
        ),
        _ => {}
    }
    for (key, value) in [("initial_design", s.initial_design), ("batch", s.batch)] {
        match value {
            Some(_) if s.solver != SolverKind::Surrogate => {
                problems.at(format!("fit.{key}"), "only for solver = \"surrogate\"")
            }
            Some(0) => problems.at(format!("fit.{key}"), "expected at least 1"),
            Some(n) if n > s.max_evaluations.max(1) => problems.at(
                format!("fit.{key}"),
                format!("{n} exceeds fit.max_evaluations ({})", s.max_evaluations),
            ),
            _ => {}
        }
    }
    if let Some([lo, hi]) = s.window_ft {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            problems.at(
                "fit.window_ft",
                format!("expected [low, high] with low < high, got [{lo}, {hi}]"),
            );
        }
    }
}

fn check_parameters(
    raw: &FitFile,
    base: Option<&Value>,
    problems: &mut Problems,
) -> Option<Vec<Parameter>> {
    if raw.parameters.is_empty() {
        problems.at("parameter", "give at least one [[parameter]] to tune");
        return None;
    }
    let mut parameters = Vec::new();
    let mut complete = true;
    for (i, p) in raw.parameters.iter().enumerate() {
        let key = format!("parameter[{i}]");
        if let Some(base) = base {
            match paths::get(base, &p.path) {
                None => {
                    problems.at(
                        format!("{key}.path"),
                        format!(
                            "{:?} is not a path of the case; nearest valid paths: {}",
                            p.path,
                            paths::nearest(base, &p.path, 5).join(", ")
                        ),
                    );
                    complete = false;
                }
                Some(Value::Float(_)) => {}
                Some(Value::Integer(_)) => {
                    problems.at(format!("{key}.path"), format!("{:?} is an integer key; fit's solvers move continuously, so they tune floating-point coefficients only (sweep an integer key with a grid study instead)", p.path));
                    complete = false;
                }
                Some(other) => {
                    problems.at(
                        format!("{key}.path"),
                        format!(
                            "{:?} holds a {}; only numbers can be tuned",
                            p.path,
                            other.type_str()
                        ),
                    );
                    complete = false;
                }
            }
        }
        let [low, high] = p.bounds;
        let bounds_ok = low.is_finite() && high.is_finite() && low < high;
        if !bounds_ok {
            problems.at(
                format!("{key}.bounds"),
                format!(
                    "[{low}, {high}] is empty or not finite; expected [low, high] with low < high"
                ),
            );
            complete = false;
        } else if !(p.initial.is_finite() && p.initial >= low && p.initial <= high) {
            problems.at(
                format!("{key}.initial"),
                format!("{} lies outside bounds [{low}, {high}]", p.initial),
            );
            complete = false;
        }
        if raw.parameters[..i].iter().any(|q| q.path == p.path) {
            problems.at(
                format!("{key}.path"),
                format!("{:?} is given twice", p.path),
            );
            complete = false;
        }
        let prior = match (p.prior.as_deref(), p.prior_mean, p.prior_sd) {
            (None | Some("uniform"), None, None) => Some(Prior::Uniform),
            (Some("log-uniform"), None, None) => {
                if bounds_ok && low <= 0.0 {
                    problems.at(
                        format!("{key}.prior"),
                        format!("\"log-uniform\" needs positive bounds, got [{low}, {high}]"),
                    );
                    None
                } else {
                    Some(Prior::LogUniform)
                }
            }
            (Some("normal"), Some(mean), Some(sd)) => {
                if !(mean.is_finite() && sd.is_finite() && sd > 0.0) {
                    problems.at(format!("{key}.prior_sd"), format!("a normal prior needs a finite prior_mean and a positive prior_sd, got {mean} and {sd}"));
                    None
                } else {
                    Some(Prior::Normal { mean, sd })
                }
            }
            (Some("normal"), _, _) => {
                problems.at(
                    format!("{key}.prior"),
                    "\"normal\" needs prior_mean and prior_sd",
                );
                None
            }
            (Some(name @ ("uniform" | "log-uniform")), _, _) => {
                problems.at(
                    format!("{key}.prior"),
                    format!("{name:?} takes no prior_mean or prior_sd (they belong to \"normal\")"),
                );
                None
            }
            (None, _, _) => {
                problems.at(
                    format!("{key}.prior"),
                    "prior_mean and prior_sd belong to prior = \"normal\"; give it",
                );
                None
            }
            (Some(other), _, _) => {
                problems.at(
                    format!("{key}.prior"),
                    format!("unknown prior {other:?}; valid: uniform, log-uniform, normal"),
                );
                None
            }
        };
        match prior {
            Some(prior) if complete => parameters.push(Parameter {
                path: p.path.clone(),
                initial: p.initial,
                low,
                high,
                prior,
            }),
            _ => complete = false,
        }
    }
    (complete && base.is_some()).then_some(parameters)
}

fn check_targets(
    raw: &FitFile,
    model: Option<ModelKind>,
    problems: &mut Problems,
) -> (Option<Vec<Target>>, Vec<Metric>) {
    let twin = raw.fit.twin.is_some();
    if raw.targets.is_empty() {
        problems.at("target", "give at least one [[target]]");
        return (None, Vec::new());
    }
    let mut targets = Vec::new();
    let mut metrics = Vec::new();
    let mut complete = true;
    for (i, t) in raw.targets.iter().enumerate() {
        let key = format!("target[{i}]");
        let before = problems.list.len();
        if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
            problems.at(
                format!("{key}.tolerance"),
                format!("expected a positive number, got {}", t.tolerance),
            );
        }
        if !(t.weight.is_finite() && t.weight > 0.0) {
            problems.at(
                format!("{key}.weight"),
                format!("expected a positive number, got {}", t.weight),
            );
        }
        for (name, v) in [
            ("value", t.value),
            ("at_least", t.at_least),
            ("at_most", t.at_most),
        ] {
            if v.is_some_and(|v| !v.is_finite()) {
                problems.at(format!("{key}.{name}"), "expected a finite number");
            }
        }
        if let (Some(lo), Some(hi)) = (t.at_least, t.at_most) {
            if lo > hi {
                problems.at(
                    key.clone(),
                    format!("at_least ({lo}) exceeds at_most ({hi}); nothing can meet both"),
                );
            }
        }
        let bounds = t.at_least.is_some() || t.at_most.is_some();
        let kind = match (t.metric.as_str(), t.value, &t.points) {
            ("cd_eff" | "cd_eff_ratio", None, Some(points)) if !bounds && t.statistic.is_none() => {
                if points.is_empty() || points.iter().any(|[h, v]| !h.is_finite() || !v.is_finite())
                {
                    problems.at(
                        format!("{key}.points"),
                        "expected a non-empty list of finite [altitude_ft, value] pairs",
                    );
                    None
                } else if twin {
                    problems.at("fit.twin", "twin experiments take scalar targets only");
                    None
                } else if t.metric == "cd_eff" {
                    Some(TargetKind::CdEff(points.clone()))
                } else {
                    Some(TargetKind::CdEffRatio(points.clone()))
                }
            }
            ("cd_eff" | "cd_eff_ratio", _, _) => {
                problems.at(key.clone(), format!("{:?} is a profile: give `points = [[altitude_ft, value], ...]` and no `value`, `at_least`, `at_most` or `statistic` (for one altitude use the metric cd_eff_at_<altitude>_ft)", t.metric));
                None
            }
            (name, value, None) => {
                let goal = match (value, bounds) {
                    (Some(_), _) if twin => {
                        problems.at(format!("{key}.value"), "a twin experiment makes its target values by simulating fit.twin; remove `value`");
                        None
                    }
                    (None, false) if twin => Some(None),
                    (Some(v), false) => Some(Some(Goal::Value(v))),
                    (None, true) => Some(Some(Goal::Bounds {
                        at_least: t.at_least,
                        at_most: t.at_most,
                    })),
                    _ => {
                        problems.at(key.clone(), format!("metric {name:?} needs `value = ...` (reached within `tolerance`) or bounds `at_least`/`at_most`, one or the other"));
                        None
                    }
                };
                let statistic = t.statistic.unwrap_or_default();
                let metric = check_metric(problems, &key, name, statistic, model);
                match (metric, goal) {
                    (Some(metric), Some(goal)) => {
                        if !metrics.contains(&metric) {
                            metrics.push(metric);
                        }
                        Some(TargetKind::Scalar {
                            metric,
                            statistic,
                            goal,
                        })
                    }
                    _ => None,
                }
            }
            (name, _, Some(_)) => {
                problems.at(key.clone(), format!("metric {name:?} takes no `points` (profiles are \"cd_eff\" and \"cd_eff_ratio\")"));
                None
            }
        };
        match kind {
            Some(kind) if problems.list.len() == before => {
                let target = Target {
                    kind,
                    tolerance: t.tolerance,
                    weight: t.weight,
                };
                if let Some(twice) = target
                    .columns()
                    .iter()
                    .find(|c| targets.iter().any(|o: &Target| o.columns().contains(c)))
                {
                    problems.at(key.clone(), format!("{twice} is already a target; give one target per metric and statistic (a range takes both at_least and at_most)"));
                    complete = false;
                } else {
                    targets.push(target);
                }
            }
            _ => complete = false,
        }
    }
    (complete.then_some(targets), metrics)
}

/// Checks a table of `"path" = value` overrides at `key` against the base case; returns them
/// with values of the case's types.
fn check_overrides(
    key: &str,
    table: &toml::Table,
    base: &Value,
    tuned: &[String],
    problems: &mut Problems,
) -> Vec<(String, Value)> {
    let mut overrides = Vec::new();
    for (path, value) in table {
        let Some(leaf) = paths::get(base, path) else {
            problems.at(
                key,
                format!(
                    "{path:?} is not a path of the case; nearest valid paths: {}",
                    paths::nearest(base, path, 5).join(", ")
                ),
            );
            continue;
        };
        let value = match (leaf, value) {
            (Value::Float(_), Value::Integer(v)) => Value::Float(*v as f64),
            (l, v) if std::mem::discriminant(l) == std::mem::discriminant(v) => v.clone(),
            (l, v) => {
                problems.at(
                    format!("{key}.{path}"),
                    format!(
                        "expected a {} like the case's, got {}",
                        l.type_str(),
                        v.type_str()
                    ),
                );
                continue;
            }
        };
        if let Value::Float(f) = value {
            if !f.is_finite() {
                problems.at(
                    format!("{key}.{path}"),
                    format!("expected a finite number, got {f}"),
                );
                continue;
            }
        }
        if tuned.contains(path) {
            problems.at(format!("{key}.{path}"), "is also a tuned parameter");
            continue;
        }
        overrides.push((path.clone(), value));
    }
    overrides
}

fn tuned_paths(raw: &FitFile) -> Vec<String> {
    raw.parameters.iter().map(|p| p.path.clone()).collect()
}

fn check_scenarios(
    raw: &FitFile,
    base: Option<&Value>,
    problems: &mut Problems,
) -> Vec<Vec<(String, Value)>> {
    let tuned = tuned_paths(raw);
    let mut scenarios = Vec::new();
    if let Some(base) = base {
        for (i, table) in raw.scenarios.iter().enumerate() {
            scenarios.push(check_overrides(
                &format!("scenario[{i}]"),
                table,
                base,
                &tuned,
                problems,
            ));
        }
    }
    if scenarios.is_empty() {
        scenarios.push(Vec::new());
    }
    scenarios
}

fn check_twin(
    s: &FitSection,
    parameters: &Option<Vec<Parameter>>,
    targets: &Option<Vec<Target>>,
    problems: &mut Problems,
) -> Option<Option<Vec<f64>>> {
    let Some(table) = &s.twin else {
        return Some(None);
    };
    let parameters = parameters.as_ref()?;
    let mut values = Vec::new();
    let mut complete = true;
    for p in parameters {
        match table.get(&p.path).and_then(number) {
            None => {
                problems.at("fit.twin", format!("give the true value of every tuned parameter; {:?} is missing or not a number", p.path));
                complete = false;
            }
            Some(v) if !(v >= p.low && v <= p.high) => {
                problems.at(
                    format!("fit.twin.{}", p.path),
                    format!(
                        "the true value {v} lies outside the parameter's bounds [{}, {}]",
                        p.low, p.high
                    ),
                );
                complete = false;
            }
            Some(v) => values.push(v),
        }
    }
    for extra in table
        .keys()
        .filter(|k| !parameters.iter().any(|p| &p.path == *k))
    {
        problems.at("fit.twin", format!("{extra:?} is not a tuned parameter"));
        complete = false;
    }
    targets.as_ref()?;
    complete.then_some(Some(values))
}

fn check_posterior(
    raw: &FitFile,
    parameters: &Option<Vec<Parameter>>,
    targets: &Option<Vec<Target>>,
    problems: &mut Problems,
) -> Option<PosteriorSettings> {
    let spec = raw.posterior.clone().unwrap_or_default();
    let d = raw.parameters.len().max(1);
    let walkers = spec
        .walkers
        .unwrap_or_else(|| (2 * (d + 1)).max(16).next_multiple_of(2));
    if walkers % 2 != 0 || walkers < 2 * (d + 1) || walkers > MAX_WALKERS {
        problems.at("posterior.walkers", format!("{walkers}: expected an even number from 2 (d + 1) = {} to {MAX_WALKERS} (the ensemble moves half its walkers against the other half)", 2 * (d + 1)));
    }
    // 500 kept steps a walker: chains of 50 autocorrelation times of 10 steps, as emcee
    // advises for the quantiles.
    let draws = spec.draws.unwrap_or(500 * walkers);
    if !(MIN_DRAWS..=MAX_DRAWS).contains(&draws) {
        problems.at(
            "posterior.draws",
            format!("{draws}: expected {MIN_DRAWS} to {MAX_DRAWS} draws kept after burn-in"),
        );
    }
    let burn_in = spec.burn_in.unwrap_or(1_000);
    if burn_in > MAX_DRAWS {
        problems.at(
            "posterior.burn_in",
            format!("{burn_in}: at most {MAX_DRAWS} steps"),
        );
    }
    let check_draws = spec.check_draws.unwrap_or(MIN_CHECK_DRAWS);
    if check_draws < MIN_CHECK_DRAWS || check_draws > draws {
        problems.at("posterior.check_draws", format!("{check_draws}: expected at least {MIN_CHECK_DRAWS} draws re-run through the real model (the surrogate's error is measured on them), and no more than the draws kept"));
    }
    let refine_points = spec.refine_points.unwrap_or(2 * d + 2);
    if refine_points == 0 && spec.refine_rounds.is_some_and(|r| r > 0) {
        problems.at(
            "posterior.refine_points",
            "expected at least 1 evaluation per round of refinement",
        );
    }
    let surrogate_points = spec.surrogate_points.unwrap_or(400);
    if surrogate_points < 2 * (d + 1) || surrogate_points > 5_000 {
        problems.at("posterior.surrogate_points", format!("{surrogate_points}: expected {} to 5000 (a Kriging fit costs the cube of its points)", 2 * (d + 1)));
    }
    let columns: Vec<String> = targets.iter().flatten().flat_map(Target::columns).collect();
    for (i, name) in spec.leave_out.iter().enumerate() {
        if targets.is_some() && !columns.contains(name) {
            problems.at(
                format!("posterior.leave_out[{i}]"),
                format!(
                    "{name:?} is not a target column; valid: {}",
                    columns.join(", ")
                ),
            );
        }
    }
    if targets.is_some()
        && !columns.is_empty()
        && columns.iter().all(|c| spec.leave_out.contains(c))
    {
        problems.at(
            "posterior.leave_out",
            "leaves every target out: the likelihood would be flat",
        );
    }
    parameters.as_ref()?;
    Some(PosteriorSettings {
        draws,
        walkers,
        burn_in,
        seed: spec.seed.unwrap_or(raw.fit.seed),
        leave_out: spec.leave_out,
        refine_rounds: spec.refine_rounds.unwrap_or(3),
        refine_points,
        check_draws,
        surrogate_points,
    })
}

fn check_candidates(
    raw: &FitFile,
    base: Option<&Value>,
    model: Option<ModelKind>,
    targets: &Option<Vec<Target>>,
    problems: &mut Problems,
) -> Vec<Candidate> {
    let mut out: Vec<Candidate> = Vec::new();
    let target_columns: Vec<String> = targets.iter().flatten().flat_map(Target::columns).collect();
    for (i, c) in raw.candidates.iter().enumerate() {
        let key = format!("candidate[{i}]");
        let before = problems.list.len();
        if !(c.tolerance.is_finite() && c.tolerance > 0.0) {
            problems.at(format!("{key}.tolerance"), format!("expected a positive number (the standard deviation it would be measured to), got {}", c.tolerance));
        }
        if c.scenario.is_some() && c.statistic.is_some() {
            problems.at(format!("{key}.statistic"), "a candidate with a scenario of its own is that one run's value; remove `statistic`");
        }
        let statistic = c.statistic.unwrap_or_default();
        let metric = check_metric(problems, &key, &c.metric, statistic, model);
        if c.scenario.is_some() && statistic == Statistic::Pooled {
            problems.at(
                format!("{key}.statistic"),
                "\"pooled\" pools the calibration's scenarios",
            );
        }
        let name = match (&c.name, &c.scenario, metric) {
            (Some(n), _, _) => n.clone(),
            (None, None, Some(m)) => scalar_column(m, statistic),
            (None, Some(_), _) => {
                problems.at(format!("{key}.name"), "a candidate with a scenario of its own needs a name (its column), e.g. name = \"coning_period_s_at_spin_2\"");
                String::new()
            }
            (None, None, None) => String::new(),
        };
        if !name.is_empty() {
            let plain = name
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || "_-.".contains(ch));
            if !plain {
                problems.at(
                    format!("{key}.name"),
                    format!("{name:?}: expected letters, digits, '_', '-' or '.'"),
                );
            } else if target_columns.contains(&name) {
                problems.at(
                    format!("{key}"),
                    format!(
                        "{name:?} is already a target (a candidate is an observation not yet used)"
                    ),
                );
            } else if out.iter().any(|o| o.name == name)
                || raw.parameters.iter().any(|p| p.path == name)
                || ["evaluation", "cost", "status", "error", "phase"].contains(&name.as_str())
            {
                problems.at(format!("{key}.name"), format!("{name:?} names another column of evaluations.parquet; give each candidate its own name"));
            }
        }
        let (own_case, own_overrides) = match (&c.scenario, base) {
            (Some(table), Some(base)) => {
                // An experiment of its own may fix a tuned parameter (a known release spin).
                let overrides =
                    check_overrides(&format!("{key}.scenario"), table, base, &[], problems);
                let mut case = base.clone();
                for (path, value) in &overrides {
                    paths::set(&mut case, path, value.clone());
                }
                (Some(case), overrides)
            }
            _ => (None, Vec::new()),
        };
        if let (Some(metric), true) = (metric, problems.list.len() == before) {
            out.push(Candidate {
                name,
                metric,
                statistic,
                tolerance: c.tolerance,
                own_case,
                own_overrides,
            });
        }
    }
    out
}
