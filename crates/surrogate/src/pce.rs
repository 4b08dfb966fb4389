//! Sparse polynomial chaos expansions (PCE) and the Sobol' indices they give in closed form.
//!
//! A model output Y = f(X) of independent inputs is written in the germ variables xi_i (X_i
//! mapped to a standard variable of its family: the uniform on [-1, 1], the standard normal,
//! the level of a categorical input) as Y ~ sum_alpha c_alpha Psi_alpha(xi), with Psi_alpha
//! the products of the families' orthonormal polynomials ([`crate::polynomials`]). Because the
//! basis is orthonormal, the mean is c_0, the variance sum_{alpha != 0} c_alpha^2, and every
//! Sobol' index is a sum of squared coefficients (Sudret 2008, "Global sensitivity analysis
//! using polynomial chaos expansions", Reliab. Eng. Syst. Saf. 93, eqs. 34-38):
//!
//! * S1_i: the terms that depend on x_i alone;
//! * ST_i: every term that depends on x_i;
//! * S2_ij: the terms that depend on x_i and x_j and nothing else.
//!
//! The indices are those of the expansion, so they are as good as its fit: every expansion
//! carries its leave-one-out error on the runs ([`ChaosExpansion::loo_error`]), and the
//! caller warns where it is large.
//!
//! The fit ([`ChaosSettings::fit`]) is UQLab's and OpenTURNS' degree-adaptive sparse PCE
//! (Blatman & Sudret 2011): for each degree p = 1, 2, ... a candidate set (total degree, or
//! the largest hyperbolic q-norm that keeps it within the candidate limit,
//! [`crate::multi_index`]), a hybrid least-angle regression path over it ([`crate::lars`]),
//! and the degree and terms with the smallest corrected leave-one-out error; the degrees stop
//! after [`ChaosSettings::degree_patience`] degrees without improvement. The chosen terms are
//! refitted by least squares ([`crate::regression`]).
//!
//! Why hand-written: no maintained Rust crate fits sparse PCE (measured: `salib` 0.3 has no
//! surrogates; `scirs2-integrate`'s `pce` module sits inside a large monorepo of a hundred
//! crates and fits dense expansions by plain least squares, without LAR or a leave-one-out
//! error), and the pieces are small on nalgebra.

use crate::lars::{lars_path, PathLimits};
use crate::multi_index::{hyperbolic_set, support, MultiIndex};
use crate::polynomials::Family;
use crate::regression::{least_squares, WeightedLeastSquares};
use crate::validation::PredictionError;
use nalgebra::DMatrix;
use thiserror::Error;

/// Why an expansion could not be fitted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ChaosError {
    /// Fewer runs than the smallest expansion needs.
    #[error("a polynomial chaos expansion of {inputs} inputs needs at least {needed} runs with a value, got {runs}")]
    TooFewRuns {
        /// Inputs.
        inputs: usize,
        /// Runs needed.
        needed: usize,
        /// Runs given.
        runs: usize,
    },
    /// The runs and outputs do not match the inputs.
    #[error("{0}")]
    Shape(String),
    /// A value is NaN or infinite.
    #[error("{what} {row} is not finite")]
    NotFinite {
        /// "input" or "output".
        what: &'static str,
        /// Its run (0-based, among the runs given).
        row: usize,
    },
    /// Even the first degree's least-squares refit was singular.
    #[error(
        "the expansion's least-squares fit is singular on these runs (inputs that do not vary?)"
    )]
    Singular,
}

/// How to fit an expansion: the inputs' families and the limits of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct ChaosSettings {
    /// One family per input, in input order.
    pub families: Vec<Family>,
    /// Highest total degree tried.
    pub max_degree: usize,
    /// The q-norms tried at each degree, largest first: the first whose candidate set fits
    /// within `max_candidates` is used.
    pub q_norms: Vec<f64>,
    /// Most candidate terms of one degree's set (its design matrix is runs x candidates).
    pub max_candidates: usize,
    /// Degrees without a smaller corrected LOO error before the search stops (UQLab's degree
    /// early stop).
    pub degree_patience: usize,
}

/// The default search: degrees 1 to [`DEFAULT_MAX_DEGREE`], q-norms 1, 0.75, 0.5, at most
/// [`DEFAULT_MAX_CANDIDATES`] candidates, two degrees of patience.
pub const DEFAULT_MAX_DEGREE: usize = 20;
/// The default limit of candidates per degree.
pub const DEFAULT_MAX_CANDIDATES: usize = 3_000;
/// Steps of a LAR path without a smaller corrected LOO error before it stops (fewer for small
/// designs: a tenth of the runs, at least 10). The error's minimum is broad, so a longer
/// path only costs time: each step is a product of the runs x candidates matrix.
pub const PATH_PATIENCE: usize = 30;

/// Most elements (runs x candidates) of one design matrix: 160 MB.
pub const MAX_MATRIX_ELEMENTS: usize = 20_000_000;

impl ChaosSettings {
    /// The default search for inputs of these families.
    pub fn new(families: Vec<Family>) -> Self {
        ChaosSettings {
            families,
            max_degree: DEFAULT_MAX_DEGREE,
            q_norms: vec![1.0, 0.75, 0.5],
            max_candidates: DEFAULT_MAX_CANDIDATES,
            degree_patience: 2,
        }
    }

    /// The fewest runs an expansion of `d` inputs is fitted from: 2 (d + 1), twice the terms
    /// of the first-degree model.
    pub fn min_runs(d: usize) -> usize {
        2 * (d + 1)
    }

    fn check(&self, xi: &[Vec<f64>], y: &[f64]) -> Result<(), ChaosError> {
        let d = self.families.len();
        if xi.len() != y.len() {
            return Err(ChaosError::Shape(format!(
                "{} input rows and {} outputs",
                xi.len(),
                y.len()
            )));
        }
        if let Some(row) = xi.iter().position(|x| x.len() != d) {
            return Err(ChaosError::Shape(format!(
                "input row {row} has {} coordinates, expected {d}",
                xi[row].len()
            )));
        }
        if let Some(row) = xi.iter().position(|x| x.iter().any(|v| !v.is_finite())) {
            return Err(ChaosError::NotFinite { what: "input", row });
        }
        if let Some(row) = y.iter().position(|v| !v.is_finite()) {
            return Err(ChaosError::NotFinite {
                what: "output",
                row,
            });
        }
        let needed = Self::min_runs(d);
        if y.len() < needed {
            return Err(ChaosError::TooFewRuns {
                inputs: d,
                needed,
                runs: y.len(),
            });
        }
        Ok(())
    }

    /// Fits the expansion of `y` at the germ points `xi` (runs x inputs), choosing the degree
    /// and the terms by the corrected leave-one-out error (module docs).
    ///
    /// # Errors
    /// [`ChaosError`]: shapes, non-finite values, too few runs, a singular fit.
    pub fn fit(&self, xi: &[Vec<f64>], y: &[f64]) -> Result<ChaosExpansion, ChaosError> {
        self.check(xi, y)?;
        let n = y.len();
        let max_degrees: Vec<usize> = self
            .families
            .iter()
            .map(|f| f.max_degree().unwrap_or(usize::MAX))
            .collect();
        let limit = self
            .max_candidates
            .min(MAX_MATRIX_ELEMENTS / n.max(1))
            .max(self.families.len() + 1);
        let mut best: Option<(f64, usize, f64, Vec<MultiIndex>)> = None;
        let mut since_best = 0;
        let mut previous_len = 0;
        let mut stopped = None;
        for degree in 1..=self.max_degree {
            let chosen = self
                .q_norms
                .iter()
                .find_map(|&q| hyperbolic_set(&max_degrees, degree, q, limit).map(|set| (q, set)));
            let Some((q, set)) = chosen else {
                stopped = Some(format!(
                    "degree {degree} needs more than {limit} candidate terms even at q-norm {}",
                    self.q_norms.last().copied().unwrap_or(1.0)
                ));
                break;
            };
            if set.len() == previous_len {
                // Only discrete inputs, all at their top degree: nothing new to try.
                break;
            }
            previous_len = set.len();
            let candidates = design_matrix(&self.families, &set[1..], xi);
            let path = lars_path(
                &candidates,
                y,
                PathLimits {
                    max_terms: n,
                    patience: PATH_PATIENCE.min(10.max(n / 10)),
                },
            );
            let (steps, error) = path.best();
            let improved = best.as_ref().is_none_or(|b| error < b.0);
            if improved {
                let mut terms = vec![set[0].clone()];
                terms.extend(path.order[..steps].iter().map(|&j| set[j + 1].clone()));
                best = Some((error, degree, q, terms));
                since_best = 0;
            } else {
                since_best += 1;
                if since_best >= self.degree_patience {
                    break;
                }
            }
            if error < 1e-14 {
                break;
            }
        }
        let (_, degree, q_norm, terms) = best.ok_or(ChaosError::Singular)?;
        let mut expansion = fit_terms(&self.families, terms, xi, y)?;
        expansion.degree = degree;
        expansion.q_norm = q_norm;
        expansion.search_note = stopped;
        Ok(expansion)
    }
}

/// The design matrix of `terms` at the points `xi`: one row per point, one column per term.
pub fn design_matrix(families: &[Family], terms: &[MultiIndex], xi: &[Vec<f64>]) -> DMatrix<f64> {
    let d = families.len();
    let top: Vec<usize> = (0..d)
        .map(|i| terms.iter().map(|t| t[i] as usize).max().unwrap_or(0))
        .collect();
    let mut matrix = DMatrix::zeros(xi.len(), terms.len());
    let mut univariate: Vec<Vec<f64>> = top.iter().map(|&p| vec![0.0; p + 1]).collect();
    for (row, point) in xi.iter().enumerate() {
        for ((family, values), &x) in families.iter().zip(&mut univariate).zip(point) {
            family.values(x, values);
        }
        for (column, term) in terms.iter().enumerate() {
            let mut product = 1.0;
            for i in support(term) {
                product *= univariate[i][term[i] as usize];
            }
            matrix[(row, column)] = product;
        }
    }
    matrix
}

/// Fits the coefficients of a given set of `terms` (the constant first) by least squares, with
/// no selection: the expansion of a fixed basis.
///
/// # Errors
/// [`ChaosError::Singular`] when the basis is rank-deficient on these runs or has as many terms
/// as runs; shape errors.
pub fn fit_terms(
    families: &[Family],
    terms: Vec<MultiIndex>,
    xi: &[Vec<f64>],
    y: &[f64],
) -> Result<ChaosExpansion, ChaosError> {
    if terms.iter().any(|t| t.len() != families.len()) {
        return Err(ChaosError::Shape(format!(
            "every term needs {} degrees",
            families.len()
        )));
    }
    let basis = design_matrix(families, &terms, xi);
    let fit = least_squares(&basis, y).ok_or(ChaosError::Singular)?;
    let max_degree = terms
        .iter()
        .map(|t| t.iter().map(|&k| k as usize).sum::<usize>())
        .max()
        .unwrap_or(0);
    Ok(ChaosExpansion {
        families: families.to_vec(),
        coefficients: fit.coefficients.iter().copied().collect(),
        terms,
        loo_predictions: fit.loo_predictions,
        loo_error: fit.loo_error,
        corrected_loo_error: fit.corrected_loo_error,
        runs: y.len(),
        degree: max_degree,
        q_norm: 1.0,
        search_note: None,
    })
}

/// A fitted expansion: its terms and coefficients, and its errors on the runs it was fitted on.
#[derive(Debug, Clone, PartialEq)]
pub struct ChaosExpansion {
    families: Vec<Family>,
    terms: Vec<MultiIndex>,
    coefficients: Vec<f64>,
    loo_predictions: Vec<f64>,
    loo_error: f64,
    corrected_loo_error: f64,
    runs: usize,
    degree: usize,
    q_norm: f64,
    search_note: Option<String>,
}

/// Sobol' indices of an expansion (closed form from its coefficients).
#[derive(Debug, Clone, PartialEq)]
pub struct ChaosIndices {
    /// S1 per input.
    pub first: Vec<f64>,
    /// ST per input.
    pub total: Vec<f64>,
    /// S2 per pair i < j, in the order (0, 1), (0, 2), ..., (1, 2), ...
    pub pairs: Vec<f64>,
}

impl ChaosExpansion {
    /// The terms (multi-indices), the constant first.
    pub fn terms(&self) -> &[MultiIndex] {
        &self.terms
    }

    /// The coefficients, one per term.
    pub fn coefficients(&self) -> &[f64] {
        &self.coefficients
    }

    /// The highest total degree the search chose.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The q-norm of the chosen degree's candidate set.
    pub fn q_norm(&self) -> f64 {
        self.q_norm
    }

    /// Why the degree search stopped before its last degree, when it did for lack of room.
    pub fn search_note(&self) -> Option<&str> {
        self.search_note.as_deref()
    }

    /// Runs it was fitted on.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Relative leave-one-out error: mean((y_i - y_(-i))^2) / Var(y) (1 - Q^2).
    pub fn loo_error(&self) -> f64 {
        self.loo_error
    }

    /// The LOO error with the correction for the number of terms, used to choose the basis.
    pub fn corrected_loo_error(&self) -> f64 {
        self.corrected_loo_error
    }

    /// The prediction at each run of the least-squares fit of the chosen terms without that
    /// run (the basis is the one chosen with every run).
    pub fn loo_predictions(&self) -> &[f64] {
        &self.loo_predictions
    }

    /// The LOO predictions against the runs' values `y`, as a [`PredictionError`].
    pub fn loo_prediction_error(&self, y: &[f64]) -> PredictionError {
        PredictionError::between(&self.loo_predictions, y)
    }

    /// The expansion at a germ point.
    pub fn predict(&self, xi: &[f64]) -> f64 {
        let row = design_matrix(&self.families, &self.terms, &[xi.to_vec()]);
        row.row(0)
            .iter()
            .zip(&self.coefficients)
            .map(|(p, c)| p * c)
            .sum()
    }

    /// The mean of the output under the inputs' distribution: c_0.
    pub fn mean(&self) -> f64 {
        self.coefficients.first().copied().unwrap_or(0.0)
    }

    /// The variance of the output under the inputs' distribution: sum of c_alpha^2, alpha != 0.
    pub fn variance(&self) -> f64 {
        variance_of(&self.terms, &self.coefficients)
    }

    /// S1, ST and S2 of every input and pair (module docs).
    pub fn indices(&self) -> ChaosIndices {
        indices_of(self.families.len(), &self.terms, &self.coefficients)
    }

    /// The spread of the indices over bootstrap resamples of the runs: for each resample (one
    /// weight per run, e.g. Poisson(1) counts), the chosen terms refitted by weighted least
    /// squares and the indices recomputed. The basis is kept (selecting it again in every
    /// resample would cost a search each), so the spread is that of the coefficients given
    /// the basis; the LOO error speaks for the choice of basis. Returns the sample standard
    /// deviations (ddof = 1) and the number of resamples used (a resample whose weighted fit
    /// is singular is skipped).
    pub fn bootstrap(&self, xi: &[Vec<f64>], y: &[f64], resamples: &[Vec<f64>]) -> IndexSpread {
        let d = self.families.len();
        let fits = WeightedLeastSquares::new(&design_matrix(&self.families, &self.terms, xi), y);
        let mut first = vec![Vec::new(); d];
        let mut total = vec![Vec::new(); d];
        let mut pairs = vec![Vec::new(); d * d.saturating_sub(1) / 2];
        for weights in resamples {
            let Some(c) = fits.solve(weights) else {
                continue;
            };
            let c: Vec<f64> = c.iter().copied().collect();
            let indices = indices_of(d, &self.terms, &c);
            for (i, v) in indices.first.into_iter().enumerate() {
                first[i].push(v);
            }
            for (i, v) in indices.total.into_iter().enumerate() {
                total[i].push(v);
            }
            for (p, v) in indices.pairs.into_iter().enumerate() {
                pairs[p].push(v);
            }
        }
        let used = first.first().map_or(0, Vec::len);
        IndexSpread {
            first: first.iter().map(|v| std_dev(v)).collect(),
            total: total.iter().map(|v| std_dev(v)).collect(),
            pairs: pairs.iter().map(|v| std_dev(v)).collect(),
            resamples: used,
        }
    }
}

/// Standard deviations of the indices over bootstrap resamples.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexSpread {
    /// Of S1, per input.
    pub first: Vec<f64>,
    /// Of ST, per input.
    pub total: Vec<f64>,
    /// Of S2, per pair.
    pub pairs: Vec<f64>,
    /// Resamples used.
    pub resamples: usize,
}

fn variance_of(terms: &[MultiIndex], coefficients: &[f64]) -> f64 {
    terms
        .iter()
        .zip(coefficients)
        .filter(|(t, _)| t.iter().any(|&k| k > 0))
        .map(|(_, c)| c * c)
        .sum()
}

/// The closed-form indices of the expansion with these terms and coefficients (module docs).
fn indices_of(d: usize, terms: &[MultiIndex], coefficients: &[f64]) -> ChaosIndices {
    let variance = variance_of(terms, coefficients);
    let pair_index = |i: usize, j: usize| i * (2 * d - i - 1) / 2 + (j - i - 1);
    let mut first = vec![0.0; d];
    let mut total = vec![0.0; d];
    let mut pairs = vec![0.0; d * d.saturating_sub(1) / 2];
    if variance > 0.0 {
        for (term, c) in terms.iter().zip(coefficients) {
            let share = c * c / variance;
            let inputs: Vec<usize> = support(term).collect();
            match inputs[..] {
                [] => {}
                [i] => first[i] += share,
                [i, j] => pairs[pair_index(i, j)] += share,
                _ => {}
            }
            for i in inputs {
                total[i] += share;
            }
        }
    }
    ChaosIndices {
        first,
        total,
        pairs,
    }
}

fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return f64::NAN;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// The runs of the chaospy reference (`scripts/chaospy-reference.py`).
#[cfg(test)]
#[allow(dead_code, reason = "the example's main is not called by the tests")]
#[path = "../examples/chaos_reference_points.rs"]
mod chaos_reference_points;

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of a Latin hypercube in the germ of each family (deterministic, from the design
    /// crate).
    fn germ_points(families: &[Family], n: usize, seed: u64) -> Vec<Vec<f64>> {
        design::lhs(n, families.len(), seed)
            .unwrap()
            .into_iter()
            .map(|u| {
                u.iter()
                    .zip(families)
                    .map(|(&u, f)| match f {
                        Family::Legendre => 2.0 * u - 1.0,
                        Family::Hermite => design::normal_quantile(u),
                        Family::DiscreteUniform { levels } => {
                            ((u * *levels as f64) as usize).min(levels - 1) as f64
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// A model that is a polynomial of the basis is recovered exactly: y = 1 + 2 psi_1(x1) +
    /// 0.5 psi_2(x2) + 0.3 psi_1(x1) psi_1(x3) + 0.2 psi_1(x2) psi_3(x4), with x1 uniform, x2
    /// normal, x3 categorical on 3 levels, x4 uniform. Variance 4 + 0.25 + 0.09 + 0.04 = 4.38, so
    /// S1 = (4, 0.25, 0, 0) / 4.38, S2_13 = 0.09 / 4.38, S2_24 = 0.04 / 4.38, ST_1 = 4.09 / 4.38.
    #[test]
    fn an_exact_polynomial_is_recovered_with_its_indices() {
        let families = vec![
            Family::Legendre,
            Family::Hermite,
            Family::DiscreteUniform { levels: 3 },
            Family::Legendre,
        ];
        let xi = germ_points(&families, 120, 3);
        let truth: Vec<(MultiIndex, f64)> = vec![
            (vec![0, 0, 0, 0], 1.0),
            (vec![1, 0, 0, 0], 2.0),
            (vec![0, 2, 0, 0], 0.5),
            (vec![1, 0, 1, 0], 0.3),
            (vec![0, 1, 0, 3], 0.2),
        ];
        let terms: Vec<MultiIndex> = truth.iter().map(|t| t.0.clone()).collect();
        let basis = design_matrix(&families, &terms, &xi);
        let y: Vec<f64> = (0..xi.len())
            .map(|i| (0..terms.len()).map(|k| basis[(i, k)] * truth[k].1).sum())
            .collect();
        let expansion = ChaosSettings::new(families.clone()).fit(&xi, &y).unwrap();
        assert!(expansion.loo_error() < 1e-20, "{}", expansion.loo_error());
        let v = 4.38;
        let indices = expansion.indices();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(indices.first[0], 4.0 / v) && close(indices.first[1], 0.25 / v));
        assert!(close(indices.first[2], 0.0) && close(indices.first[3], 0.0));
        assert!(close(indices.total[0], 4.09 / v) && close(indices.total[3], 0.04 / v));
        // Pairs in order (0,1), (0,2), (0,3), (1,2), (1,3), (2,3).
        let want = [0.0, 0.09 / v, 0.0, 0.0, 0.04 / v, 0.0];
        for (got, want) in indices.pairs.iter().zip(want) {
            assert!(close(*got, want), "{:?}", indices.pairs);
        }
        assert!(close(expansion.mean(), 1.0) && close(expansion.variance(), v));
        let point = [0.3, -1.2, 2.0, 0.9];
        let direct = design_matrix(&families, &terms, &[point.to_vec()]);
        let want: f64 = (0..terms.len()).map(|k| direct[(0, k)] * truth[k].1).sum();
        assert!(close(expansion.predict(&point), want));
        // A bootstrap of an exact fit has no spread.
        let weights: Vec<Vec<f64>> = (0..20)
            .map(|r| {
                (0..xi.len())
                    .map(|i| ((i * 7 + r * 3) % 3) as f64)
                    .collect()
            })
            .collect();
        let spread = expansion.bootstrap(&xi, &y, &weights);
        assert_eq!(spread.resamples, 20);
        assert!(
            spread.first.iter().chain(&spread.pairs).all(|s| *s < 1e-9),
            "{spread:?}"
        );
    }

    /// Ishigami & Homma (1990), a = 7, b = 0.1, from 500 Latin-hypercube runs: every S1 and
    /// ST within 0.01 of the analytic values and S13 within 0.02 (the goal of
    /// docs/performance.md; Saltelli's estimators need tens of thousands of runs for that), the
    /// other pairs near 0, and a small LOO error.
    #[test]
    fn ishigami_indices_from_500_runs() {
        use design::ishigami::{analytic_indices, ishigami, ISHIGAMI_A, ISHIGAMI_B};
        use std::f64::consts::PI;
        let families = vec![Family::Legendre; 3];
        let xi = germ_points(&families, 500, 2024);
        let y: Vec<f64> = xi
            .iter()
            .map(|x| ishigami(PI * x[0], PI * x[1], PI * x[2], ISHIGAMI_A, ISHIGAMI_B))
            .collect();
        let start = std::time::Instant::now();
        let expansion = ChaosSettings::new(families).fit(&xi, &y).unwrap();
        let indices = expansion.indices();
        eprintln!(
            "Ishigami PCE: degree {}, {} terms, LOO {:.2e}, {:?}, {:.2?}",
            expansion.degree(),
            expansion.terms().len(),
            expansion.loo_error(),
            indices,
            start.elapsed()
        );
        let exact = analytic_indices(ISHIGAMI_A, ISHIGAMI_B);
        for (i, (s1, st)) in exact.iter().enumerate() {
            assert!(
                (indices.first[i] - s1).abs() < 0.01,
                "S1_{}: {indices:?}",
                i + 1
            );
            assert!(
                (indices.total[i] - st).abs() < 0.01,
                "ST_{}: {indices:?}",
                i + 1
            );
        }
        let s13 = exact[2].1 - exact[2].0;
        assert!((indices.pairs[1] - s13).abs() < 0.02, "S13: {indices:?}");
        assert!(indices.pairs[0].abs() < 0.01 && indices.pairs[2].abs() < 0.01);
        assert!(expansion.loo_error() < 1e-3, "{}", expansion.loo_error());
    }

    /// Against chaospy 4.3.21 and scikit-learn 1.9.1 on the same 80 runs
    /// (`cargo run -q -p surrogate --example chaos_reference_points | python3
    /// scripts/chaospy-reference.py` printed the constants): the orthonormal polynomials'
    /// values, the Sobol' indices of the least-squares fit of the total-degree-4 basis (chaospy
    /// computes them from its own polynomial), and the order in which LAR brings the first ten
    /// terms in.
    #[test]
    fn fixed_basis_indices_and_lar_order_equal_chaospy_and_scikit_learn() {
        let runs = super::chaos_reference_points::reference_points();
        let xi: Vec<Vec<f64>> = runs.iter().map(|r| vec![r.0, r.1, r.2]).collect();
        let y: Vec<f64> = runs.iter().map(|r| r.3).collect();
        let families = vec![Family::Legendre, Family::Hermite, Family::Legendre];
        let terms: Vec<MultiIndex> = CHAOSPY_VALUES_AT_RUN_0
            .iter()
            .map(|(a, _)| a.to_vec())
            .collect();
        let values = design_matrix(&families, &terms, &xi[..1]);
        for (k, (alpha, want)) in CHAOSPY_VALUES_AT_RUN_0.iter().enumerate() {
            assert!(
                (values[(0, k)] - want).abs() < 1e-12,
                "{alpha:?}: {} vs {want}",
                values[(0, k)]
            );
        }
        let total_degree = hyperbolic_set(&[usize::MAX; 3], 4, 1.0, usize::MAX).unwrap();
        let mut sorted = terms.clone();
        sorted.sort();
        let mut ours = total_degree.clone();
        ours.sort();
        assert_eq!(sorted, ours, "the same total-degree-4 basis");
        let indices = fit_terms(&families, total_degree.clone(), &xi, &y)
            .unwrap()
            .indices();
        let [s1, st, s2] = CHAOSPY_INDICES;
        for i in 0..3 {
            assert!((indices.first[i] - s1[i]).abs() < 1e-10, "S1 {indices:?}");
            assert!((indices.total[i] - st[i]).abs() < 1e-10, "ST {indices:?}");
            assert!((indices.pairs[i] - s2[i]).abs() < 1e-10, "S2 {indices:?}");
        }
        let candidates = design_matrix(&families, &total_degree[1..], &xi);
        let path = lars_path(
            &candidates,
            &y,
            PathLimits {
                max_terms: 10,
                patience: 10,
            },
        );
        let order: Vec<MultiIndex> = path
            .order
            .iter()
            .map(|&j| total_degree[j + 1].clone())
            .collect();
        let want: Vec<MultiIndex> = LARS_ORDER.iter().map(|a| a.to_vec()).collect();
        assert_eq!(order, want);
    }
    // chaospy 4.3.21, numpoly 1.3.9, scikit-learn 1.9.1, NumPy 2.4.6: 80 runs.
    const CHAOSPY_VALUES_AT_RUN_0: [([u16; 3], f64); 35] = [
        ([0, 0, 0], 1.0),
        ([0, 0, 1], 1.3255047976597931),
        ([0, 1, 0], -0.6351989078857964),
        ([1, 0, 0], -1.4676910378227317),
        ([0, 1, 1], -0.8419591998708841),
        ([0, 0, 2], 0.8463103271412065),
        ([0, 2, 0], -0.4218049969904886),
        ([1, 0, 1], -1.945431512116312),
        ([1, 1, 0], 0.9322757443387703),
        ([2, 0, 0], 1.2903420134342447),
        ([0, 3, 0], 0.6733272365160827),
        ([1, 2, 0], 0.6190794137917845),
        ([1, 0, 2], -1.2421220823619732),
        ([0, 1, 2], -0.5375753955325654),
        ([0, 2, 1], -0.5591045471877673),
        ([0, 0, 3], -0.07261573832197366),
        ([2, 1, 0], -0.8196238377325918),
        ([3, 0, 0], -0.6615894082866678),
        ([2, 0, 1], 1.710354529429089),
        ([1, 1, 1], 1.2357359718628946),
        ([0, 0, 4], -0.9618544423857749),
        ([0, 3, 1], 0.8924984823970781),
        ([0, 1, 3], 0.046125437677438264),
        ([0, 2, 2], -0.356977924992816),
        ([0, 4, 0], 0.15144548019459336),
        ([1, 2, 1], 0.8205927331134226),
        ([1, 0, 3], 0.106577468340042),
        ([1, 1, 2], 0.7889945901771562),
        ([2, 0, 2], 1.0920297715135794),
        ([1, 3, 0], -0.9882363505566016),
        ([2, 1, 1], -1.0864153291908822),
        ([2, 2, 0], -0.5442727090933325),
        ([3, 0, 1], -0.8769399347648807),
        ([3, 1, 0], 0.42024086961250084),
        ([4, 0, 0], -0.18595122184850865),
    ];
    // S1, ST per input; S2 per pair (0, 1), (0, 2), (1, 2).
    const CHAOSPY_INDICES: [[f64; 3]; 3] = [
        [0.4858410203984526, 0.006889001864488723, 0.2956376261970312],
        [0.6937748270282189, 0.106826949289169, 0.41566438359307106],
        [
            0.09160559414398764,
            0.1116944041153472,
            0.0036985449102611167,
        ],
    ];
    const LARS_ORDER: [[u16; 3]; 10] = [
        [1, 0, 0],
        [0, 0, 2],
        [3, 0, 0],
        [1, 0, 1],
        [1, 1, 0],
        [0, 2, 0],
        [3, 1, 0],
        [0, 3, 0],
        [0, 4, 0],
        [1, 2, 0],
    ];

    /// Bad inputs are errors, not panics.
    #[test]
    fn bad_inputs_are_errors() {
        let settings = ChaosSettings::new(vec![Family::Legendre; 2]);
        let xi = vec![vec![0.0, 0.1]; 10];
        assert!(matches!(
            settings.fit(&xi[..5], &[1.0; 5]),
            Err(ChaosError::TooFewRuns { needed: 6, .. })
        ));
        assert!(matches!(
            settings.fit(&xi, &[1.0; 9]),
            Err(ChaosError::Shape(_))
        ));
        let mut y = vec![1.0; 10];
        y[4] = f64::NAN;
        assert_eq!(
            settings.fit(&xi, &y),
            Err(ChaosError::NotFinite {
                what: "output",
                row: 4
            })
        );
        // Inputs that do not vary leave only the constant term: no variance, no indices.
        let flat = settings.fit(&xi, &[2.5; 10]).unwrap();
        assert_eq!(flat.terms().len(), 1);
        assert!((flat.mean() - 2.5).abs() < 1e-12 && flat.variance() == 0.0);
        assert_eq!(flat.indices().total, [0.0, 0.0]);
    }
}
