//! A calibration file as written: the serde types, every table `deny_unknown_fields`, so a
//! misspelt key is a located error. [`super::Calibration::load`] checks them and builds the
//! runtime types.

use serde::Deserialize;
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
    /// Kriging surrogates of the target values on a space-filling start, then each next
    /// evaluation where the expected improvement of the cost is largest (`crate::search`).
    Surrogate,
}

impl SolverKind {
    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::NelderMead => "nelder-mead",
            SolverKind::ParticleSwarm => "particle-swarm",
            SolverKind::GaussNewton => "gauss-newton",
            SolverKind::Surrogate => "surrogate",
        }
    }
}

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
    /// Seed (particle swarm, surrogate designs, the posterior's sampler).
    #[serde(default)]
    pub seed: u64,
    /// Swarm size (particle swarm); 10 + 2 d by default.
    #[serde(default)]
    pub particles: Option<usize>,
    /// Size of the surrogate solver's space-filling start (its first evaluations).
    #[serde(default)]
    pub initial_design: Option<usize>,
    /// Evaluations the surrogate solver picks at once (run in parallel).
    #[serde(default)]
    pub batch: Option<usize>,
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
    /// The posterior's prior within the bounds: "uniform" (the default), "log-uniform", or
    /// "normal" with `prior_mean` and `prior_sd` (truncated to the bounds).
    #[serde(default)]
    pub prior: Option<String>,
    /// Mean of a normal prior.
    #[serde(default)]
    pub prior_mean: Option<f64>,
    /// Standard deviation of a normal prior.
    #[serde(default)]
    pub prior_sd: Option<f64>,
}

/// How a target (or candidate observation) combines the values of the scenarios.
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

/// The optional `[posterior]` table of `fit FILE --posterior`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PosteriorSpec {
    /// Draws kept after burn-in (walkers times kept steps), at least 1,000.
    #[serde(default)]
    pub draws: Option<usize>,
    /// Walkers of the ensemble sampler (even, at least 2 (d + 1)).
    #[serde(default)]
    pub walkers: Option<usize>,
    /// Steps of every walker discarded before the kept ones.
    #[serde(default)]
    pub burn_in: Option<usize>,
    /// Seed of the sampler (default: the fit's seed).
    #[serde(default)]
    pub seed: Option<u64>,
    /// Target columns left out of the likelihood (e.g. one known to be out of reach).
    #[serde(default)]
    pub leave_out: Vec<String>,
    /// Rounds of refinement: real evaluations where the posterior lives, then a refit.
    #[serde(default)]
    pub refine_rounds: Option<usize>,
    /// Real evaluations per round of refinement.
    #[serde(default)]
    pub refine_points: Option<usize>,
    /// Posterior draws re-run through the real model to check the surrogates (at least 20).
    #[serde(default)]
    pub check_draws: Option<usize>,
    /// Most real evaluations a surrogate is fitted on (the lowest-cost half and a
    /// space-filling rest, when a calibration made more).
    #[serde(default)]
    pub surrogate_points: Option<usize>,
}

/// One `[[candidate]]`: an observation that could be added, for `--posterior` to rank by how
/// much it would narrow what the targets leave loose.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateSpec {
    /// Its name (a column of `evaluations.parquet`); needed when it has a scenario of its
    /// own, else the metric's column name.
    #[serde(default)]
    pub name: Option<String>,
    /// A sweep metric.
    pub metric: String,
    /// How the calibration's scenarios' values combine (mean by default); a candidate with a
    /// `scenario` of its own is that one run's value and takes none.
    #[serde(default)]
    pub statistic: Option<Statistic>,
    /// The standard deviation it would be measured to (in the metric's unit).
    pub tolerance: f64,
    /// A scenario of its own (`"path" = value` overrides of the case, e.g. a second release
    /// spin): the candidate is then that one run's metric, not a statistic over the
    /// calibration's scenarios.
    #[serde(default)]
    pub scenario: Option<toml::Table>,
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
    /// Options of `--posterior`.
    #[serde(default)]
    pub posterior: Option<PosteriorSpec>,
    /// Observations `--posterior` ranks.
    #[serde(default, rename = "candidate")]
    pub candidates: Vec<CandidateSpec>,
}
