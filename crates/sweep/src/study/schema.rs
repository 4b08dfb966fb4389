//! The study file as written: `[study]`, `[case]`, `[[parameter]]` and `[[row]]`, with
//! serde rejecting unknown keys (and naming the line and column of any syntax or type
//! error). Nothing here is checked beyond types; [`super::Study::load`] does the rest.

use super::sampler::SamplerKind;
use serde::Deserialize;
use std::path::PathBuf;
use toml::Value;

/// The `[study]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySection {
    /// Output folder name under `results/`.
    pub name: String,
    /// What the study is for.
    #[serde(default)]
    pub description: String,
    /// Sampler; `single` when there are no parameters.
    #[serde(default)]
    pub sampler: Option<SamplerKind>,
    /// Runs (random, lhs), base samples N (sobol) or trajectories (morris).
    #[serde(default)]
    pub samples: Option<usize>,
    /// Seed of the design and of every run's own seed.
    #[serde(default)]
    pub seed: u64,
    /// Per-run scalars to compute.
    #[serde(default)]
    pub metrics: Option<Vec<String>>,
    /// Also write every run's trajectory.
    #[serde(default)]
    pub trajectories: bool,
    /// Morris grid levels p (even).
    #[serde(default)]
    pub levels: Option<usize>,
    /// CSV of rows for the `list` sampler (header = parameter paths).
    #[serde(default)]
    pub rows_file: Option<PathBuf>,
    /// Metrics use only samples between these altitudes [low, high] (ft).
    #[serde(default)]
    pub window_ft: Option<[f64; 2]>,
    /// Confidence level of sensitivity intervals.
    #[serde(default = "default_conf_level")]
    pub conf_level: f64,
    /// Bootstrap resamples of sensitivity intervals.
    #[serde(default = "default_num_resamples")]
    pub num_resamples: usize,
    /// Sobol studies: Saltelli's N (2d + 2) design and the second-order indices S2 too.
    #[serde(default)]
    pub second_order: bool,
    /// Indices from a surrogate of a sampled design (`lhs`, `random`) instead of none.
    #[serde(default)]
    pub sensitivity: Option<SensitivityMethod>,
    /// `sensitivity = "pce"`: the leave-one-out error above which a metric's indices are
    /// flagged as unreliable.
    #[serde(default)]
    pub max_loo_error: Option<f64>,
    /// `sensitivity = "pce"`: the highest total degree the expansion may reach.
    #[serde(default)]
    pub pce_max_degree: Option<usize>,
    /// What `sweep report` draws for this study.
    #[serde(default)]
    pub report: ReportKind,
    /// Pairs of metrics `sweep report` also draws against each other, one point per run
    /// coloured by its motion: `[["coning_half_angle_deg", "cd_eff_at_150000_ft"]]`.
    #[serde(default)]
    pub report_pairs: Vec<[String; 2]>,
}

/// How a sampled design's sensitivity indices are computed (`[study] sensitivity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensitivityMethod {
    /// A sparse polynomial chaos expansion of each metric (the `surrogate` crate): S1, ST and
    /// S2 in closed form from its coefficients, with its leave-one-out error.
    Pce,
}

impl SensitivityMethod {
    /// The name used in study files and in the `method` column.
    pub fn name(self) -> &'static str {
        match self {
            SensitivityMethod::Pce => "pce",
        }
    }
}

/// What `sweep report` makes of a study (`[study] report`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReportKind {
    /// Each metric against each parameter, and the sensitivity indices of sobol and morris
    /// studies (the default).
    #[default]
    Metrics,
    /// A reproduction of the report's campaign (Section III): the correlation table, coning
    /// period, C_D,eff and Figs. 4-16 from every run's trajectory. Needs `trajectories = true`
    /// and a triangle wind.
    Campaign,
}

fn default_conf_level() -> f64 {
    0.95
}
fn default_num_resamples() -> usize {
    100
}

/// Distribution of a sampled parameter (SALib's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DistributionKind {
    /// Uniform on `range`.
    Uniform,
    /// Log-uniform on `range` (0 < low).
    Loguniform,
    /// Normal with `mean`, `std`.
    Normal,
    /// Log-normal: the logarithm is normal with `mean`, `std`.
    Lognormal,
}

/// One `[[parameter]]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSpec {
    /// Dotted path into the case.
    pub path: String,
    /// Explicit values (numbers or strings).
    #[serde(default)]
    pub values: Option<Vec<Value>>,
    /// Bounds [low, high].
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// Grid points across `range`.
    #[serde(default)]
    pub steps: Option<usize>,
    /// Distribution for sampled studies.
    #[serde(default)]
    pub distribution: Option<DistributionKind>,
    /// Mean (normal) or mean of the logarithm (lognormal).
    #[serde(default)]
    pub mean: Option<f64>,
    /// Standard deviation (normal) or of the logarithm (lognormal).
    #[serde(default)]
    pub std: Option<f64>,
}

/// A whole study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// `[study]`.
    pub study: StudySection,
    /// `[case]`, kept as a value tree so parameters can address any leaf.
    pub case: Value,
    /// `[[parameter]]` tables.
    #[serde(default, rename = "parameter")]
    pub parameters: Vec<ParameterSpec>,
    /// `[[row]]` tables for the `list` sampler: path = value.
    #[serde(default, rename = "row")]
    pub rows: Vec<toml::Table>,
}
