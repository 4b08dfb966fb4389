//! Sobol' and Morris sensitivity estimators, computed as SALib's `sobol.analyze` (first, total
//! and second order) and `morris.analyze` do, with bootstrap confidence intervals.
//!
//! Inputs are the model outputs in the row order of [`crate::saltelli`] and
//! [`crate::morris`]. Failed runs should be passed as NaN: they are reported with
//! [`DesignError::NonFiniteOutputs`] instead of contaminating the indices.
//!
//! Confidence intervals follow SALib: `z_{(1+conf)/2} * std_dev(bootstrap estimates)` (ddof = 1),
//! a half-width to put around the point estimate. The bootstrap resamples whole base samples
//! (Sobol') or whole trajectories (Morris) with replacement, drawing from this crate's seeded
//! generator, so results are reproducible but the resamples differ from NumPy's.
//!
//! These estimators hold every output in memory; they are the reference. Studies compute their
//! indices with [`streaming`], which reads the runs table block by block and gives the same
//! point estimates to the bit, with Poisson-bootstrap intervals.

pub mod streaming;

use crate::rng::DesignRng;
use crate::{check_levels, morris_delta, normal_quantile, DesignError, SaltelliOrder};

/// SALib's default confidence level for the bootstrap intervals.
pub const DEFAULT_CONF_LEVEL: f64 = 0.95;

/// SALib's default number of bootstrap resamples.
pub const DEFAULT_NUM_RESAMPLES: usize = 100;

/// First- and total-order Sobol' indices of one parameter, with SALib's field names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolIndex {
    /// First-order index S1 (Saltelli et al. 2010 estimator).
    pub s1: f64,
    /// Half-width of the bootstrap confidence interval of `s1`.
    pub s1_conf: f64,
    /// Total-order index ST (Jansen 1999 estimator).
    pub st: f64,
    /// Half-width of the bootstrap confidence interval of `st`.
    pub st_conf: f64,
}

/// Morris screening measures of one parameter, with SALib's field names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorrisIndex {
    /// Mean of the elementary effects (Morris 1991).
    pub mu: f64,
    /// Mean of the absolute elementary effects (Campolongo, Cariboni & Saltelli 2007).
    pub mu_star: f64,
    /// Sample standard deviation (ddof = 1) of the elementary effects (Morris 1991); NaN with a
    /// single trajectory, as in SALib.
    pub sigma: f64,
    /// Half-width of the bootstrap confidence interval of `mu_star`.
    pub mu_star_conf: f64,
}

/// First- and total-order Sobol' indices from outputs of a [`crate::saltelli`] design.
///
/// `y` holds `N * (d + 2)` outputs in the design's row order: per base sample j,
/// `f(A_j), f(AB_j^(1)), ..., f(AB_j^(d)), f(B_j)`. As in SALib, the outputs are first
/// standardised with their overall mean and standard deviation (the estimator of S1 is not
/// invariant to a shift of the output, and SALib centres it this way), then
///
/// * S1_i = mean(f_B (f_ABi - f_A)) / Var       (Saltelli et al. 2010, Table 2),
/// * ST_i = mean((f_A - f_ABi)^2) / (2 Var)     (Jansen 1999; Saltelli et al. 2010, Table 2),
///
/// with Var the population variance of the concatenation of f_A and f_B. An index whose
/// variance is below machine epsilon, or an output that is constant, gives 0, as SALib does.
///
/// Confidence: `num_resamples` bootstrap resamples of the N base samples (SALib default 100,
/// drawn resample by resample, N indices each, shared by all parameters as in SALib), and
/// `conf = Phi^-1(0.5 + conf_level / 2) * std_dev(estimates, ddof = 1)`.
///
/// # Errors
/// [`DesignError::ZeroDimensions`]; [`DesignError::ShapeMismatch`] if `y.len()` is not a
/// multiple of `d + 2` or gives fewer than 2 base samples; [`DesignError::NonFiniteOutputs`]
/// (NaN or infinite outputs, with a count); [`DesignError::InvalidConfidenceLevel`];
/// [`DesignError::TooFewResamples`].
pub fn sobol_indices(
    y: &[f64],
    d: usize,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<Vec<SobolIndex>, DesignError> {
    sobol_analysis(y, d, SaltelliOrder::First, conf_level, num_resamples, seed)
        .map(|indices| indices.first)
}

/// The second-order Sobol' index of one pair of parameters, with SALib's field names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SobolPair {
    /// The first parameter of the pair (0-based, `i < j`).
    pub i: usize,
    /// The second parameter.
    pub j: usize,
    /// Second-order index S2_ij (Saltelli 2002).
    pub s2: f64,
    /// Half-width of the bootstrap confidence interval of `s2`.
    pub s2_conf: f64,
}

/// First-, total- and second-order indices of one output: SALib's `S1`, `ST` and the upper
/// triangle of `S2`.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolSecondOrder {
    /// S1 and ST of every parameter.
    pub first: Vec<SobolIndex>,
    /// S2 of every pair i < j, in the order (0, 1), (0, 2), ..., (1, 2), ...
    pub pairs: Vec<SobolPair>,
}

/// The pairs i < j of `d` parameters in row order: (0, 1), (0, 2), ..., (d - 2, d - 1).
pub fn parameter_pairs(d: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..d).flat_map(move |i| (i + 1..d).map(move |j| (i, j)))
}

/// First-, total- and second-order Sobol' indices from outputs of a second-order Saltelli
/// design ([`crate::saltelli_of`] with [`SaltelliOrder::Second`]), as SALib's
/// `sobol.analyze(problem, Y, calc_second_order=True)`.
///
/// `y` holds `N * (2d + 2)` outputs: per base sample, `f(A), f(AB^(1..d)), f(BA^(1..d)),
/// f(B)`. S1 and ST are those of [`sobol_indices`] (from A, AB and B; the standardisation
/// uses every output, BA's too, as SALib's does), and
///
/// * S2_ij = mean(f_BAi f_ABj - f_A f_B) / Var - S1_i - S1_j   (Saltelli 2002, eq. 12;
///   SALib's `second_order`),
///
/// with the same bootstrap resamples for every index.
///
/// # Errors
/// As [`sobol_indices`], with N (2d + 2) outputs.
pub fn sobol_indices_second_order(
    y: &[f64],
    d: usize,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<SobolSecondOrder, DesignError> {
    sobol_analysis(y, d, SaltelliOrder::Second, conf_level, num_resamples, seed)
}

/// The estimators of [`sobol_indices`] and [`sobol_indices_second_order`].
fn sobol_analysis(
    y: &[f64],
    d: usize,
    order: SaltelliOrder,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<SobolSecondOrder, DesignError> {
    if d == 0 {
        return Err(DesignError::ZeroDimensions);
    }
    let second = order == SaltelliOrder::Second;
    let rows_per_sample = order.rows_per_sample(d).ok_or(DesignError::TooLarge {
        what: format!("the rows per base sample overflow for d = {d}"),
    })?;
    if !y.len().is_multiple_of(rows_per_sample) || y.len() / rows_per_sample < 2 {
        let (formula, hint) = if second {
            ("N * (2d + 2)", "with second-order rows")
        } else {
            ("N * (d + 2)", "without second-order rows")
        };
        return Err(DesignError::ShapeMismatch {
            what: format!(
                "a Saltelli design for d = {d} parameters has {formula} = N * {rows_per_sample} \
                 outputs with N >= 2, got {} outputs (was the design built with the same d, and \
                 {hint}?)",
                y.len()
            ),
        });
    }
    check_finite(y)?;
    let z = confidence_multiplier(conf_level, num_resamples)?;
    let base_samples = y.len() / rows_per_sample;
    let pairs: Vec<(usize, usize)> = if second {
        parameter_pairs(d).collect()
    } else {
        Vec::new()
    };

    let Some(standardised) = standardise(y) else {
        // Constant output: every index is 0, as SALib returns (with its CONST_RESULT_MSG).
        let zero = SobolIndex {
            s1: 0.0,
            s1_conf: 0.0,
            st: 0.0,
            st_conf: 0.0,
        };
        return Ok(SobolSecondOrder {
            first: vec![zero; d],
            pairs: pairs
                .iter()
                .map(|&(i, j)| SobolPair {
                    i,
                    j,
                    s2: 0.0,
                    s2_conf: 0.0,
                })
                .collect(),
        });
    };
    let output =
        |sample: usize, block_row: usize| standardised[sample * rows_per_sample + block_row];
    let column = |block_row: usize| -> Vec<f64> {
        (0..base_samples).map(|j| output(j, block_row)).collect()
    };
    let f_a = column(0);
    let f_b = column(rows_per_sample - 1);
    let f_ab: Vec<Vec<f64>> = (0..d).map(|i| column(1 + i)).collect();
    let f_ba: Vec<Vec<f64>> = if second {
        (0..d).map(|i| column(1 + d + i)).collect()
    } else {
        Vec::new()
    };
    let columns = SaltelliColumns {
        f_a: &f_a,
        f_b: &f_b,
        f_ab: &f_ab,
        f_ba: &f_ba,
    };

    let all_samples: Vec<usize> = (0..base_samples).collect();
    let point = sobol_estimates(&f_a, &f_b, &f_ab, &all_samples);
    let point_pairs = second_order_estimates(&columns, &pairs, &point, &all_samples);

    let mut rng = DesignRng::new(seed);
    let mut resample = vec![0usize; base_samples];
    // Grown by push rather than preallocated: num_resamples comes from the user.
    let mut bootstrap_s1 = vec![Vec::new(); d];
    let mut bootstrap_st = vec![Vec::new(); d];
    let mut bootstrap_s2 = vec![Vec::new(); pairs.len()];
    for _ in 0..num_resamples {
        for index in resample.iter_mut() {
            *index = rng.below_usize(base_samples);
        }
        let estimates = sobol_estimates(&f_a, &f_b, &f_ab, &resample);
        let pair_estimates = second_order_estimates(&columns, &pairs, &estimates, &resample);
        for (i, (s1, st)) in estimates.into_iter().enumerate() {
            bootstrap_s1[i].push(s1);
            bootstrap_st[i].push(st);
        }
        for (p, s2) in pair_estimates.into_iter().enumerate() {
            bootstrap_s2[p].push(s2);
        }
    }

    Ok(SobolSecondOrder {
        first: point
            .into_iter()
            .enumerate()
            .map(|(i, (s1, st))| SobolIndex {
                s1,
                s1_conf: z * sample_std_dev(&bootstrap_s1[i]),
                st,
                st_conf: z * sample_std_dev(&bootstrap_st[i]),
            })
            .collect(),
        pairs: pairs
            .iter()
            .zip(point_pairs)
            .enumerate()
            .map(|(p, (&(i, j), s2))| SobolPair {
                i,
                j,
                s2,
                s2_conf: z * sample_std_dev(&bootstrap_s2[p]),
            })
            .collect(),
    })
}

/// The standardised outputs of a Saltelli design, one vector per block row (`f_ba` empty for
/// a first-order design).
struct SaltelliColumns<'a> {
    f_a: &'a [f64],
    f_b: &'a [f64],
    f_ab: &'a [Vec<f64>],
    f_ba: &'a [Vec<f64>],
}

/// S2_ij for every pair over the base samples listed in `samples`, from the (S1, ST) of the
/// same samples: SALib's `second_order`,
/// `mean(BA_i AB_j - A B) / var(concat(A, B)) - S1_i - S1_j`.
fn second_order_estimates(
    columns: &SaltelliColumns<'_>,
    pairs: &[(usize, usize)],
    first: &[(f64, f64)],
    samples: &[usize],
) -> Vec<f64> {
    if pairs.is_empty() {
        return Vec::new();
    }
    let (f_a, f_b) = (columns.f_a, columns.f_b);
    let count = samples.len() as f64;
    let variance = saltelli_variance(f_a, f_b, samples);
    pairs
        .iter()
        .map(|&(i, j)| {
            if variance <= f64::EPSILON {
                return 0.0;
            }
            let (f_bai, f_abj) = (&columns.f_ba[i], &columns.f_ab[j]);
            let joint = samples
                .iter()
                .map(|&s| f_bai[s] * f_abj[s] - f_a[s] * f_b[s])
                .sum::<f64>()
                / count;
            joint / variance - first[i].0 - first[j].0
        })
        .collect()
}

/// Population variance of concat(f_A[samples], f_B[samples]), two-pass (SALib's
/// `np.var(np.r_[A, B])`).
fn saltelli_variance(f_a: &[f64], f_b: &[f64], samples: &[usize]) -> f64 {
    let count = samples.len() as f64;
    let mean = samples.iter().map(|&j| f_a[j] + f_b[j]).sum::<f64>() / (2.0 * count);
    samples
        .iter()
        .map(|&j| square(f_a[j] - mean) + square(f_b[j] - mean))
        .sum::<f64>()
        / (2.0 * count)
}

/// (S1_i, ST_i) for every parameter over the base samples listed in `samples` (all of them for
/// the point estimate, a bootstrap resample otherwise). SALib's `first_order` / `total_order`.
fn sobol_estimates(
    f_a: &[f64],
    f_b: &[f64],
    f_ab: &[Vec<f64>],
    samples: &[usize],
) -> Vec<(f64, f64)> {
    let count = samples.len() as f64;
    let variance = saltelli_variance(f_a, f_b, samples);
    f_ab.iter()
        .map(|f_abi| {
            if variance <= f64::EPSILON {
                return (0.0, 0.0);
            }
            // Saltelli et al. (2010), Table 2: V_i = mean(f_B (f_ABi - f_A)).
            let first = samples
                .iter()
                .map(|&j| f_b[j] * (f_abi[j] - f_a[j]))
                .sum::<f64>()
                / count;
            // Jansen (1999): V_Ti = mean((f_A - f_ABi)^2) / 2.
            let total = samples
                .iter()
                .map(|&j| square(f_a[j] - f_abi[j]))
                .sum::<f64>()
                / (2.0 * count);
            (first / variance, total / variance)
        })
        .collect()
}

/// Elementary effects of a [`crate::morris`] design, one vector per factor with one
/// effect per trajectory, as SALib's `_compute_elementary_effects`.
///
/// For the step from row k to row k+1 of a trajectory, the one factor i that changes gets
/// `EE_i = (y_{k+1} - y_k) / delta` if x_i increased and `(y_k - y_{k+1}) / delta` if it
/// decreased (Morris 1991), with `delta = levels / (2 (levels - 1))` on the unit cube. `x` may be
/// the unit-cube design or its scaled parameter values (any increasing map): only which
/// coordinate changes and the sign of the change are used, and, as in SALib, the effect is per
/// unit-cube step, not per physical unit.
///
/// # Errors
/// [`DesignError::ZeroCount`], [`DesignError::ZeroDimensions`], [`DesignError::InvalidLevels`],
/// [`DesignError::ShapeMismatch`] (row counts or lengths), [`DesignError::NonFiniteInput`],
/// [`DesignError::NonFiniteOutputs`], [`DesignError::NotAMorrisTrajectory`] if a step changes
/// no factor or several, or a factor moves twice in one trajectory.
pub fn elementary_effects(
    x: &[Vec<f64>],
    y: &[f64],
    d: usize,
    trajectories: usize,
    levels: usize,
) -> Result<Vec<Vec<f64>>, DesignError> {
    if trajectories == 0 {
        return Err(DesignError::ZeroCount {
            what: "trajectories",
        });
    }
    if d == 0 {
        return Err(DesignError::ZeroDimensions);
    }
    check_levels(levels)?;
    let delta = morris_delta(levels)?;
    let rows = crate::morris_len(trajectories, d)?;
    if x.len() != rows || y.len() != rows {
        return Err(DesignError::ShapeMismatch {
            what: format!(
                "{trajectories} Morris trajectories of d = {d} factors have {rows} rows, got {} \
                 input rows and {} outputs",
                x.len(),
                y.len()
            ),
        });
    }
    for (row, point) in x.iter().enumerate() {
        if point.len() != d {
            return Err(DesignError::ShapeMismatch {
                what: format!(
                    "input row {row} has {} coordinates, expected d = {d}",
                    point.len()
                ),
            });
        }
        if let Some(column) = point.iter().position(|v| !v.is_finite()) {
            return Err(DesignError::NonFiniteInput {
                row,
                column,
                value: point[column],
            });
        }
    }
    check_finite(y)?;

    let mut effects = vec![vec![0.0; trajectories]; d];
    let mut moved = vec![false; d];
    let rows_per_trajectory = d + 1;
    let trajectory_rows = x
        .chunks(rows_per_trajectory)
        .zip(y.chunks(rows_per_trajectory));
    for (trajectory, (points, outputs)) in trajectory_rows.enumerate() {
        moved.iter_mut().for_each(|m| *m = false);
        for (step, (pair, output_pair)) in points.windows(2).zip(outputs.windows(2)).enumerate() {
            let (before, after) = (&pair[0], &pair[1]);
            let not_a_trajectory = |what: String| DesignError::NotAMorrisTrajectory {
                trajectory,
                step,
                what,
            };
            let mut changed = (0..d).filter(|&i| before[i] != after[i]);
            let factor = match (changed.next(), changed.next()) {
                (Some(factor), None) => factor,
                (None, _) => return Err(not_a_trajectory("no factor changes".into())),
                (Some(first), Some(second)) => {
                    return Err(not_a_trajectory(format!(
                        "more than one factor changes (at least {first} and {second})"
                    )))
                }
            };
            if moved[factor] {
                return Err(not_a_trajectory(format!(
                    "factor {factor} moves a second time"
                )));
            }
            moved[factor] = true;
            let difference = output_pair[1] - output_pair[0];
            let signed = if after[factor] > before[factor] {
                difference
            } else {
                -difference
            };
            effects[factor][trajectory] = signed / delta;
        }
    }
    Ok(effects)
}

/// Morris measures mu, mu_star, sigma and mu_star_conf from a [`crate::morris`] design
/// and its outputs, as SALib's `morris.analyze(problem, X, Y, num_resamples, conf_level,
/// num_levels)`.
///
/// From the elementary effects EE_i (see [`elementary_effects`]): `mu` = mean(EE_i) (Morris
/// 1991), `mu_star` = mean(|EE_i|) (Campolongo, Cariboni & Saltelli 2007), `sigma` = sample
/// standard deviation of EE_i with ddof = 1 (Morris 1991; NaN for a single trajectory), and
/// `mu_star_conf` = Phi^-1(0.5 + conf_level / 2) times the ddof-1 standard deviation of mu_star
/// over `num_resamples` bootstrap resamples of the trajectories (drawn factor by factor,
/// resample by resample, as SALib does).
///
/// # Errors
/// Those of [`elementary_effects`], and [`DesignError::InvalidConfidenceLevel`] and
/// [`DesignError::TooFewResamples`].
#[allow(
    clippy::too_many_arguments,
    reason = "mirrors SALib's morris.analyze(problem, X, Y, num_resamples, conf_level, num_levels, seed)"
)]
pub fn morris_indices(
    x: &[Vec<f64>],
    y: &[f64],
    d: usize,
    trajectories: usize,
    levels: usize,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<Vec<MorrisIndex>, DesignError> {
    let z = confidence_multiplier(conf_level, num_resamples)?;
    let effects = elementary_effects(x, y, d, trajectories, levels)?;
    let mut rng = DesignRng::new(seed);
    let count = trajectories as f64;
    Ok(effects
        .iter()
        .map(|factor_effects| {
            let mu = factor_effects.iter().sum::<f64>() / count;
            let mu_star = factor_effects.iter().map(|e| e.abs()).sum::<f64>() / count;
            let bootstrap: Vec<f64> = (0..num_resamples)
                .map(|_| {
                    (0..trajectories)
                        .map(|_| factor_effects[rng.below_usize(trajectories)].abs())
                        .sum::<f64>()
                        / count
                })
                .collect();
            MorrisIndex {
                mu,
                mu_star,
                sigma: sample_std_dev(factor_effects),
                mu_star_conf: z * sample_std_dev(&bootstrap),
            }
        })
        .collect())
}

/// Validates the bootstrap settings and returns z = Phi^-1(0.5 + conf_level / 2), SALib's
/// `norm.ppf(0.5 + conf_level / 2)`.
fn confidence_multiplier(conf_level: f64, num_resamples: usize) -> Result<f64, DesignError> {
    if !(conf_level > 0.0 && conf_level < 1.0) {
        return Err(DesignError::InvalidConfidenceLevel { conf_level });
    }
    if num_resamples < 2 {
        return Err(DesignError::TooFewResamples { num_resamples });
    }
    Ok(normal_quantile(0.5 + conf_level / 2.0))
}

/// Rejects NaN and infinite outputs, reporting how many there are and where.
fn check_finite(y: &[f64]) -> Result<(), DesignError> {
    let bad: Vec<usize> = (0..y.len()).filter(|&row| !y[row].is_finite()).collect();
    if bad.is_empty() {
        return Ok(());
    }
    Err(DesignError::NonFiniteOutputs {
        count: bad.len(),
        total: y.len(),
        first_rows: bad.into_iter().take(10).collect(),
    })
}

/// (y - mean) / std with the population std, as SALib's `(Y - Y.mean()) / Y.std()`;
/// `None` if the output is constant (its indices are then defined as 0).
fn standardise(y: &[f64]) -> Option<Vec<f64>> {
    let first = y.first()?;
    if y.iter().all(|v| v == first) {
        return None;
    }
    let count = y.len() as f64;
    let mean = y.iter().sum::<f64>() / count;
    let std_dev = (y.iter().map(|v| square(v - mean)).sum::<f64>() / count).sqrt();
    if std_dev > 0.0 {
        Some(y.iter().map(|v| (v - mean) / std_dev).collect())
    } else {
        None
    }
}

/// x^2 as one multiplication: `f64::powi` is documented as platform-dependent in precision,
/// which would break bit-for-bit reproducibility.
fn square(x: f64) -> f64 {
    x * x
}

/// Sample standard deviation with ddof = 1 (NaN for fewer than two values, as NumPy).
fn sample_std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return f64::NAN;
    }
    let count = values.len() as f64;
    let mean = values.iter().sum::<f64>() / count;
    (values.iter().map(|v| square(v - mean)).sum::<f64>() / (count - 1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ishigami::{analytic_indices, ishigami_rows, ishigami_unit, ISHIGAMI_A, ISHIGAMI_B};
    use crate::{morris, saltelli};

    /// Ishigami & Homma (1990) with a = 7, b = 0.1: the Saltelli (2010) / Jansen (1999)
    /// estimates at N = 4096 must contain the analytic S1 = (0.3139, 0.4424, 0) and
    /// ST = (0.5576, 0.4424, 0.2437) within their 95% bootstrap half-widths. No widening is
    /// needed: the bootstrap treats the scrambled Sobol' points as i.i.d., which overstates the
    /// QMC error, so the intervals are if anything conservative.
    #[test]
    fn ishigami_sobol_indices_contain_analytic_values() {
        let d = 3;
        let rows = saltelli(4096, d, 2024).unwrap();
        let y = ishigami_rows(&rows);
        let indices = sobol_indices(&y, d, DEFAULT_CONF_LEVEL, DEFAULT_NUM_RESAMPLES, 7).unwrap();
        let exact = analytic_indices(ISHIGAMI_A, ISHIGAMI_B);
        for (i, (index, (s1, st))) in indices.iter().zip(exact).enumerate() {
            assert!(index.s1_conf > 0.0 && index.st_conf > 0.0);
            assert!(
                index.s1_conf < 0.05 && index.st_conf < 0.05,
                "x{} too wide: {index:?}",
                i + 1
            );
            assert!(
                (index.s1 - s1).abs() <= index.s1_conf,
                "x{} S1 {index:?} vs {s1}",
                i + 1
            );
            assert!(
                (index.st - st).abs() <= index.st_conf,
                "x{} ST {index:?} vs {st}",
                i + 1
            );
        }
    }

    /// Point estimates equal SALib 1.6 `sobol.analyze(problem, Y, calc_second_order=False)` on
    /// the same outputs (Y = Ishigami on `saltelli(64, 3, 11)`, fed to SALib from a CSV dump);
    /// only the bootstrap differs, because it draws from NumPy's generator.
    #[test]
    fn sobol_point_estimates_match_salib() {
        let rows = saltelli(64, 3, 11).unwrap();
        let y = ishigami_rows(&rows);
        let indices = sobol_indices(&y, 3, 0.95, 100, 1).unwrap();
        for (index, (s1, st)) in indices.iter().zip(SALIB_SOBOL_N64_SEED11) {
            assert!((index.s1 - s1).abs() < 1e-12, "{index:?} vs S1 {s1}");
            assert!((index.st - st).abs() < 1e-12, "{index:?} vs ST {st}");
        }
    }
    const SALIB_SOBOL_N64_SEED11: [(f64, f64); 3] = [
        (0.221_133_501_635_276_34, 0.483_103_555_622_005_8),
        (0.431_888_121_778_293_8, 0.420_288_552_672_366_5),
        (0.002_071_498_948_331_945_3, 0.281_592_790_725_084_5),
    ];

    /// S1, ST and S2 equal SALib 1.6.0 `sobol.analyze(problem, Y, calc_second_order=True)` on
    /// the same outputs: Y = Ishigami on our second-order design, printed by
    /// `cargo run -q -p design --example saltelli_outputs -- N D SEED` and fed to
    /// `scripts/salib-reference.py D`, which printed these constants. Two cases: d = 3, and
    /// d = 5 with two inert parameters (exact zeros, and S2 of an inert pair).
    #[test]
    fn second_order_point_estimates_match_salib() {
        for (n, d, seed, first, pairs) in [
            (
                64,
                3,
                11,
                &SALIB_SECOND_ORDER_N64_D3_SEED11[..],
                &SALIB_S2_N64_D3_SEED11[..],
            ),
            (
                32,
                5,
                4,
                &SALIB_SECOND_ORDER_N32_D5_SEED4[..],
                &SALIB_S2_N32_D5_SEED4[..],
            ),
        ] {
            let rows = crate::saltelli_of(n, d, seed, SaltelliOrder::Second).unwrap();
            let y: Vec<f64> = rows
                .iter()
                .map(|u| ishigami_unit(&[u[0], u[d / 2], u[d - 1]], ISHIGAMI_A, ISHIGAMI_B))
                .collect();
            let indices = sobol_indices_second_order(&y, d, 0.95, 100, 1).unwrap();
            assert_eq!(indices.first.len(), first.len());
            for (index, (s1, st)) in indices.first.iter().zip(first) {
                assert!((index.s1 - s1).abs() < 1e-12, "d={d} {index:?} vs S1 {s1}");
                assert!((index.st - st).abs() < 1e-12, "d={d} {index:?} vs ST {st}");
            }
            assert_eq!(indices.pairs.len(), pairs.len());
            for (pair, &(i, j, s2)) in indices.pairs.iter().zip(pairs) {
                assert_eq!((pair.i, pair.j), (i, j));
                assert!((pair.s2 - s2).abs() < 1e-12, "d={d} {pair:?} vs S2 {s2}");
                assert!(pair.s2_conf >= 0.0, "{pair:?}");
            }
            // The first-order estimates of a second-order design are those of the first-order
            // design's A, AB and B rows, standardised over every output.
            assert!(indices.first.iter().all(|i| i.s1_conf.is_finite()));
        }
    }
    // SALib 1.6.0, NumPy 2.4.6: 512 outputs, d = 3.
    const SALIB_SECOND_ORDER_N64_D3_SEED11: [(f64, f64); 3] = [
        (0.2211107564827812, 0.4831035556220059),
        (0.4318880189313902, 0.4202885526723665),
        (0.002071638990612142, 0.2815927907250845),
    ];
    const SALIB_S2_N64_D3_SEED11: [(usize, usize, f64); 3] = [
        (0, 1, 0.0760372853253814),
        (0, 2, 0.3439387858519434),
        (1, 2, -0.07968119432657457),
    ];
    // SALib 1.6.0, NumPy 2.4.6: 384 outputs, d = 5 (x2 and x4 inert).
    const SALIB_SECOND_ORDER_N32_D5_SEED4: [(f64, f64); 5] = [
        (0.23269898358876046, 0.9418634332093095),
        (0.0, 0.0),
        (0.5654856581898803, 0.5644400469811282),
        (0.0, 0.0),
        (-0.0841678620718356, 0.32419353645687066),
    ];
    const SALIB_S2_N32_D5_SEED4: [(usize, usize, f64); 10] = [
        (0, 1, 0.31640004922311665),
        (0, 2, 0.05061271373108911),
        (0, 3, 0.31640004922311665),
        (0, 4, 0.6360553682407313),
        (1, 2, 0.0),
        (1, 3, 0.0),
        (1, 4, -2.7755575615628914e-17),
        (2, 3, -0.0671187730627858),
        (2, 4, 0.26369611307452323),
        (3, 4, -2.7755575615628914e-17),
    ];

    /// Ishigami & Homma (1990), a = 7, b = 0.1: the only interaction is x1-x3, with
    /// S13 = V13 / V = (8 b^2 pi^8 / 225) / V = 0.2437 (`ishigami::analytic_indices`:
    /// ST_3 - S1_3), and S12 = S23 = 0. Saltelli's (2002) S2 estimator at N = 4096 must hold
    /// them within its 95 % bootstrap half-widths (Saltelli 2002 notes it converges slowly:
    /// the half-widths are checked to stay below 0.1).
    #[test]
    fn ishigami_second_order_indices_contain_the_analytic_interaction() {
        let d = 3;
        let rows = crate::saltelli_of(4096, d, 2024, SaltelliOrder::Second).unwrap();
        let y = ishigami_rows(&rows);
        let indices = sobol_indices_second_order(&y, d, 0.95, 100, 7).unwrap();
        let exact = analytic_indices(ISHIGAMI_A, ISHIGAMI_B);
        let s13 = exact[2].1 - exact[2].0;
        for (pair, want) in indices.pairs.iter().zip([0.0, s13, 0.0]) {
            assert!(pair.s2_conf > 0.0 && pair.s2_conf < 0.1, "{pair:?}");
            assert!((pair.s2 - want).abs() <= pair.s2_conf, "{pair:?} vs {want}");
        }
        for (index, (s1, st)) in indices.first.iter().zip(exact) {
            assert!((index.s1 - s1).abs() <= index.s1_conf, "{index:?} vs {s1}");
            assert!((index.st - st).abs() <= index.st_conf, "{index:?} vs {st}");
        }
    }

    /// A second-order design with the wrong number of rows is refused, naming the layout.
    #[test]
    fn second_order_shapes_are_checked() {
        let y = vec![1.0; 2 * (2 * 3 + 2)];
        assert!(sobol_indices_second_order(&y, 3, 0.95, 10, 1).is_ok());
        let e = sobol_indices_second_order(&y[..10], 3, 0.95, 10, 1).unwrap_err();
        assert!(e.to_string().contains("2d + 2"), "{e}");
        let constant = sobol_indices_second_order(&y, 3, 0.95, 10, 1).unwrap();
        assert!(constant
            .pairs
            .iter()
            .all(|p| p.s2 == 0.0 && p.s2_conf == 0.0));
        assert_eq!(
            parameter_pairs(4).collect::<Vec<_>>(),
            [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
        );
    }

    /// y = sum c_i x_i: first-order and total indices are both c_i^2 Var(x) / Var(y) =
    /// c_i^2 / sum c^2 (additive model, Sobol' 1993), and the estimators are exact up to
    /// sampling error, which is tiny for a linear function on a scrambled net.
    #[test]
    fn linear_model_sobol_indices() {
        let c = [1.0, 2.0, -3.0, 0.0];
        let rows = saltelli(1024, 4, 5).unwrap();
        let y: Vec<f64> = rows
            .iter()
            .map(|u| u.iter().zip(&c).map(|(x, c)| c * x).sum())
            .collect();
        let indices = sobol_indices(&y, 4, 0.95, 50, 3).unwrap();
        let total: f64 = c.iter().map(|c| c * c).sum();
        for (index, ci) in indices.iter().zip(c) {
            let exact = ci * ci / total;
            assert!((index.s1 - exact).abs() < 0.01, "{index:?} vs {exact}");
            assert!((index.st - exact).abs() < 0.01, "{index:?} vs {exact}");
        }
        assert_eq!(indices[3].st, 0.0);
    }

    #[test]
    fn sobol_indices_report_non_finite_rows() {
        let rows = saltelli(8, 2, 1).unwrap();
        let mut y = ishigami_rows(
            &rows
                .iter()
                .map(|r| vec![r[0], r[1], 0.5])
                .collect::<Vec<_>>(),
        );
        y[3] = f64::NAN;
        y[17] = f64::INFINITY;
        let error = sobol_indices(&y, 2, 0.95, 100, 1).unwrap_err();
        assert_eq!(
            error,
            DesignError::NonFiniteOutputs {
                count: 2,
                total: 32,
                first_rows: vec![3, 17]
            }
        );
        assert!(error.to_string().contains("2 of 32"), "{error}");
    }

    #[test]
    fn sobol_indices_reject_bad_settings() {
        let y = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0];
        assert!(
            sobol_indices(&y, 3, 0.95, 100, 1).is_ok(),
            "N = 2 base samples of 5 rows"
        );
        assert!(matches!(
            sobol_indices(&y[..9], 3, 0.95, 100, 1),
            Err(DesignError::ShapeMismatch { .. })
        ));
        assert!(matches!(
            sobol_indices(&y[..5], 3, 0.95, 100, 1),
            Err(DesignError::ShapeMismatch { .. })
        ));
        assert_eq!(
            sobol_indices(&y, 0, 0.95, 100, 1),
            Err(DesignError::ZeroDimensions)
        );
        for conf_level in [0.0, 1.0, -0.5, f64::NAN] {
            assert!(matches!(
                sobol_indices(&y, 3, conf_level, 100, 1),
                Err(DesignError::InvalidConfidenceLevel { .. })
            ));
        }
        assert_eq!(
            sobol_indices(&y, 3, 0.95, 1, 1),
            Err(DesignError::TooFewResamples { num_resamples: 1 })
        );
    }

    /// A constant output has no variance to apportion: SALib returns 0 for every index.
    #[test]
    fn constant_output_gives_zero_indices() {
        let y = vec![4.2; 8 * 5];
        for index in sobol_indices(&y, 3, 0.95, 10, 1).unwrap() {
            assert_eq!(
                index,
                SobolIndex {
                    s1: 0.0,
                    s1_conf: 0.0,
                    st: 0.0,
                    st_conf: 0.0
                }
            );
        }
    }

    /// The confidence width grows with the confidence level (z = 1.645 vs 2.576) for the same
    /// resamples, and the bootstrap is reproducible for a fixed seed.
    #[test]
    fn sobol_bootstrap_is_seeded_and_scales_with_level() {
        let rows = saltelli(256, 3, 9).unwrap();
        let y = ishigami_rows(&rows);
        let narrow = sobol_indices(&y, 3, 0.90, 100, 4).unwrap();
        let wide = sobol_indices(&y, 3, 0.99, 100, 4).unwrap();
        let ratio = wide[0].s1_conf / narrow[0].s1_conf;
        assert!((ratio - 2.575_829_303_548_900_4 / 1.644_853_626_951_472_2).abs() < 1e-12);
        assert_eq!(narrow, sobol_indices(&y, 3, 0.90, 100, 4).unwrap());
        assert_ne!(
            narrow[0].s1_conf,
            sobol_indices(&y, 3, 0.90, 100, 5).unwrap()[0].s1_conf
        );
    }

    /// Exact test (Morris 1991): for y = sum c_i x_i every elementary effect equals c_i, so
    /// mu = mu_star (for c_i > 0) = c_i, mu_star = |c_i|, sigma = 0, mu_star_conf = 0.
    #[test]
    fn linear_model_morris_indices_are_exact() {
        let c = [2.0, -0.5, 0.0, 7.0];
        let (r, levels) = (20, 6);
        let x = morris(r, 4, levels, 13).unwrap();
        let y: Vec<f64> = x
            .iter()
            .map(|u| u.iter().zip(&c).map(|(x, c)| c * x).sum())
            .collect();
        let indices = morris_indices(&x, &y, 4, r, levels, 0.95, 100, 2).unwrap();
        for (index, ci) in indices.iter().zip(c) {
            assert!((index.mu - ci).abs() < 1e-12, "{index:?} vs {ci}");
            assert!((index.mu_star - ci.abs()).abs() < 1e-12, "{index:?}");
            assert!(
                index.sigma < 1e-12 && index.mu_star_conf < 1e-12,
                "{index:?}"
            );
        }
    }

    /// The sign convention: a decreasing step gives EE = (y_k - y_{k+1}) / delta, so a monotone
    /// decreasing response has negative effects whatever the direction of the step.
    #[test]
    fn elementary_effect_signs_follow_the_step_direction() {
        let x = vec![
            vec![1.0, 0.0],
            vec![1.0 / 3.0, 0.0],
            vec![1.0 / 3.0, 2.0 / 3.0],
        ];
        let y = vec![-1.0, -1.0 / 3.0, -1.0 / 3.0 - 2.0 * 2.0 / 3.0];
        let effects = elementary_effects(&x, &y, 2, 1, 4).unwrap();
        assert!((effects[0][0] - -1.0).abs() < 1e-15, "{effects:?}");
        assert!((effects[1][0] - -2.0).abs() < 1e-15, "{effects:?}");
        let single = morris_indices(&x, &y, 2, 1, 4, 0.95, 10, 1).unwrap();
        assert!(
            single[0].sigma.is_nan(),
            "ddof = 1 with one trajectory is undefined"
        );
    }

    /// Exact expectation of mu_star for the Ishigami function under the Morris design: the
    /// low level of factor i is uniform on the lower p/2 grid levels and every other factor is
    /// independently uniform on all p levels (each coordinate of a Morris trajectory is), so
    /// E|EE_i| is a finite average over the grid.
    fn exact_ishigami_mu_star(factor: usize, levels: usize) -> f64 {
        let delta = morris_delta(levels).unwrap();
        let grid = |k: usize| k as f64 / (levels - 1) as f64;
        let half = levels / 2;
        let (mut total, mut count) = (0.0, 0.0);
        for low in 0..half {
            for first_other in 0..levels {
                for second_other in 0..levels {
                    let mut u = [0.0; 3];
                    let others: Vec<usize> = (0..3).filter(|&j| j != factor).collect();
                    u[others[0]] = grid(first_other);
                    u[others[1]] = grid(second_other);
                    u[factor] = grid(low);
                    let y_low = ishigami_unit(&u, ISHIGAMI_A, ISHIGAMI_B);
                    u[factor] = grid(low + half);
                    let y_high = ishigami_unit(&u, ISHIGAMI_A, ISHIGAMI_B);
                    total += ((y_high - y_low) / delta).abs();
                    count += 1.0;
                }
            }
        }
        total / count
    }

    /// Morris on Ishigami (a = 7, b = 0.1). The ranking depends on the number of levels:
    /// the exact expectations are mu_star = (7.70, 7.88, 6.25) for p = 4 (x2 > x1 > x3, x1 and
    /// x2 almost tied) and (7.96, 3.23, 5.72) for p = 8 (x1 > x3 > x2): with 8 levels the step
    /// of 4/7 of the range makes sin^2(x2) differences small. So the asserted order is
    /// x1 > x3 > x2 at p = 8, and at both p the estimates must lie within 99.9% bootstrap
    /// half-widths of the exact values (99.9% rather than 95% because six intervals are
    /// checked at once; EEs of different trajectories are i.i.d., so the bootstrap is valid).
    #[test]
    fn ishigami_morris_ranking_and_exact_means() {
        assert!(exact_ishigami_mu_star(1, 4) > exact_ishigami_mu_star(0, 4));
        assert!(exact_ishigami_mu_star(0, 4) > exact_ishigami_mu_star(2, 4));
        for levels in [4, 8] {
            let r = 500;
            let x = morris(r, 3, levels, 99).unwrap();
            let y = ishigami_rows(&x);
            let indices = morris_indices(&x, &y, 3, r, levels, 0.999, 200, 5).unwrap();
            for (factor, index) in indices.iter().enumerate() {
                let exact = exact_ishigami_mu_star(factor, levels);
                // + 1e-12: with p = 4 every |EE| of x2 is exactly 7.875, the bootstrap width is
                // ~1e-16, and the two averages may differ in the last bits.
                assert!(
                    (index.mu_star - exact).abs() <= index.mu_star_conf + 1e-12,
                    "p={levels} x{}: {index:?} vs exact {exact}",
                    factor + 1
                );
            }
            if levels == 8 {
                assert!(indices[0].mu_star > indices[2].mu_star, "{indices:?}");
                assert!(indices[2].mu_star > indices[1].mu_star, "{indices:?}");
            }
        }
    }

    /// mu, mu_star and sigma equal SALib 1.6 `morris.analyze(problem, X, Y, num_levels=4)` on
    /// the same X and Y (Ishigami on `morris(10, 3, 4, 21)` scaled to [-pi, pi]^3; the
    /// design of version 2, fed to SALib from a CSV dump).
    #[test]
    fn morris_measures_match_salib() {
        let x = morris(10, 3, 4, 21).unwrap();
        let y = ishigami_rows(&x);
        let indices = morris_indices(&x, &y, 3, 10, 4, 0.95, 100, 1).unwrap();
        for (index, (mu, mu_star, sigma)) in indices.iter().zip(SALIB_MORRIS_R10_SEED21) {
            assert!((index.mu - mu).abs() < 1e-12, "{index:?} vs mu {mu}");
            assert!(
                (index.mu_star - mu_star).abs() < 1e-12,
                "{index:?} vs mu* {mu_star}"
            );
            assert!(
                (index.sigma - sigma).abs() < 1e-12,
                "{index:?} vs sigma {sigma}"
            );
        }
    }
    const SALIB_MORRIS_R10_SEED21: [(f64, f64, f64); 3] = [
        (
            8.953_813_332_259_731,
            8.953_813_332_259_731,
            6.453_728_864_547_992,
        ),
        (-3.150_000_000_000_002_6, 7.875, 7.607_972_791_749_455),
        (
            -6.248_796_103_333_118_5,
            6.248_796_103_333_118_5,
            6.586_809_440_172_512,
        ),
    ];

    #[test]
    fn morris_indices_reject_malformed_designs() {
        let (r, d, levels) = (3, 2, 4);
        let x = morris(r, d, levels, 1).unwrap();
        let y: Vec<f64> = x.iter().map(|u| u[0] + u[1]).collect();
        assert!(matches!(
            morris_indices(&x, &y[1..], d, r, levels, 0.95, 10, 1),
            Err(DesignError::ShapeMismatch { .. })
        ));
        assert!(matches!(
            morris_indices(&x, &y, d, r, 5, 0.95, 10, 1),
            Err(DesignError::InvalidLevels { levels: 5 })
        ));
        let mut frozen = x.clone();
        frozen[1] = frozen[0].clone();
        assert!(matches!(
            morris_indices(&frozen, &y, d, r, levels, 0.95, 10, 1),
            Err(DesignError::NotAMorrisTrajectory {
                trajectory: 0,
                step: 0,
                ..
            })
        ));
        let mut both = x.clone();
        both[1] = vec![both[0][0] + 0.5, both[0][1] + 0.5];
        assert!(matches!(
            morris_indices(&both, &y, d, r, levels, 0.95, 10, 1),
            Err(DesignError::NotAMorrisTrajectory { .. })
        ));
        let mut nan_x = x.clone();
        nan_x[2][1] = f64::NAN;
        assert!(matches!(
            morris_indices(&nan_x, &y, d, r, levels, 0.95, 10, 1),
            Err(DesignError::NonFiniteInput {
                row: 2,
                column: 1,
                ..
            })
        ));
        let mut nan_y = y.clone();
        nan_y[4] = f64::NAN;
        assert!(matches!(
            morris_indices(&x, &nan_y, d, r, levels, 0.95, 10, 1),
            Err(DesignError::NonFiniteOutputs { count: 1, .. })
        ));
        assert!(morris_indices(&x, &y, d, r, levels, 1.5, 10, 1).is_err());
        assert!(morris_indices(&x, &y, d, r, levels, 0.95, 0, 1).is_err());
    }
}
