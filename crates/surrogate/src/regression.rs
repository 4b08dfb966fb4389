//! Least squares on a fixed basis, and its leave-one-out error in closed form.
//!
//! For an ordinary least-squares fit y ~ Psi c with hat matrix H = Psi (Psi^T Psi)^-1 Psi^T, the
//! prediction at run i of the fit without run i is y_i - r_i / (1 - h_i), with r the residuals
//! and h_i = H_ii (Allen 1974, "The relationship between variable selection and data
//! augmentation", Technometrics 16; Blatman & Sudret 2011, eq. 25): the whole leave-one-out
//! cross-validation from one fit. The relative LOO error is mean((r_i / (1 - h_i))^2) / Var(y),
//! and the corrected one multiplies it by Chapelle, Vapnik & Bengio's (2002) factor
//! T = N / (N - P) (1 + tr((Psi^T Psi)^-1)) (Blatman & Sudret 2011, eq. 30), which penalises
//! bases close to the number of runs.

use nalgebra::{DMatrix, DVector};

/// A least-squares fit and its leave-one-out predictions.
#[derive(Debug, Clone)]
pub struct LeastSquares {
    /// Coefficients, one per basis column.
    pub coefficients: DVector<f64>,
    /// The prediction at each run of the fit without it.
    pub loo_predictions: Vec<f64>,
    /// Relative LOO error: mean((y_i - loo_i)^2) / Var(y), Var with ddof = 1.
    pub loo_error: f64,
    /// [`LeastSquares::loo_error`] times the correction factor T (module docs).
    pub corrected_loo_error: f64,
}

/// The sample variance (ddof = 1) of `y`; 0 below two values.
pub fn sample_variance(y: &[f64]) -> f64 {
    if y.len() < 2 {
        return 0.0;
    }
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
}

/// The corrected LOO factor T(P, N) = N / (N - P) (1 + trace) with `trace` = tr((Psi^T
/// Psi)^-1); infinite when P >= N.
pub fn correction_factor(runs: usize, terms: usize, trace: f64) -> f64 {
    if terms >= runs {
        return f64::INFINITY;
    }
    runs as f64 / (runs - terms) as f64 * (1.0 + trace)
}

/// Ordinary least squares of `y` on the columns of `basis` (runs x terms) by Householder QR,
/// with the leave-one-out predictions and errors of the module docs. `None` when the basis is
/// rank-deficient on these runs (a diagonal element of R below 1e-10 of the largest) or has
/// as many terms as runs.
pub fn least_squares(basis: &DMatrix<f64>, y: &[f64]) -> Option<LeastSquares> {
    let (n, p) = basis.shape();
    if p == 0 || p >= n || y.len() != n {
        return None;
    }
    let qr = basis.clone().qr();
    let r = qr.r();
    let largest = (0..p).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
    if (0..p).any(|k| r[(k, k)].abs() <= 1e-10 * largest) {
        return None;
    }
    let q = qr.q();
    let yv = DVector::from_column_slice(y);
    let qty = q.tr_mul(&yv);
    let coefficients = r.solve_upper_triangular(&qty)?;
    let fitted = basis * &coefficients;
    let r_inv = r.solve_upper_triangular(&DMatrix::identity(p, p))?;
    let trace = r_inv.iter().map(|v| v * v).sum::<f64>();
    let mut loo_predictions = Vec::with_capacity(n);
    let mut squares = 0.0;
    for i in 0..n {
        let leverage: f64 = q.row(i).iter().map(|v| v * v).sum();
        let residual = y[i] - fitted[i];
        let loo_residual = residual / (1.0 - leverage);
        loo_predictions.push(y[i] - loo_residual);
        squares += loo_residual * loo_residual;
    }
    let variance = sample_variance(y);
    let loo_error = if variance > 0.0 {
        squares / n as f64 / variance
    } else {
        0.0
    };
    Some(LeastSquares {
        coefficients,
        loo_predictions,
        loo_error,
        corrected_loo_error: loo_error * correction_factor(n, p, trace),
    })
}

/// Weighted least squares of `y` on `basis` with run weights `weights` (a bootstrap
/// resample's counts), by the normal equations and a Cholesky factorisation; `None` when the
/// weighted Gram matrix is not positive definite (too few distinct runs in the resample).
pub fn weighted_least_squares(
    basis: &DMatrix<f64>,
    y: &[f64],
    weights: &[f64],
) -> Option<DVector<f64>> {
    WeightedLeastSquares::new(basis, y).solve(weights)
}

/// Weighted least-squares fits of one basis and one output under many weightings (a
/// bootstrap), sharing the transposed basis. The weighted Gram matrix Psi^T W Psi is one
/// matrix product, so nalgebra hands it to `matrixmultiply`'s blocked kernel.
#[derive(Debug, Clone)]
pub struct WeightedLeastSquares {
    basis: DMatrix<f64>,
    transposed: DMatrix<f64>,
    y: DVector<f64>,
}

impl WeightedLeastSquares {
    /// The fits of `y` on `basis` (runs x terms).
    pub fn new(basis: &DMatrix<f64>, y: &[f64]) -> Self {
        WeightedLeastSquares {
            basis: basis.clone(),
            transposed: basis.transpose(),
            y: DVector::from_column_slice(y),
        }
    }

    /// The coefficients under `weights` (one per run); `None` when the weighted Gram matrix
    /// is not positive definite or the shapes do not match.
    pub fn solve(&self, weights: &[f64]) -> Option<DVector<f64>> {
        let (n, p) = self.basis.shape();
        if p == 0 || weights.len() != n || self.y.len() != n {
            return None;
        }
        let mut weighted = self.transposed.clone();
        for (i, &w) in weights.iter().enumerate() {
            weighted.column_mut(i).scale_mut(w);
        }
        let gram = &weighted * &self.basis;
        let rhs = &weighted * &self.y;
        let coefficients = gram.cholesky()?.solve(&rhs);
        coefficients
            .iter()
            .all(|c| c.is_finite())
            .then_some(coefficients)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form LOO predictions equal refitting without each run (the definition).
    #[test]
    fn closed_form_loo_equals_refitting() {
        let n = 12;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, x)| 1.0 + 2.0 * x - x * x + 0.1 * ((i * 7 % 5) as f64 - 2.0))
            .collect();
        let basis = DMatrix::from_fn(n, 3, |i, k| x[i].powi(k as i32));
        let fit = least_squares(&basis, &y).unwrap();
        for leave in 0..n {
            let keep: Vec<usize> = (0..n).filter(|&i| i != leave).collect();
            let sub = DMatrix::from_fn(n - 1, 3, |r, k| basis[(keep[r], k)]);
            let sub_y: Vec<f64> = keep.iter().map(|&i| y[i]).collect();
            let c = least_squares(&sub, &sub_y).unwrap().coefficients;
            let prediction: f64 = (0..3).map(|k| c[k] * basis[(leave, k)]).sum();
            assert!((prediction - fit.loo_predictions[leave]).abs() < 1e-10);
        }
        assert!(fit.corrected_loo_error > fit.loo_error && fit.loo_error > 0.0);
    }

    /// An exact model has no LOO error; a rank-deficient or square basis is refused; unit
    /// weights are ordinary least squares; a weight of 2 is the run counted twice.
    #[test]
    fn exact_fits_and_weights() {
        let n = 8;
        let basis = DMatrix::from_fn(n, 2, |i, k| (i as f64).powi(k as i32));
        let y: Vec<f64> = (0..n).map(|i| 3.0 - 0.5 * i as f64).collect();
        let fit = least_squares(&basis, &y).unwrap();
        assert!(fit.loo_error < 1e-20 && (fit.coefficients[0] - 3.0).abs() < 1e-12);
        let twice = DMatrix::from_fn(n, 2, |i, _| i as f64);
        assert!(least_squares(&twice, &y).is_none());
        assert!(least_squares(&DMatrix::from_element(2, 2, 1.0), &y[..2]).is_none());
        let noisy: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, v)| v + (i % 3) as f64)
            .collect();
        let ols = least_squares(&basis, &noisy).unwrap().coefficients;
        let unit = weighted_least_squares(&basis, &noisy, &[1.0; 8]).unwrap();
        assert!((ols - unit).norm() < 1e-10);
        let mut weights = [1.0; 8];
        weights[3] = 2.0;
        let doubled = weighted_least_squares(&basis, &noisy, &weights).unwrap();
        let mut rows: Vec<usize> = (0..n).collect();
        rows.push(3);
        let stacked = DMatrix::from_fn(n + 1, 2, |r, k| basis[(rows[r], k)]);
        let stacked_y: Vec<f64> = rows.iter().map(|&i| noisy[i]).collect();
        let reference = least_squares(&stacked, &stacked_y).unwrap().coefficients;
        assert!((doubled - reference).norm() < 1e-10);
        assert_eq!(correction_factor(10, 10, 0.0), f64::INFINITY);
    }
}
