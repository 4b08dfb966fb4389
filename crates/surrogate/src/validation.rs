//! How far a surrogate's predictions are from real runs it was not fitted on: held-out runs,
//! or leave-one-out / cross-validation predictions.

/// The error of a surrogate's predictions against real values, on points it was not fitted on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictionError {
    /// Number of points compared.
    pub points: usize,
    /// Root-mean-square error, in the output's unit.
    pub rmse: f64,
    /// Largest absolute error, in the output's unit.
    pub max_abs: f64,
    /// RMSE divided by the standard deviation of the real values (ddof = 0): 0 is perfect, 1 is
    /// no better than predicting the mean. NaN when the real values do not vary.
    pub relative_rmse: f64,
}

impl PredictionError {
    /// Compares `predicted` with `actual` point by point. Panics if the lengths differ (a
    /// caller's bug, not a user's input).
    pub fn between(predicted: &[f64], actual: &[f64]) -> Self {
        assert_eq!(
            predicted.len(),
            actual.len(),
            "one prediction per real value"
        );
        let n = actual.len();
        if n == 0 {
            return Self {
                points: 0,
                rmse: f64::NAN,
                max_abs: f64::NAN,
                relative_rmse: f64::NAN,
            };
        }
        let mut squares = 0.0;
        let mut max_abs: f64 = 0.0;
        for (p, a) in predicted.iter().zip(actual) {
            let e = p - a;
            squares += e * e;
            max_abs = max_abs.max(e.abs());
        }
        let rmse = (squares / n as f64).sqrt();
        let mean = actual.iter().sum::<f64>() / n as f64;
        let variance = actual.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n as f64;
        let relative_rmse = if variance > 0.0 {
            rmse / variance.sqrt()
        } else {
            f64::NAN
        };
        Self {
            points: n,
            rmse,
            max_abs,
            relative_rmse,
        }
    }

    /// The coefficient of determination of the predictions, Q^2 = 1 - relative_rmse^2 (1 is
    /// perfect; the leave-one-out form is what OpenTURNS and UQLab report).
    pub fn q2(&self) -> f64 {
        1.0 - self.relative_rmse * self.relative_rmse
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn perfect_and_mean_predictions_bound_the_scale() {
        let actual = [1.0, 2.0, 3.0, 4.0];
        let perfect = PredictionError::between(&actual, &actual);
        assert_eq!(perfect.rmse, 0.0);
        assert_eq!(perfect.q2(), 1.0);
        let mean = PredictionError::between(&[2.5; 4], &actual);
        assert_relative_eq!(mean.relative_rmse, 1.0, epsilon = 1e-15);
        assert_relative_eq!(mean.max_abs, 1.5);
        assert_relative_eq!(mean.q2(), 0.0, epsilon = 1e-15);
    }

    #[test]
    fn constant_truth_has_no_relative_error() {
        let e = PredictionError::between(&[1.0, 1.5], &[1.0, 1.0]);
        assert!(e.relative_rmse.is_nan());
        assert_relative_eq!(e.rmse, (0.125f64).sqrt());
    }
}
