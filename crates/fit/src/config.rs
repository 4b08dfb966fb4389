//! Calibration files: the case (as in a study), the coefficients to tune with their
//! bounds, and the targets to reach. Everything is checked before the first simulation.

use serde::Deserialize;
use sim_core::inputs::InputFiles;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use sweep::metrics::Metric;
use sweep::paths;
use sweep::study::{prepare_model, InputError, StudyModel};
use toml::Value;

/// Optimisers on offer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// argmin's Nelder-Mead simplex, on bounded parameters through a sine transform.
    NelderMead,
    /// argmin's particle swarm, on the bounds directly; each swarm step runs in parallel.
    ParticleSwarm,
    /// argmin's Gauss-Newton on the weighted residuals, with a forward-difference Jacobian.
    GaussNewton,
}

impl SolverKind {
    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::NelderMead => "nelder-mead",
            SolverKind::ParticleSwarm => "particle-swarm",
            SolverKind::GaussNewton => "gauss-newton",
        }
    }
}

/// Most particles of a swarm (`fit.particles`).
pub const MAX_PARTICLES: usize = 10_000;

fn default_max_evaluations() -> usize {
    200
}
fn default_weight() -> f64 {
    1.0
}

/// The `[fit]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSection {
    /// Output folder name under `results/`.
    pub name: String,
    /// What is calibrated, and to what.
    #[serde(default)]
    pub description: String,
    /// The optimiser.
    pub solver: SolverKind,
    /// Budget of objective evaluations (each runs every scenario once).
    #[serde(default = "default_max_evaluations")]
    pub max_evaluations: usize,
    /// Seed (particle swarm).
    #[serde(default)]
    pub seed: u64,
    /// Swarm size (particle swarm); 10 + 2 d by default.
    #[serde(default)]
    pub particles: Option<usize>,
    /// Metrics use only samples between these altitudes [low, high] (ft).
    #[serde(default)]
    pub window_ft: Option<[f64; 2]>,
    /// A twin experiment: the true value of every tuned parameter. The targets' values are
    /// then made by simulating these (targets give no `value`), and the fit must recover them.
    #[serde(default)]
    pub twin: Option<toml::Table>,
}

/// One `[[parameter]]` to tune.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Dotted path into the case (numeric leaf).
    pub path: String,
    /// Starting value.
    pub initial: f64,
    /// [low, high], containing `initial`.
    pub bounds: [f64; 2],
}

/// One `[[target]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// A sweep metric, or `cd_eff` / `cd_eff_ratio` with `points`.
    pub metric: String,
    /// How the per-scenario values are combined: `mean` (default), `spread` (population
    /// standard deviation), `min`, `max`; `pooled` for the correlation metrics (all
    /// scenarios' steady-state points in one correlation, as the report's Figs. 14-15).
    #[serde(default)]
    pub statistic: Option<Statistic>,
    /// The value to reach (two-sided, within `tolerance`).
    #[serde(default)]
    pub value: Option<f64>,
    /// Reached when the achieved value is at most this (one-sided).
    #[serde(default)]
    pub at_most: Option<f64>,
    /// Reached when the achieved value is at least this (one-sided).
    #[serde(default)]
    pub at_least: Option<f64>,
    /// `[[altitude_ft, value], ...]` for profile metrics (C_D,eff or its ratio to 150,000 ft).
    #[serde(default)]
    pub points: Option<Vec<[f64; 2]>>,
    /// Reached when |achieved - value| <= tolerance (each point, for profiles); for a bound,
    /// the scale of its residual.
    pub tolerance: f64,
    /// Relative weight in the cost.
    #[serde(default = "default_weight")]
    pub weight: f64,
}

/// How a target combines the values of the calibration's scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Statistic {
    /// The mean over scenarios.
    #[default]
    Mean,
    /// The population standard deviation over scenarios.
    Spread,
    /// The smallest value.
    Min,
    /// The largest value.
    Max,
    /// One correlation of every scenario's steady-state points (correlation metrics only).
    Pooled,
}

impl Statistic {
    /// The name in files.
    pub fn name(self) -> &'static str {
        match self {
            Statistic::Mean => "mean",
            Statistic::Spread => "spread",
            Statistic::Min => "min",
            Statistic::Max => "max",
            Statistic::Pooled => "pooled",
        }
    }
}

/// A whole calibration file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitFile {
    /// `[fit]`.
    pub fit: FitSection,
    /// `[case]`, as in a study file.
    pub case: Value,
    /// Optional `[[scenario]]` tables of `"path" = value` overrides; targets are met by the
    /// mean over scenarios, so one coefficient set serves all (e.g. several wind fields).
    #[serde(default, rename = "scenario")]
    pub scenarios: Vec<toml::Table>,
    /// Coefficients to tune.
    #[serde(rename = "parameter")]
    pub parameters: Vec<ParameterSpec>,
    /// What to reach.
    #[serde(rename = "target")]
    pub targets: Vec<TargetSpec>,
}

/// What a target measures.
#[derive(Debug, Clone, PartialEq)]
pub enum TargetKind {
    /// A per-run scalar of the sweep, combined over scenarios.
    Scalar(Metric, Statistic),
    /// C_D,eff at altitudes: (altitude_ft, value), averaged over scenarios.
    CdEff(Vec<[f64; 2]>),
    /// C_D,eff divided by its value at 150,000 ft (the report's Figure 7).
    CdEffRatio(Vec<[f64; 2]>),
}

/// What a target asks of its achieved value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// Within `tolerance` of the value.
    Value(f64),
    /// Between the bounds (either may be open).
    Bounds {
        /// At least this.
        at_least: Option<f64>,
        /// At most this.
        at_most: Option<f64>,
    },
}

impl Goal {
    /// The residual of `achieved` (before weight): (a - v) / tolerance for a value; the
    /// distance outside the bounds over the tolerance (0 inside) for bounds.
    pub fn residual(&self, achieved: f64, tolerance: f64) -> f64 {
        match *self {
            Goal::Value(v) => (achieved - v) / tolerance,
            Goal::Bounds { at_least, at_most } => {
                let below = at_least.map_or(0.0, |lo| (lo - achieved).max(0.0));
                let above = at_most.map_or(0.0, |hi| (achieved - hi).max(0.0));
                (above - below) / tolerance
            }
        }
    }

    /// Whether `achieved` meets the goal.
    pub fn met(&self, achieved: f64, tolerance: f64) -> bool {
        match *self {
            Goal::Value(v) => (achieved - v).abs() <= tolerance,
            Goal::Bounds { at_least, at_most } => {
                at_least.is_none_or(|lo| achieved >= lo) && at_most.is_none_or(|hi| achieved <= hi)
            }
        }
    }

    /// How it reads in reports: "7 +- 0.3", "<= 0.2", "in [0.65, 0.95]".
    pub fn describe(&self, tolerance: f64) -> String {
        match *self {
            Goal::Value(v) => format!("{v} +- {tolerance}"),
            Goal::Bounds {
                at_least: Some(lo),
                at_most: Some(hi),
            } => format!("in [{lo}, {hi}]"),
            Goal::Bounds {
                at_least: Some(lo),
                at_most: None,
            } => format!(">= {lo}"),
            Goal::Bounds {
                at_least: None,
                at_most: Some(hi),
            } => format!("<= {hi}"),
            Goal::Bounds { .. } => "any".into(),
        }
    }
}

/// A checked target.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// What it measures.
    pub kind: TargetKind,
    /// The goal of a scalar target (profiles carry their values in their points).
    pub goal: Goal,
    /// Tolerance (per value).
    pub tolerance: f64,
    /// Weight.
    pub weight: f64,
}

impl Target {
    /// Column names of the achieved values, one per residual: the metric's name for a mean,
    /// suffixed by the statistic otherwise (`coning_period_s_spread`,
    /// `correlation_slope_pooled`).
    pub fn columns(&self) -> Vec<String> {
        match &self.kind {
            TargetKind::Scalar(m, Statistic::Mean) => vec![m.name().into_owned()],
            TargetKind::Scalar(m, s) => vec![format!("{}_{}", m.name(), s.name())],
            TargetKind::CdEff(p) => p
                .iter()
                .map(|[h, _]| format!("cd_eff_at_{h:.0}_ft"))
                .collect(),
            TargetKind::CdEffRatio(p) => p
                .iter()
                .map(|[h, _]| format!("cd_eff_ratio_at_{h:.0}_ft"))
                .collect(),
        }
    }

    /// The goals, one per residual.
    pub fn goals(&self) -> Vec<Goal> {
        match &self.kind {
            TargetKind::Scalar(..) => vec![self.goal],
            TargetKind::CdEff(p) | TargetKind::CdEffRatio(p) => {
                p.iter().map(|[_, v]| Goal::Value(*v)).collect()
            }
        }
    }

    fn kind_name(&self) -> String {
        self.columns().join(", ")
    }

    /// The name of what is measured.
    pub fn metric_name(&self) -> String {
        match &self.kind {
            TargetKind::Scalar(m, _) => m.name().into_owned(),
            TargetKind::CdEff(_) => "cd_eff".into(),
            TargetKind::CdEffRatio(_) => "cd_eff_ratio".into(),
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
    /// The sweep metrics the targets need.
    pub metrics: Vec<Metric>,
    /// The parachute file the case loads (for best.toml).
    pub parachute_file: Option<PathBuf>,
    /// The true parameter values of a twin experiment, in parameter order.
    pub twin: Option<Vec<f64>>,
}

fn err(file: &Path, message: impl std::fmt::Display) -> InputError {
    InputError::in_file(file, sim_core::Problem::from_line(message.to_string()))
}

impl Calibration {
    /// Reads and checks a calibration file.
    pub fn load(file: &Path) -> Result<Calibration, InputError> {
        if file.is_dir() {
            return Err(err(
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
        let dir = sweep::study::folder_of(file);
        let s = &raw.fit;
        sweep::study::check_folder_name(file, "fit.name", &s.name)?;
        if s.max_evaluations == 0 {
            return Err(err(file, "fit.max_evaluations: expected at least 1"));
        }
        if s.particles == Some(0)
            || (s.particles.is_some() && s.solver != SolverKind::ParticleSwarm)
        {
            return Err(err(
                file,
                "fit.particles: a positive swarm size, only for solver = \"particle-swarm\"",
            ));
        }
        // argmin's swarm holds every particle's position, velocity and best point: 10^9
        // particles asked for 24 GB and aborted instead of saying so.
        if let Some(p) = s.particles.filter(|&p| p > MAX_PARTICLES) {
            return Err(err(
                file,
                format!("fit.particles: {p} is more than {MAX_PARTICLES}: the swarm keeps every particle's position, velocity and best point in memory and evaluates them all at each iteration (usual swarms hold 10 to 100)"),
            ));
        }
        let parachute_file = raw
            .case
            .get("parachute")
            .and_then(Value::as_str)
            .map(|p| dir.join(p));
        let files = Arc::new(InputFiles::new());
        let base = match prepare_model(file, &dir, raw.case.clone(), &files)? {
            StudyModel::Simulation { base } => base,
            StudyModel::Ishigami { .. } => {
                return Err(err(
                    file,
                    "case.model: calibration needs a simulation (point-mass or rigid-body)",
                ))
            }
        };
        if raw.parameters.is_empty() {
            return Err(err(
                file,
                "parameter: give at least one [[parameter]] to tune",
            ));
        }
        let mut parameters = Vec::new();
        for (i, p) in raw.parameters.iter().enumerate() {
            let key = format!("parameter[{i}]");
            let Some(leaf) = paths::get(&base, &p.path) else {
                return Err(err(
                    file,
                    format!(
                        "{key}.path: {:?} is not a path of the case; nearest valid paths: {}",
                        p.path,
                        paths::nearest(&base, &p.path, 5).join(", ")
                    ),
                ));
            };
            match leaf {
                Value::Float(_) => {}
                Value::Integer(_) => {
                    return Err(err(
                        file,
                        format!(
                            "{key}.path: {:?} is an integer key; fit's solvers move continuously, so they tune floating-point coefficients only (sweep an integer key with a grid study instead)",
                            p.path
                        ),
                    ))
                }
                other => {
                    return Err(err(
                        file,
                        format!(
                            "{key}.path: {:?} holds a {}; only numbers can be tuned",
                            p.path,
                            other.type_str()
                        ),
                    ))
                }
            }
            let [low, high] = p.bounds;
            if !(low.is_finite() && high.is_finite() && low < high) {
                return Err(err(file, format!("{key}.bounds: [{low}, {high}] is empty or not finite; expected [low, high] with low < high")));
            }
            if !(p.initial.is_finite() && p.initial >= low && p.initial <= high) {
                return Err(err(
                    file,
                    format!(
                        "{key}.initial: {} lies outside bounds [{low}, {high}]",
                        p.initial
                    ),
                ));
            }
            if parameters.iter().any(|q: &Parameter| q.path == p.path) {
                return Err(err(
                    file,
                    format!("{key}.path: {:?} is given twice", p.path),
                ));
            }
            parameters.push(Parameter {
                path: p.path.clone(),
                initial: p.initial,
                low,
                high,
            });
        }
        if raw.targets.is_empty() {
            return Err(err(file, "target: give at least one [[target]]"));
        }
        let mut targets = Vec::new();
        let mut metrics = Vec::new();
        for (i, t) in raw.targets.iter().enumerate() {
            let key = format!("target[{i}]");
            if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
                return Err(err(
                    file,
                    format!(
                        "{key}.tolerance: expected a positive number, got {}",
                        t.tolerance
                    ),
                ));
            }
            if !(t.weight.is_finite() && t.weight > 0.0) {
                return Err(err(
                    file,
                    format!("{key}.weight: expected a positive number, got {}", t.weight),
                ));
            }
            let bounds = t.at_least.is_some() || t.at_most.is_some();
            for (name, v) in [
                ("value", t.value),
                ("at_least", t.at_least),
                ("at_most", t.at_most),
            ] {
                if v.is_some_and(|v| !v.is_finite()) {
                    return Err(err(file, format!("{key}.{name}: expected a finite number")));
                }
            }
            if let (Some(lo), Some(hi)) = (t.at_least, t.at_most) {
                if lo > hi {
                    return Err(err(
                        file,
                        format!(
                            "{key}: at_least ({lo}) exceeds at_most ({hi}); nothing can meet both"
                        ),
                    ));
                }
            }
            let (kind, goal) = match (t.metric.as_str(), t.value, &t.points) {
                ("cd_eff" | "cd_eff_ratio", None, Some(points)) if !bounds && t.statistic.is_none() => {
                    if points.is_empty() || points.iter().any(|[h, v]| !h.is_finite() || !v.is_finite()) {
                        return Err(err(file, format!("{key}.points: expected a non-empty list of finite [altitude_ft, value] pairs")));
                    }
                    let kind = if t.metric == "cd_eff" {
                        TargetKind::CdEff(points.clone())
                    } else {
                        TargetKind::CdEffRatio(points.clone())
                    };
                    (kind, Goal::Value(f64::NAN))
                }
                ("cd_eff" | "cd_eff_ratio", _, _) => {
                    return Err(err(file, format!("{key}: {:?} is a profile: give `points = [[altitude_ft, value], ...]` and no `value`, `at_least`, `at_most` or `statistic` (for one altitude use the metric cd_eff_at_<altitude>_ft)", t.metric)))
                }
                (name, value, None) if value.is_some() != bounds || (s.twin.is_some() && value.is_none() && !bounds) => {
                    if value.is_some() && s.twin.is_some() {
                        return Err(err(file, format!("{key}.value: a twin experiment makes its target values by simulating fit.twin; remove `value`")));
                    }
                    let metric = Metric::parse(name).filter(|m| *m != Metric::Y).ok_or_else(|| {
                        err(file, format!(
                            "{key}.metric: unknown metric {name:?}; valid: {}, cd_eff, cd_eff_ratio",
                            Metric::names_for_messages(false)
                        ))
                    })?;
                    let statistic = t.statistic.unwrap_or_default();
                    let correlation = matches!(metric, Metric::CorrelationSlope | Metric::CorrelationStandardErrorFt);
                    if statistic == Statistic::Pooled && !correlation {
                        return Err(err(file, format!("{key}.statistic: \"pooled\" pools steady-state points, so it applies to correlation_slope and correlation_standard_error_ft only, not {name:?}; valid statistics: mean, spread, min, max")));
                    }
                    if !metrics.contains(&metric) {
                        metrics.push(metric);
                    }
                    let goal = match value {
                        Some(v) => Goal::Value(v),
                        None if bounds => Goal::Bounds { at_least: t.at_least, at_most: t.at_most },
                        None => Goal::Value(f64::NAN), // a twin's value, simulated later
                    };
                    (TargetKind::Scalar(metric, statistic), goal)
                }
                (name, _, None) => {
                    return Err(err(file, format!("{key}: metric {name:?} needs `value = ...` (reached within `tolerance`) or bounds `at_least`/`at_most`, one or the other")))
                }
                (name, _, Some(_)) => {
                    return Err(err(file, format!("{key}: metric {name:?} takes no `points` (profiles are \"cd_eff\" and \"cd_eff_ratio\")")))
                }
            };
            let target = Target {
                kind,
                goal,
                tolerance: t.tolerance,
                weight: t.weight,
            };
            if let Some(twice) = target
                .columns()
                .iter()
                .find(|c| targets.iter().any(|o: &Target| o.columns().contains(c)))
            {
                return Err(err(file, format!("{key}: {twice} is already a target; give one target per metric and statistic (a range takes both at_least and at_most)")));
            }
            targets.push(target);
        }
        let mut scenarios = Vec::new();
        for (i, table) in raw.scenarios.iter().enumerate() {
            let mut overrides = Vec::new();
            for (path, value) in table {
                let Some(leaf) = paths::get(&base, path) else {
                    return Err(err(file, format!("scenario[{i}]: {path:?} is not a path of the case; nearest valid paths: {}", paths::nearest(&base, path, 5).join(", "))));
                };
                let value = match (leaf, value) {
                    (Value::Float(_), Value::Integer(v)) => Value::Float(*v as f64),
                    (l, v) if std::mem::discriminant(l) == std::mem::discriminant(v) => v.clone(),
                    (l, v) => {
                        return Err(err(
                            file,
                            format!(
                                "scenario[{i}].{path}: expected a {} like the case's, got {}",
                                l.type_str(),
                                v.type_str()
                            ),
                        ))
                    }
                };
                if parameters.iter().any(|p| &p.path == path) {
                    return Err(err(
                        file,
                        format!("scenario[{i}].{path}: is also a tuned parameter"),
                    ));
                }
                overrides.push((path.clone(), value));
            }
            scenarios.push(overrides);
        }
        if scenarios.is_empty() {
            scenarios.push(Vec::new());
        }
        if let Some([lo, hi]) = s.window_ft {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(err(
                    file,
                    format!(
                        "fit.window_ft: expected [low, high] with low < high, got [{lo}, {hi}]"
                    ),
                ));
            }
        }
        let twin = match &s.twin {
            None => None,
            Some(table) => {
                let mut values = Vec::new();
                for p in &parameters {
                    let v = table.get(&p.path).and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64))).ok_or_else(|| {
                        err(file, format!("fit.twin: give the true value of every tuned parameter; {:?} is missing or not a number", p.path))
                    })?;
                    if !(v >= p.low && v <= p.high) {
                        return Err(err(file, format!("fit.twin.{}: the true value {v} lies outside the parameter's bounds [{}, {}]", p.path, p.low, p.high)));
                    }
                    values.push(v);
                }
                if let Some(extra) = table
                    .keys()
                    .find(|k| !parameters.iter().any(|p| &p.path == *k))
                {
                    return Err(err(
                        file,
                        format!("fit.twin: {extra:?} is not a tuned parameter"),
                    ));
                }
                if targets
                    .iter()
                    .any(|t| !matches!(t.kind, TargetKind::Scalar(..)))
                {
                    return Err(err(
                        file,
                        "fit.twin: twin experiments take scalar targets only",
                    ));
                }
                Some(values)
            }
        };
        // Every file a run can use is in the store now: no evaluation reads the disk.
        files.freeze();
        Ok(Calibration {
            file: file.to_path_buf(),
            dir,
            text,
            section: raw.fit.clone(),
            scenario_cases: scenarios
                .iter()
                .map(|overrides| {
                    let mut case = base.clone();
                    for (path, value) in overrides {
                        paths::set(&mut case, path, value.clone());
                    }
                    case
                })
                .collect(),
            files,
            base,
            scenarios,
            parameters,
            targets,
            metrics,
            parachute_file,
            twin,
        })
    }

    /// Fills a twin experiment's target values from `achieved` (the truth's values, one
    /// per residual column).
    pub fn set_twin_targets(&mut self, achieved: &[Option<f64>]) -> Result<(), InputError> {
        for (t, a) in self.targets.iter_mut().zip(achieved) {
            if !matches!(t.kind, TargetKind::Scalar(..)) {
                continue;
            }
            let name = t.kind_name();
            if let Goal::Value(v) = &mut t.goal {
                *v = a.ok_or_else(|| {
                    InputError::at_key(
                        &self.file,
                        "fit.twin",
                        format!("{name} is undefined at the true values"),
                    )
                })?;
            }
        }
        Ok(())
    }

    /// Number of residuals (one per scalar target, one per profile point).
    pub fn residual_count(&self) -> usize {
        self.targets.iter().map(|t| t.goals().len()).sum()
    }
}
