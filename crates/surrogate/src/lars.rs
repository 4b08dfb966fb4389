//! Least-angle regression (LAR; Efron, Hastie, Johnstone & Tibshirani 2004, "Least angle
//! regression", Ann. Statist. 32, sec. 2) used as Blatman & Sudret's (2011) hybrid LAR: the
//! LAR path only ranks the candidate terms; each of its active sets is refitted by ordinary
//! least squares (always with the constant term), and the set with the smallest corrected
//! leave-one-out error is kept. This is how UQLab (`'LARS'`) and OpenTURNS
//! (`LeastSquaresMetaModelSelectionFactory(LARS(), CorrectedLeaveOneOut())`) build sparse
//! polynomial chaos expansions.
//!
//! Implementation: the candidates are centred (the constant is always in the model) and scaled
//! to unit norm, as LAR needs; the active columns are orthonormalised one by one as they enter
//! (classical Gram-Schmidt, applied twice, which keeps Q orthonormal to rounding; Giraud,
//! Langou & Rozloznik 2005), so each step costs O(N (k + M)) for k active terms out of M
//! candidates: the equiangular direction from the triangular factor R (G^-1 s = R^-1 R^-T s),
//! the least-squares residual, leverages and tr((Psi^T Psi)^-1) of the hybrid refit updated
//! in place instead of refitted. No crate does this (`linfa-linear` has no LAR; `smartcore`'s
//! LASSO is coordinate descent without a path), hence hand-written, on nalgebra.

use crate::regression::{correction_factor, sample_variance};
use nalgebra::{DMatrix, DVector};

/// The result of one LAR path over a candidate set.
#[derive(Debug, Clone)]
pub struct LarsPath {
    /// Candidate columns in the order they entered the path.
    pub order: Vec<usize>,
    /// After step k (the constant and `order[..k]`, k = 0, 1, ...), the relative LOO error
    /// of the least-squares refit.
    pub loo_errors: Vec<f64>,
    /// The same, corrected (`regression::correction_factor`).
    pub corrected_loo_errors: Vec<f64>,
}

impl LarsPath {
    /// The step with the smallest corrected LOO error: (number of candidate terms, error).
    pub fn best(&self) -> (usize, f64) {
        self.corrected_loo_errors
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (k, &e)| {
                    if e < best.1 {
                        (k, e)
                    } else {
                        best
                    }
                },
            )
    }
}

/// Why the path may stop early: after `patience` steps without a smaller corrected LOO error
/// than the best so far (UQLab's "LARS early stop"), or at `max_terms` active terms.
#[derive(Debug, Clone, Copy)]
pub struct PathLimits {
    /// Most candidate terms in a model (besides the constant).
    pub max_terms: usize,
    /// Steps without improvement before the path stops.
    pub patience: usize,
}

/// Runs the hybrid LAR path of `y` over `candidates` (runs x M; the constant column is
/// implied, not given). A candidate constant over the runs is never selected.
pub fn lars_path(candidates: &DMatrix<f64>, y: &[f64], limits: PathLimits) -> LarsPath {
    let (n, m) = candidates.shape();
    let mean_y = y.iter().sum::<f64>() / n as f64;
    let yc = DVector::from_iterator(n, y.iter().map(|v| v - mean_y));
    let variance = sample_variance(y);

    // Centred, unit-norm candidates X; their means and norms give the refit's R (below).
    let mut x = candidates.clone();
    let mut means = vec![0.0; m];
    let mut norms = vec![0.0; m];
    let mut usable = vec![true; m];
    for j in 0..m {
        let mut column = x.column_mut(j);
        let mean = column.sum() / n as f64;
        column.add_scalar_mut(-mean);
        let norm = column.norm();
        means[j] = mean;
        norms[j] = norm;
        if norm <= 1e-12 * (n as f64).sqrt() {
            usable[j] = false;
            column.fill(0.0);
        } else {
            column.unscale_mut(norm);
        }
    }

    // The refit with the constant alone: residual y - mean, leverage 1/N, tr = 1/N.
    let mut residual = yc.clone();
    let mut leverage = vec![1.0 / n as f64; n];
    let mut order = Vec::new();
    let mut q_columns: Vec<DVector<f64>> = Vec::new();
    // T = R^-1 of the active X columns' QR (upper triangular, by columns).
    let mut t_columns: Vec<Vec<f64>> = Vec::new();
    // tr((Psi^T Psi)^-1) of [1, Psi_A]: with Psi_A = 1 m^T + Q R D (m the candidates' means,
    // D their norms), [1, Psi_A] = [1/sqrt(N), Q] [[sqrt(N), sqrt(N) m^T], [0, R D]], whose
    // inverse factor has |.|_F^2 = 1/N + |m^T D^-1 T|^2 + |D^-1 T|_F^2: kept as the per-row
    // squared norms of T and the running row vector m^T D^-1 T.
    let mut t_row_squares: Vec<f64> = Vec::new();
    let mut mean_row: Vec<f64> = Vec::new();
    let trace = |t_row_squares: &[f64], mean_row: &[f64], order: &[usize]| -> f64 {
        1.0 / n as f64
            + mean_row.iter().map(|v| v * v).sum::<f64>()
            + order
                .iter()
                .zip(t_row_squares)
                .map(|(&j, s)| s / (norms[j] * norms[j]))
                .sum::<f64>()
    };
    let loo = |residual: &DVector<f64>, leverage: &[f64]| -> f64 {
        if variance <= 0.0 {
            return 0.0;
        }
        let mut squares = 0.0;
        for i in 0..n {
            let denominator = 1.0 - leverage[i];
            if denominator <= 1e-12 {
                return f64::INFINITY;
            }
            let e = residual[i] / denominator;
            squares += e * e;
        }
        squares / n as f64 / variance
    };
    let first_loo = loo(&residual, &leverage);
    let mut loo_errors = vec![first_loo];
    let mut corrected_loo_errors = vec![first_loo * correction_factor(n, 1, trace(&[], &[], &[]))];

    let max_terms = limits.max_terms.min(m).min(n.saturating_sub(2));
    let mut correlations = x.tr_mul(&yc);
    let mut active = vec![false; m];
    let mut next = pick_largest(&correlations, &usable, &active);
    let mut best = corrected_loo_errors[0];
    let mut since_best = 0usize;
    while let Some(j) = next {
        if order.len() >= max_terms {
            break;
        }
        // Orthonormalise X_j against the active columns (twice, CGS2).
        let mut q = x.column(j).clone_owned();
        let mut r = vec![0.0; q_columns.len()];
        for _ in 0..2 {
            for (k, qk) in q_columns.iter().enumerate() {
                let projection = qk.dot(&q);
                r[k] += projection;
                q.axpy(-projection, qk, 1.0);
            }
        }
        let rho = q.norm();
        if rho <= 1e-8 {
            // X_j lies in the span of the active columns (to rounding): nothing new to add.
            break;
        }
        q.unscale_mut(rho);
        // The new column of T = R^-1: [-T r / rho; 1 / rho].
        let k = order.len();
        let mut t_new = vec![0.0; k + 1];
        for (row, t_row) in t_new.iter_mut().enumerate().take(k) {
            // (T r)_row = sum_{c >= row} T[row][c] r[c]
            let mut sum = 0.0;
            for (c, t_col) in t_columns.iter().enumerate().skip(row) {
                sum += t_col[row] * r[c];
            }
            *t_row = -sum / rho;
        }
        t_new[k] = 1.0 / rho;
        active[j] = true;
        order.push(j);
        for (row, value) in t_new.iter().enumerate().take(k) {
            t_row_squares[row] += value * value;
        }
        t_row_squares.push(t_new[k] * t_new[k]);
        let scaled = |row: usize, value: f64| means[order[row]] / norms[order[row]] * value;
        mean_row.push((0..=k).map(|row| scaled(row, t_new[row])).sum());
        t_columns.push(t_new);

        // The refit with one more orthonormal direction.
        let projection = q.dot(&yc);
        residual.axpy(-projection, &q, 1.0);
        for (h, v) in leverage.iter_mut().zip(q.iter()) {
            *h += v * v;
        }
        q_columns.push(q);
        let error = loo(&residual, &leverage);
        let corrected =
            error * correction_factor(n, k + 2, trace(&t_row_squares, &mean_row, &order));
        loo_errors.push(error);
        corrected_loo_errors.push(corrected);
        if corrected < best {
            best = corrected;
            since_best = 0;
        } else {
            since_best += 1;
            if since_best >= limits.patience {
                break;
            }
        }
        if order.len() >= max_terms {
            break;
        }

        // LAR's equiangular step (Efron et al. 2004, eqs. 2.4-2.13).
        let signs: Vec<f64> = order
            .iter()
            .map(|&a| if correlations[a] >= 0.0 { 1.0 } else { -1.0 })
            .collect();
        let largest = correlations[order[0]].abs();
        // G^-1 s = T T^T s; A = (s^T G^-1 s)^-1/2; u = A Q T^T s.
        let size = order.len();
        let mut tts = vec![0.0; size];
        for (c, t_col) in t_columns.iter().enumerate() {
            tts[c] = (0..=c).map(|row| t_col[row] * signs[row]).sum();
        }
        let mut g_inv_s = vec![0.0; size];
        for (row, value) in g_inv_s.iter_mut().enumerate() {
            *value = (row..size).map(|c| t_columns[c][row] * tts[c]).sum();
        }
        let quadratic: f64 = signs.iter().zip(&g_inv_s).map(|(s, g)| s * g).sum();
        if quadratic <= 0.0 {
            break;
        }
        let a_norm = 1.0 / quadratic.sqrt();
        let mut u = DVector::zeros(n);
        for (qk, coefficient) in q_columns.iter().zip(&tts) {
            u.axpy(a_norm * coefficient, qk, 1.0);
        }
        let a = x.tr_mul(&u);
        let mut step = f64::INFINITY;
        let mut entering = None;
        for c in 0..m {
            if active[c] || !usable[c] {
                continue;
            }
            for gamma in [
                (largest - correlations[c]) / (a_norm - a[c]),
                (largest + correlations[c]) / (a_norm + a[c]),
            ] {
                if gamma > 1e-14 && gamma < step {
                    step = gamma;
                    entering = Some(c);
                }
            }
        }
        let Some(entering) = entering else {
            break;
        };
        correlations.axpy(-step, &a, 1.0);
        next = Some(entering);
    }
    LarsPath {
        order,
        loo_errors,
        corrected_loo_errors,
    }
}

/// The usable, inactive candidate most correlated with the residual.
fn pick_largest(correlations: &DVector<f64>, usable: &[bool], active: &[bool]) -> Option<usize> {
    (0..correlations.len())
        .filter(|&j| usable[j] && !active[j])
        .fold(None, |best: Option<usize>, j| match best {
            Some(b) if correlations[b].abs() >= correlations[j].abs() => Some(b),
            _ => Some(j),
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::regression::least_squares;

    /// A deterministic, well-spread design of `n` points in [-1, 1]^d.
    fn points(n: usize, d: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..d)
                    .map(|k| {
                        let golden = 0.618_033_988_749_894_8 * (k as f64 + 1.0).sqrt();
                        2.0 * ((i as f64 + 0.5) * golden).fract() - 1.0
                    })
                    .collect()
            })
            .collect()
    }

    /// Every step's LOO errors equal an independent Householder least-squares refit of the
    /// constant and the active terms (`regression::least_squares`).
    #[test]
    fn path_errors_equal_refits() {
        let (n, m) = (40, 12);
        let p = points(n, 3);
        let candidates = DMatrix::from_fn(n, m, |i, j| {
            let x = &p[i];
            x[j % 3].powi(1 + (j / 3) as i32) + 0.1 * x[(j + 1) % 3]
        });
        let y: Vec<f64> = p
            .iter()
            .map(|x| 2.0 * x[0] - x[1] * x[1] + 0.5 * x[0] * x[2] + 0.05 * (7.0 * x[1]).sin())
            .collect();
        let path = lars_path(
            &candidates,
            &y,
            PathLimits {
                max_terms: m,
                patience: m,
            },
        );
        assert_eq!(path.loo_errors.len(), path.order.len() + 1);
        for k in 0..=path.order.len() {
            let basis = DMatrix::from_fn(n, k + 1, |i, c| {
                if c == 0 {
                    1.0
                } else {
                    candidates[(i, path.order[c - 1])]
                }
            });
            let fit = least_squares(&basis, &y).unwrap();
            assert!(
                (fit.loo_error - path.loo_errors[k]).abs() < 1e-9 * fit.loo_error.max(1e-3),
                "step {k}: {} vs {}",
                fit.loo_error,
                path.loo_errors[k]
            );
            assert!(
                (fit.corrected_loo_error - path.corrected_loo_errors[k]).abs()
                    < 1e-9 * fit.corrected_loo_error.max(1e-3),
                "step {k}"
            );
        }
    }

    /// A sparse truth is found: y = 3 X_2 - 2 X_7 + X_9 among 30 candidates, exactly, so the
    /// first three entries are those terms and the LOO error then vanishes.
    #[test]
    fn sparse_truth_enters_first() {
        let (n, m) = (60, 30);
        let p = points(n, m);
        let candidates = DMatrix::from_fn(n, m, |i, j| p[i][j]);
        let y: Vec<f64> = p
            .iter()
            .map(|x| 3.0 * x[2] - 2.0 * x[7] + x[9] + 4.0)
            .collect();
        let path = lars_path(
            &candidates,
            &y,
            PathLimits {
                max_terms: 10,
                patience: 5,
            },
        );
        let mut first: Vec<usize> = path.order[..3].to_vec();
        first.sort();
        assert_eq!(first, [2, 7, 9]);
        assert_eq!(path.order[0], 2, "the largest coefficient enters first");
        assert!(path.loo_errors[3] < 1e-20, "{:?}", path.loo_errors);
        assert_eq!(path.best().0, 3);
    }
}
