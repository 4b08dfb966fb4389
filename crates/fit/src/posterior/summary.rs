//! What a set of posterior draws says, in numbers and in words: each parameter's moments and
//! quantiles beside its prior's spread, the correlation matrix, which parameters the targets
//! fix and which they leave loose, and which pairs trade off against each other.

use crate::config::Prior;
use serde::Serialize;

/// A posterior standard deviation under this fraction of the prior's is "fixed" by the
/// targets; above it the parameter is "loose".
pub const FIXED_BELOW: f64 = 1.0 / 3.0;
/// A posterior correlation at least this strong (either sign) is a trade-off.
pub const TRADE_OFF_CORRELATION: f64 = 0.7;

/// One parameter's posterior.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ParameterPosterior {
    /// Its path.
    pub path: String,
    /// Its lower bound.
    pub low: f64,
    /// Its upper bound.
    pub high: f64,
    /// Posterior mean.
    pub mean: f64,
    /// Posterior standard deviation.
    pub sd: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
    /// The prior's name.
    pub prior: String,
    /// The prior's standard deviation within the bounds.
    pub prior_sd: f64,
    /// Posterior sd over prior sd: near 1, the targets say nothing of it; near 0, they fix it.
    pub sd_ratio: f64,
    /// "fixed" (sd ratio under 1/3) or "loose".
    pub identified: String,
    /// Integrated autocorrelation time (steps).
    pub autocorrelation_time: Option<f64>,
    /// Effective sample size (draws / autocorrelation time).
    pub effective_sample_size: Option<f64>,
    /// Split R-hat over the walkers.
    pub r_hat: Option<f64>,
}

/// A pair that trades off.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TradeOff {
    /// The first parameter.
    pub a: String,
    /// The second.
    pub b: String,
    /// Their posterior correlation.
    pub correlation: f64,
    /// What it means.
    pub words: String,
}

/// The correlation matrix, with its parameters' order.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Correlations {
    /// The parameter paths, in the matrix's order.
    pub parameters: Vec<String>,
    /// Pearson correlations of the draws.
    pub matrix: Vec<Vec<f64>>,
}

/// The standard deviation of a prior within [low, high], by its quantile function at
/// 20,000 midpoints (exact to about 1e-8 of the spread for these smooth priors).
pub fn prior_sd(prior: Prior, low: f64, high: f64) -> f64 {
    const N: usize = 20_000;
    let xs: Vec<f64> = (0..N)
        .map(|k| prior_quantile(prior, low, high, (k as f64 + 0.5) / N as f64))
        .collect();
    let mean = xs.iter().sum::<f64>() / N as f64;
    (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / N as f64).sqrt()
}

/// The prior's quantile at probability `p` in (0, 1).
pub fn prior_quantile(prior: Prior, low: f64, high: f64, p: f64) -> f64 {
    match prior {
        Prior::Uniform => low + (high - low) * p,
        Prior::LogUniform => low * (high / low).powf(p),
        Prior::Normal { mean, sd } => {
            let (a, b) = (
                design::normal_cdf((low - mean) / sd),
                design::normal_cdf((high - mean) / sd),
            );
            let q = (a + p * (b - a)).clamp(1e-300, 1.0 - 1e-16);
            (mean + sd * design::normal_quantile(q)).clamp(low, high)
        }
    }
}

/// The `p` quantile of sorted values (linear between order statistics, numpy's default).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = p * (sorted.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Mean and sample standard deviation (ddof = 1).
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// The Pearson correlation matrix of `draws` (`[draw][parameter]`).
pub fn correlations(paths: &[String], draws: &[Vec<f64>]) -> Correlations {
    let d = paths.len();
    let columns: Vec<Vec<f64>> = (0..d)
        .map(|i| draws.iter().map(|x| x[i]).collect())
        .collect();
    let stats: Vec<(f64, f64)> = columns.iter().map(|c| mean_sd(c)).collect();
    let n = draws.len() as f64;
    let matrix = (0..d)
        .map(|i| {
            (0..d)
                .map(|j| {
                    if i == j {
                        return 1.0;
                    }
                    let cov = columns[i]
                        .iter()
                        .zip(&columns[j])
                        .map(|(a, b)| (a - stats[i].0) * (b - stats[j].0))
                        .sum::<f64>()
                        / (n - 1.0).max(1.0);
                    let r = cov / (stats[i].1 * stats[j].1);
                    if r.is_finite() {
                        r
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    Correlations {
        parameters: paths.to_vec(),
        matrix,
    }
}

/// Whether the targets fix a parameter, by its sd ratio.
pub fn identified(sd_ratio: f64) -> &'static str {
    if sd_ratio < FIXED_BELOW {
        "fixed"
    } else {
        "loose"
    }
}

/// The pairs whose correlation is at least [`TRADE_OFF_CORRELATION`], strongest first.
pub fn trade_offs(c: &Correlations) -> Vec<TradeOff> {
    let mut out = Vec::new();
    for i in 0..c.parameters.len() {
        for j in i + 1..c.parameters.len() {
            let r = c.matrix[i][j];
            if r.abs() >= TRADE_OFF_CORRELATION {
                let (a, b) = (&c.parameters[i], &c.parameters[j]);
                let words = if r > 0.0 {
                    format!("{a} and {b} trade off (correlation {r:+.2}): a larger {a} with a larger {b} meets the targets as well as a smaller one with a smaller")
                } else {
                    format!("{a} and {b} trade off (correlation {r:+.2}): a larger {a} with a smaller {b} meets the targets as well as the reverse")
                };
                out.push(TradeOff {
                    a: a.clone(),
                    b: b.clone(),
                    correlation: r,
                    words,
                });
            }
        }
    }
    out.sort_by(|x, y| y.correlation.abs().total_cmp(&x.correlation.abs()));
    out
}

/// The plain table printed at the end and kept in `fit.json`: one line per parameter, then
/// the trade-offs, in words.
pub fn table(parameters: &[ParameterPosterior], trade: &[TradeOff]) -> Vec<String> {
    let width = parameters
        .iter()
        .map(|p| p.path.len())
        .max()
        .unwrap_or(9)
        .max(9);
    let mut lines = vec![format!(
        "{:width$}  {:>12}  {:>12}  {:>25}  {:>8}  {}",
        "parameter", "mean", "sd", "90 % interval", "sd/prior", "the targets"
    )];
    for p in parameters {
        lines.push(format!(
            "{:width$}  {:>12.5}  {:>12.5}  {:>25}  {:>8.2}  {}",
            p.path,
            p.mean,
            p.sd,
            format!("[{:.4}, {:.4}]", p.q05, p.q95),
            p.sd_ratio,
            if p.identified == "fixed" {
                "fix it"
            } else {
                "leave it loose"
            }
        ));
    }
    if trade.is_empty() {
        lines.push(format!(
            "no pair trades off (every posterior correlation is under {TRADE_OFF_CORRELATION})"
        ));
    }
    for t in trade {
        lines.push(t.words.clone());
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prior_spreads_match_their_closed_forms() {
        // Uniform on [a, b]: (b - a) / sqrt(12).
        assert!((prior_sd(Prior::Uniform, 2.0, 5.0) - 3.0 / 12f64.sqrt()).abs() < 1e-6);
        // Log-uniform on [1, e^2]: E x = (e^2 - 1) / 2, E x^2 = (e^4 - 1) / 4.
        let (e2, e4) = (2f64.exp(), 4f64.exp());
        let sd = ((e4 - 1.0) / 4.0 - ((e2 - 1.0) / 2.0).powi(2)).sqrt();
        assert!((prior_sd(Prior::LogUniform, 1.0, e2) / sd - 1.0).abs() < 1e-5);
        // A normal far inside its bounds keeps its sd.
        let n = prior_sd(Prior::Normal { mean: 0.0, sd: 0.1 }, -10.0, 10.0);
        assert!((n / 0.1 - 1.0).abs() < 1e-3, "{n}");
        // A normal cut at its mean: the half-normal's sd, sigma sqrt(1 - 2/pi).
        let h = prior_sd(Prior::Normal { mean: 0.0, sd: 1.0 }, 0.0, 50.0);
        assert!(
            (h - (1.0 - 2.0 / std::f64::consts::PI).sqrt()).abs() < 1e-3,
            "{h}"
        );
    }

    #[test]
    fn quantiles_interpolate_as_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-12);
        assert!((quantile(&v, 0.95) - 4.8).abs() < 1e-12);
    }

    #[test]
    fn a_strong_correlation_is_a_trade_off_in_words() {
        let paths = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        let draws: Vec<Vec<f64>> = (0..200)
            .map(|k| {
                let t = k as f64 / 10.0;
                vec![t, -2.0 * t + (k % 7) as f64 * 0.01, (k % 5) as f64]
            })
            .collect();
        let c = correlations(&paths, &draws);
        let t = trade_offs(&c);
        assert_eq!(t.len(), 1, "{t:?}");
        assert!(t[0].correlation < -0.99 && t[0].words.contains("a larger a with a smaller b"));
        assert_eq!(identified(0.2), "fixed");
        assert_eq!(identified(0.5), "loose");
    }
}
