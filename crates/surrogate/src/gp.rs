//! Kriging (Gaussian-process regression) of one output over the unit hypercube, on egobox's
//! `egobox-gp` (ONERA): a constant mean, a Matern 5/2 correlation with one length scale per
//! input, and a noise ratio (egobox's "nugget", the variance of what the model does not
//! follow over the process's), all by maximum likelihood.
//!
//! Inputs are coordinates in [0, 1]^d (the caller maps parameter bounds onto them); egobox
//! standardises inputs and output itself. Three steps, as linfa's estimators have them:
//! [`KrigingConfig`] says how to fit, [`KrigingConfig::fit`] returns a [`Kriging`], and only a
//! fitted model predicts. [`Kriging::refit`] keeps the hyper-parameters ([`Hyper`]) and takes
//! new data (one factorisation, no likelihood search), which is what a sequential design
//! needs between searches; [`Kriging::cross_validate`] measures the model on points it was
//! not fitted on.
//!
//! Why a noise ratio: a statistic over many runs of a chaotic descent (the pooled
//! correlation of 25 coning canopies) moves by more than its tolerance between parameter
//! values a hair apart. An interpolating model would chase that scatter; egobox fixes its
//! nugget, so [`KrigingConfig::fit`] searches the length scales once, then picks the noise
//! ratio of [`KrigingConfig::noise_ratios`] with the highest likelihood at those scales, and
//! searches the scales again from there if it changed.
//!
//! Determinism: egobox starts its likelihood search from the given length scales plus, when
//! `restarts >= 2`, a Latin hypercube of starts drawn from a fixed seed; with exactly one
//! restart it would draw that start from the operating system's entropy, so
//! [`KrigingConfig`] never asks for one. The same data give the same model on any number of
//! threads.

use crate::SurrogateError;
use egobox_gp::correlation_models::Matern52Corr;
use egobox_gp::mean_models::ConstantMean;
use egobox_gp::{GaussianProcess, ThetaTuning};
use linfa::prelude::{Dataset, Fit};
use ndarray::{Array1, Array2};

/// The egobox model behind [`Kriging`].
type Gp = GaussianProcess<f64, ConstantMean, Matern52Corr>;

/// How a Kriging model is fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct KrigingConfig {
    /// Likelihood searches started from a seeded Latin hypercube of length scales, besides
    /// the one started from the initial (or previous) length scales. 0 or at least 2.
    pub restarts: usize,
    /// Bounds of each correlation parameter theta (egobox's scale: correlation
    /// exp(-theta d^2)-like in standardised inputs; small theta is a smooth response).
    pub theta_bounds: (f64, f64),
    /// The noise ratios tried. The length scales are first searched at the first, a moderate
    /// one: searched at a tiny one they would shrink to thread the scatter, and no noise
    /// ratio would then look better.
    pub noise_ratios: Vec<f64>,
}

impl Default for KrigingConfig {
    fn default() -> Self {
        KrigingConfig {
            restarts: 4,
            theta_bounds: (1e-2, 1e2),
            noise_ratios: vec![1e-2, 1e-10, 1e-6, 1e-3, 1e-1, 0.3],
        }
    }
}

/// A model's hyper-parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Hyper {
    /// Correlation parameters, one per input.
    pub theta: Vec<f64>,
    /// Noise variance over the process variance.
    pub noise_ratio: f64,
}

/// A fitted Kriging model of one output.
#[derive(Debug, Clone)]
pub struct Kriging {
    fit: Fitted,
    config: KrigingConfig,
    dim: usize,
    points: usize,
    /// The standard deviation (ddof 1) of the values it was fitted on: egobox standardises
    /// by it, so the likelihood of the values themselves needs it.
    y_sd: f64,
}

/// What was fitted: a Gaussian process and its noise ratio, or, when every value was the
/// same, that value (a process of zero variance, which egobox's standardisation cannot take).
#[derive(Debug, Clone)]
enum Fitted {
    Process(Box<Gp>, f64),
    Constant(f64),
}

fn matrix(x: &[Vec<f64>], dim: usize) -> Result<Array2<f64>, SurrogateError> {
    if let Some(row) = x.iter().find(|r| r.len() != dim) {
        return Err(SurrogateError::Shape(format!(
            "a point of {} coordinates where {dim} were expected",
            row.len()
        )));
    }
    Array2::from_shape_vec((x.len(), dim), x.concat())
        .map_err(|e| SurrogateError::Shape(e.to_string()))
}

fn check_data(x: &[Vec<f64>], y: &[f64]) -> Result<usize, SurrogateError> {
    let dim = x.first().map_or(0, Vec::len);
    if dim == 0 {
        return Err(SurrogateError::Shape(
            "no points, or points without coordinates".into(),
        ));
    }
    if x.len() != y.len() {
        return Err(SurrogateError::Shape(format!(
            "{} points but {} values",
            x.len(),
            y.len()
        )));
    }
    if x.len() < 2 {
        return Err(SurrogateError::TooFewPoints {
            have: x.len(),
            need: 2,
        });
    }
    if let Some(bad) = y.iter().find(|v| !v.is_finite()) {
        return Err(SurrogateError::Shape(format!(
            "the values to fit must be finite, got {bad}"
        )));
    }
    Ok(dim)
}

impl KrigingConfig {
    /// Fits a model to `y` at points `x` (each in [0, 1]^d) by maximum likelihood, starting
    /// the search from `start` (`None`: egobox's 0.1 for each length scale, the first noise
    /// ratio).
    pub fn fit(
        &self,
        x: &[Vec<f64>],
        y: &[f64],
        start: Option<&Hyper>,
    ) -> Result<Kriging, SurrogateError> {
        let dim = check_data(x, y)?;
        if y.iter().all(|v| *v == y[0]) {
            return Ok(self.constant(y[0], dim, x.len()));
        }
        let init = match start {
            Some(h) if h.theta.len() == dim => Array1::from_vec(h.theta.clone()),
            Some(h) => {
                return Err(SurrogateError::Shape(format!(
                    "{} starting length scales for {dim} inputs",
                    h.theta.len()
                )))
            }
            None => Array1::from_elem(dim, 0.1),
        };
        let first_noise = start
            .map(|h| h.noise_ratio)
            .or(self.noise_ratios.first().copied())
            .unwrap_or(1e-10);
        let (lo, hi) = self.theta_bounds;
        let search = |init: Array1<f64>, noise: f64, restarts: usize| {
            let tuning = ThetaTuning::Full {
                init: init.mapv(|t| t.clamp(lo, hi)),
                bounds: Array1::from_elem(dim, (lo, hi)),
            };
            self.fit_with(x, y, dim, tuning, noise, restarts)
        };
        let searched = search(init, first_noise, self.restarts)?;
        let Fitted::Process(gp, _) = &searched.fit else {
            return Ok(searched);
        };
        // The noise ratio of highest likelihood at the searched length scales ...
        let theta = gp.theta().clone();
        let mut best = (gp.likelihood(), first_noise);
        for &noise in self.noise_ratios.iter().filter(|n| **n != first_noise) {
            let at = self.fit_with(x, y, dim, ThetaTuning::Fixed(theta.clone()), noise, 0)?;
            if let Fitted::Process(g, _) = &at.fit {
                if g.likelihood() > best.0 {
                    best = (g.likelihood(), noise);
                }
            }
        }
        if best.1 == first_noise {
            return Ok(searched);
        }
        // ... and the length scales searched again from there (a local search).
        search(theta, best.1, 0)
    }

    /// Fits a model with the given hyper-parameters kept (one factorisation, no search).
    pub fn fit_fixed(
        &self,
        x: &[Vec<f64>],
        y: &[f64],
        hyper: &Hyper,
    ) -> Result<Kriging, SurrogateError> {
        let dim = check_data(x, y)?;
        if hyper.theta.len() != dim {
            return Err(SurrogateError::Shape(format!(
                "{} length scales for {dim} inputs",
                hyper.theta.len()
            )));
        }
        if y.iter().all(|v| *v == y[0]) {
            return Ok(self.constant(y[0], dim, x.len()));
        }
        let fixed = ThetaTuning::Fixed(Array1::from_vec(hyper.theta.clone()));
        self.fit_with(x, y, dim, fixed, hyper.noise_ratio, 0)
    }

    fn constant(&self, value: f64, dim: usize, points: usize) -> Kriging {
        Kriging {
            fit: Fitted::Constant(value),
            config: self.clone(),
            dim,
            points,
            y_sd: 0.0,
        }
    }

    fn fit_with(
        &self,
        x: &[Vec<f64>],
        y: &[f64],
        dim: usize,
        tuning: ThetaTuning<f64>,
        noise_ratio: f64,
        restarts: usize,
    ) -> Result<Kriging, SurrogateError> {
        // One restart would be drawn from entropy (module comment): never ask for it.
        let restarts = if restarts == 1 { 2 } else { restarts };
        let data = Dataset::new(matrix(x, dim)?, Array1::from_vec(y.to_vec()));
        let gp = Gp::params(ConstantMean::default(), Matern52Corr::default())
            .theta_tuning(tuning)
            .n_start(restarts)
            .nugget(noise_ratio.max(f64::EPSILON))
            .fit(&data)
            .map_err(|e| SurrogateError::Fit(e.to_string()))?;
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let y_sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        Ok(Kriging {
            fit: Fitted::Process(Box::new(gp), noise_ratio),
            config: self.clone(),
            dim,
            points: x.len(),
            y_sd,
        })
    }
}

impl Kriging {
    /// Number of inputs.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of points it was fitted on.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The fitted hyper-parameters (none for constant data).
    pub fn hyper(&self) -> Option<Hyper> {
        match &self.fit {
            Fitted::Process(gp, noise) => Some(Hyper {
                theta: gp.theta().to_vec(),
                noise_ratio: *noise,
            }),
            Fitted::Constant(_) => None,
        }
    }

    /// The log-likelihood of the values it was fitted on, in their own unit, up to a constant
    /// that depends on their number alone: ln L = (ln 10 / 2) L10 - n ln sd(y), egobox's
    /// concentrated likelihood L10 (log base 10, of the standardised values) carried back
    /// to the values. Two models of the same points compare by it, and a model of a warped
    /// output u(y) compares with one of y once the warp's log-Jacobian, sum ln |u'(y_i)|, is
    /// added to its likelihood (the rule Box and Cox gave for choosing a transformation).
    /// `None` for constant data.
    pub fn log_likelihood(&self) -> Option<f64> {
        match &self.fit {
            Fitted::Process(gp, _) => Some(
                0.5 * std::f64::consts::LN_10 * gp.likelihood()
                    - self.points as f64 * self.y_sd.ln(),
            ),
            Fitted::Constant(_) => None,
        }
    }

    /// The fitted correlation parameters, one per input (none for constant data).
    pub fn theta(&self) -> Option<Vec<f64>> {
        self.hyper().map(|h| h.theta)
    }

    /// A model of new data with these hyper-parameters kept (no likelihood search).
    pub fn refit(&self, x: &[Vec<f64>], y: &[f64]) -> Result<Kriging, SurrogateError> {
        let dim = check_data(x, y)?;
        if dim != self.dim {
            return Err(SurrogateError::Shape(format!(
                "points of {dim} coordinates for a model of {} inputs",
                self.dim
            )));
        }
        match self.hyper() {
            Some(h) => self.config.fit_fixed(x, y, &h),
            // Constant data had no length scales: search them now.
            None => self.config.fit(x, y, None),
        }
    }

    /// The predictive mean and variance (of the underlying function, without the noise) at
    /// each point.
    pub fn predict(&self, x: &[Vec<f64>]) -> Result<Vec<(f64, f64)>, SurrogateError> {
        if x.is_empty() {
            return Ok(Vec::new());
        }
        let m = matrix(x, self.dim)?;
        let gp = match &self.fit {
            Fitted::Process(gp, _) => gp,
            Fitted::Constant(c) => return Ok(vec![(*c, 0.0); x.len()]),
        };
        let (mean, var) = gp
            .predict_valvar(&m)
            .map_err(|e| SurrogateError::Fit(e.to_string()))?;
        Ok(mean.iter().zip(var.iter()).map(|(&m, &v)| (m, v)).collect())
    }

    /// The predictive mean and variance of a new observation at each point: the function's
    /// variance plus the noise's (the noise ratio times the process variance), what a new
    /// evaluation there may read.
    pub fn predict_observation(&self, x: &[Vec<f64>]) -> Result<Vec<(f64, f64)>, SurrogateError> {
        let noise = match &self.fit {
            Fitted::Process(gp, ratio) => ratio * gp.variance(),
            Fitted::Constant(_) => 0.0,
        };
        Ok(self
            .predict(x)?
            .into_iter()
            .map(|(m, v)| (m, v + noise))
            .collect())
    }

    /// The predictive means only (cheaper: no variance).
    pub fn predict_mean(&self, x: &[Vec<f64>]) -> Result<Vec<f64>, SurrogateError> {
        if x.is_empty() {
            return Ok(Vec::new());
        }
        let m = matrix(x, self.dim)?;
        let gp = match &self.fit {
            Fitted::Process(gp, _) => gp,
            Fitted::Constant(c) => return Ok(vec![*c; x.len()]),
        };
        let mean = gp
            .predict(&m)
            .map_err(|e| SurrogateError::Fit(e.to_string()))?;
        Ok(mean.to_vec())
    }

    /// Cross-validated predictions of the data it was fitted on, with the length scales
    /// kept: point i falls in fold i mod k (k = min(n, [`CROSS_VALIDATION_FOLDS`]), so up to
    /// that many points this is leave-one-out) and is predicted by the model of the other
    /// folds, so each prediction is of a run it had not seen.
    pub fn cross_validate(&self, x: &[Vec<f64>], y: &[f64]) -> Result<Vec<f64>, SurrogateError> {
        check_data(x, y)?;
        if x.len() < 3 {
            return Err(SurrogateError::TooFewPoints {
                have: x.len(),
                need: 3,
            });
        }
        let folds = x.len().min(CROSS_VALIDATION_FOLDS);
        let mut predicted = vec![f64::NAN; x.len()];
        for fold in 0..folds {
            let (train, test): (Vec<usize>, Vec<usize>) =
                (0..x.len()).partition(|i| i % folds != fold);
            let xs: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
            let ys: Vec<f64> = train.iter().map(|&i| y[i]).collect();
            let model = self.refit(&xs, &ys)?;
            let probe: Vec<Vec<f64>> = test.iter().map(|&i| x[i].clone()).collect();
            for (i, m) in test.iter().zip(model.predict_mean(&probe)?) {
                predicted[*i] = m;
            }
        }
        Ok(predicted)
    }
}

/// Most folds of [`Kriging::cross_validate`] (each a refit).
pub const CROSS_VALIDATION_FOLDS: usize = 20;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PredictionError;

    fn lattice(n: usize) -> Vec<Vec<f64>> {
        // A rank-1 lattice in 2-D (Fibonacci), a space-filling design without randomness.
        let golden = 0.618_033_988_749_894_9;
        (0..n)
            .map(|i| vec![(i as f64 + 0.5) / n as f64, (i as f64 * golden).fract()])
            .collect()
    }

    fn branin_like(p: &[f64]) -> f64 {
        (3.0 * p[0]).sin() + 0.5 * (2.0 * p[1] - 1.0).powi(2) + p[0] * p[1]
    }

    #[test]
    fn interpolates_its_data_and_predicts_a_smooth_function() {
        let x = lattice(30);
        let y: Vec<f64> = x.iter().map(|p| branin_like(p)).collect();
        let model = KrigingConfig::default().fit(&x, &y, None).unwrap();
        // At the data: the mean is the data (to the jitter's effect, 1e-4 of the output's
        // range of about 2), the variance (almost) zero.
        for (p, (m, v)) in x.iter().zip(model.predict(&x).unwrap()) {
            assert!((m - branin_like(p)).abs() < 2e-4, "{m} at {p:?}");
            assert!(v < 1e-6, "variance {v} at a data point");
        }
        // Away from it, a smooth function of two inputs is predicted to 1 % of its range
        // from 30 points.
        let test = lattice(97);
        let predicted = model.predict_mean(&test).unwrap();
        let actual: Vec<f64> = test.iter().map(|p| branin_like(p)).collect();
        let error = PredictionError::between(&predicted, &actual);
        assert!(error.relative_rmse < 0.01, "{error:?}");
    }

    #[test]
    fn variance_grows_away_from_the_data() {
        let x: Vec<Vec<f64>> = (0..8).map(|i| vec![i as f64 / 20.0]).collect();
        let y: Vec<f64> = x.iter().map(|p| (4.0 * p[0]).sin()).collect();
        let model = KrigingConfig::default().fit(&x, &y, None).unwrap();
        let far = model.predict(&[vec![0.9]]).unwrap()[0].1;
        let near = model.predict(&[vec![0.175]]).unwrap()[0].1;
        assert!(far > 10.0 * near, "near {near}, far {far}");
    }

    #[test]
    fn refit_keeps_the_length_scales_and_cross_validation_measures_unseen_points() {
        let x = lattice(25);
        let y: Vec<f64> = x.iter().map(|p| branin_like(p)).collect();
        let model = KrigingConfig::default().fit(&x, &y, None).unwrap();
        let shifted: Vec<f64> = y.iter().map(|v| v + 1.0).collect();
        let again = model.refit(&x, &shifted).unwrap();
        assert_eq!(again.hyper(), model.hyper());
        let m = again.predict_mean(&[vec![0.3, 0.4]]).unwrap()[0];
        let m0 = model.predict_mean(&[vec![0.3, 0.4]]).unwrap()[0];
        assert!(
            (m - m0 - 1.0).abs() < 1e-9,
            "a constant shift moves the mean by it"
        );
        let loo = model.cross_validate(&x, &y).unwrap();
        let error = PredictionError::between(&loo, &y);
        // Not zero (each point unseen), yet small for a smooth function.
        assert!(error.rmse > 1e-6 && error.relative_rmse < 0.1, "{error:?}");
    }

    #[test]
    fn the_same_data_give_the_same_model_bit_for_bit() {
        let x = lattice(20);
        let y: Vec<f64> = x.iter().map(|p| branin_like(p)).collect();
        let a = KrigingConfig::default().fit(&x, &y, None).unwrap();
        let one = rayon_pool(1).install(|| KrigingConfig::default().fit(&x, &y, None).unwrap());
        let probe = lattice(7);
        let bits = |m: &Kriging| -> Vec<u64> {
            m.predict(&probe)
                .unwrap()
                .iter()
                .flat_map(|(m, v)| [m.to_bits(), v.to_bits()])
                .collect()
        };
        assert_eq!(bits(&a), bits(&one));
        assert_eq!(a.theta(), one.theta());
    }

    fn rayon_pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
    }

    #[test]
    fn scatter_is_told_from_signal_by_the_noise_ratio() {
        // A smooth trend plus a deterministic scatter of 0.3 (a chaotic statistic's): the
        // fitted noise ratio is large, and the model follows the trend, not the scatter.
        let x = lattice(60);
        let trend = |p: &[f64]| 2.0 * p[0] + p[1];
        let y: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, p)| trend(p) + 0.3 * ((i * 7919 % 13) as f64 / 6.0 - 1.0))
            .collect();
        let model = KrigingConfig::default().fit(&x, &y, None).unwrap();
        let noise = model.hyper().unwrap().noise_ratio;
        assert!(noise >= 1e-2, "noise ratio {noise}");
        let probe = lattice(37);
        let predicted = model.predict_mean(&probe).unwrap();
        let truth: Vec<f64> = probe.iter().map(|p| trend(p)).collect();
        let e = PredictionError::between(&predicted, &truth);
        assert!(e.rmse < 0.15, "{e:?}");
        // Smooth data keep a small noise ratio.
        let smooth: Vec<f64> = x.iter().map(|p| branin_like(p)).collect();
        let exact = KrigingConfig::default().fit(&x, &smooth, None).unwrap();
        assert!(exact.hyper().unwrap().noise_ratio <= 1e-3);
    }

    #[test]
    fn the_likelihood_in_the_values_unit_prefers_the_model_that_fits() {
        // The same smooth data, and the same data rescaled: the likelihood of the values
        // moves by n ln(scale) only (the standardisation is undone).
        let x = lattice(30);
        let y: Vec<f64> = x.iter().map(|p| branin_like(p)).collect();
        let scaled: Vec<f64> = y.iter().map(|v| 10.0 * v).collect();
        let a = KrigingConfig::default().fit(&x, &y, None).unwrap();
        let b = KrigingConfig::default().fit(&x, &scaled, None).unwrap();
        let shift = a.log_likelihood().unwrap() - b.log_likelihood().unwrap();
        assert!(
            (shift - 30.0 * 10f64.ln()).abs() < 1e-6 * shift.abs(),
            "{shift}"
        );
    }

    #[test]
    fn constant_data_give_a_constant_model() {
        let x = lattice(6);
        let model = KrigingConfig::default().fit(&x, &[2.5; 6], None).unwrap();
        assert_eq!(model.predict(&[vec![0.3, 0.9]]).unwrap(), vec![(2.5, 0.0)]);
        assert_eq!(model.hyper(), None);
        // New, varying data make it a process again.
        let y: Vec<f64> = x.iter().map(|p| p[0]).collect();
        assert!(model.refit(&x, &y).unwrap().theta().is_some());
    }

    #[test]
    fn bad_data_are_errors_not_panics() {
        let config = KrigingConfig::default();
        assert!(matches!(
            config.fit(&[vec![0.5]], &[1.0], None),
            Err(SurrogateError::TooFewPoints { .. })
        ));
        assert!(config.fit(&[vec![0.1], vec![0.2]], &[1.0], None).is_err());
        assert!(config
            .fit(&[vec![0.1], vec![0.2]], &[1.0, f64::NAN], None)
            .is_err());
        assert!(config
            .fit(&[vec![0.1], vec![0.2, 0.3]], &[1.0, 2.0], None)
            .is_err());
    }
}
