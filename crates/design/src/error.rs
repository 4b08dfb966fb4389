//! The error type shared by the designs, the distributions and the sensitivity estimators.
//!
//! Every setting a user can reach (sample counts, dimensions, levels, distribution parameters,
//! model outputs) is validated and reported through [`DesignError`] instead of panicking, so a
//! study file with an impossible setting fails with a message that names the setting.

use thiserror::Error;

/// Why a design, a distribution or a sensitivity analysis could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DesignError {
    /// A design was asked for zero points (or zero trajectories, or zero base samples).
    #[error("the number of {what} must be at least 1 (got 0)")]
    ZeroCount {
        /// What was counted: "samples", "trajectories", ...
        what: &'static str,
    },

    /// A design was asked for zero dimensions (parameters).
    #[error("the number of dimensions (parameters) must be at least 1 (got 0)")]
    ZeroDimensions,

    /// The Saltelli design needs a power-of-two base sample count.
    #[error(
        "the Saltelli design needs the base sample count N to be a power of two >= 2 (got {n}); \
         the convergence properties of the Sobol' sequence only hold for N = 2^k \
         (SALib warns about this), try N = {suggestion}"
    )]
    NotPowerOfTwo {
        /// The rejected count.
        n: usize,
        /// The nearest power of two at or above `n` (at least 2).
        suggestion: usize,
    },

    /// More Sobol' dimensions were requested than the direction-number table holds.
    #[error(
        "the Sobol' sequence supports at most {max} dimensions (Joe-Kuo direction numbers \
         bundled here); {requested} were requested{hint}"
    )]
    TooManyDimensions {
        /// Dimensions requested.
        requested: usize,
        /// Dimensions available.
        max: usize,
        /// Extra explanation, e.g. that a Saltelli design needs 2d dimensions.
        hint: &'static str,
    },

    /// The design would not fit in memory addressable by `usize`, or the Sobol' index overflowed.
    #[error("the design is too large: {what}")]
    TooLarge {
        /// What overflowed.
        what: String,
    },

    /// A full-factorial grid dimension has no levels.
    #[error("grid dimension {dimension} has 0 levels; every dimension needs at least 1")]
    EmptyGridDimension {
        /// 0-based index of the offending dimension.
        dimension: usize,
    },

    /// The Morris design needs an even number of grid levels, at least 2.
    #[error(
        "the Morris design needs an even number of grid levels p >= 2 (got {levels}); \
         with odd p the step p/(2(p-1)) does not land on the grid and the levels are not \
         sampled with equal probability (Morris 1991; SALib requires even p)"
    )]
    InvalidLevels {
        /// The rejected number of levels.
        levels: usize,
    },

    /// A distribution parameter is invalid (non-finite, std <= 0, lo >= hi, ...).
    #[error("invalid {distribution} distribution: {reason}")]
    InvalidDistribution {
        /// Distribution name, as SALib spells it ("unif", "norm", ...).
        distribution: &'static str,
        /// What is wrong with its parameters.
        reason: String,
    },

    /// An unknown distribution name was given to [`crate::Distribution::from_salib`].
    #[error(
        "unknown distribution {name:?}; expected one of \"unif\", \"norm\", \"lognorm\", \
         \"logunif\", \"truncnorm\""
    )]
    UnknownDistribution {
        /// The name as given.
        name: String,
    },

    /// A unit-hypercube coordinate outside the support of the inverse CDF.
    #[error(
        "probability {u} is outside the domain of the {distribution} quantile \
         (needs {domain})"
    )]
    ProbabilityOutOfRange {
        /// The rejected coordinate.
        u: f64,
        /// Distribution name.
        distribution: &'static str,
        /// The accepted domain, e.g. "0 < u < 1".
        domain: &'static str,
    },

    /// The number of points and distributions (or columns) disagree.
    #[error("shape mismatch: {what}")]
    ShapeMismatch {
        /// Description of the mismatch.
        what: String,
    },

    /// Model outputs contain NaN or infinite values (e.g. failed runs).
    #[error(
        "{count} of {total} model outputs are not finite (NaN or infinite, e.g. failed runs); \
         first offending rows: {first_rows:?}; rerun or drop the affected base samples before \
         computing sensitivity indices"
    )]
    NonFiniteOutputs {
        /// How many rows are non-finite.
        count: usize,
        /// How many rows there are.
        total: usize,
        /// The first (up to 10) offending 0-based row indices.
        first_rows: Vec<usize>,
    },

    /// A design coordinate passed to an analysis is NaN or infinite.
    #[error("input row {row}, column {column} is not finite ({value})")]
    NonFiniteInput {
        /// 0-based row.
        row: usize,
        /// 0-based column.
        column: usize,
        /// The offending value.
        value: f64,
    },

    /// The bootstrap confidence level is not strictly between 0 and 1.
    #[error("the confidence level must lie strictly between 0 and 1 (got {conf_level})")]
    InvalidConfidenceLevel {
        /// The rejected level.
        conf_level: f64,
    },

    /// Fewer than two bootstrap resamples (a standard deviation needs at least two).
    #[error("the bootstrap needs at least 2 resamples (got {num_resamples})")]
    TooFewResamples {
        /// The rejected count.
        num_resamples: usize,
    },

    /// The inputs given to the Morris analysis are not a Morris design.
    #[error("trajectory {trajectory}, step {step}: {what}")]
    NotAMorrisTrajectory {
        /// 0-based trajectory index.
        trajectory: usize,
        /// 0-based step within the trajectory (step k goes from row k to row k+1).
        step: usize,
        /// What is wrong.
        what: String,
    },
}
