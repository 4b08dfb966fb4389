//! The affine-invariant ensemble sampler of Goodman & Weare (2010, "Ensemble samplers with
//! affine invariance", Comm. App. Math. Comp. Sci. 5), as emcee implements it (Foreman-Mackey
//! et al. 2013, PASP 125): walkers in two halves, each walker of one half moved by a
//! "stretch" along the line to a walker of the other half, so the sampler needs no tuning
//! for scales or correlations (a ridge is sampled as readily as a round posterior).
//!
//! Hand-written: the Rust MCMC crates found need gradients (nuts-rs) or a deep-learning
//! framework (mini-mcmc), and emcee's Rust ports are unmaintained; the move is a few lines.
//! It is checked against densities whose moments are known in closed form (tests below).
//!
//! Determinism: the random numbers of walker k at step t come from their own stream of the
//! seed (`design::rng`), and each half's log-densities are asked for in one batch, so the
//! draws do not depend on threads. Diagnostics as emcee reports them: the integrated
//! autocorrelation time (Sokal's automatic window, c = 5), the effective sample size, and
//! the split R-hat of Gelman et al. (Bayesian Data Analysis, 3rd ed., section 11.4) over
//! the walkers.

use design::rng::DesignRng;

/// Stream domain of the sampler's random numbers ("ENSEMBLE").
const SAMPLER_DOMAIN: u64 = 0x454E_5345_4D42_4C45;
/// The stretch move's scale a (emcee's default): z is drawn from g(z) ~ 1/sqrt(z) on
/// [1/a, a].
pub const STRETCH: f64 = 2.0;
/// Sokal's window constant for the autocorrelation time.
const SOKAL_C: f64 = 5.0;

/// The kept draws of a run: `chains[w][s]` is walker w's point at kept step s.
#[derive(Debug, Clone, PartialEq)]
pub struct Chains {
    /// Per walker, per kept step, the point.
    pub points: Vec<Vec<Vec<f64>>>,
    /// Per walker, per kept step, the log-density.
    pub log_density: Vec<Vec<f64>>,
    /// Fraction of proposed moves accepted over the whole run (burn-in included).
    pub acceptance: f64,
}

/// Runs `walkers.len()` walkers for `burn_in + kept` steps from `walkers`, keeping the last
/// `kept`. `log_density` gets a batch of points and returns their log-densities (`-inf`
/// outside the support). The walkers must be an even number, at least 2 (d + 1), each with a
/// finite log-density.
pub fn sample(
    log_density: &dyn Fn(&[Vec<f64>]) -> Vec<f64>,
    walkers: Vec<Vec<f64>>,
    burn_in: usize,
    kept: usize,
    seed: u64,
) -> Chains {
    let w = walkers.len();
    assert!(w >= 2 && w % 2 == 0, "an even number of walkers");
    let d = walkers[0].len();
    let mut x = walkers;
    let mut lp = log_density(&x);
    let half = w / 2;
    let mut points = vec![Vec::with_capacity(kept); w];
    let mut densities = vec![Vec::with_capacity(kept); w];
    let mut accepted = 0usize;
    for step in 0..burn_in + kept {
        for (movers, others) in [(0..half, half..w), (half..w, 0..half)] {
            let mut proposals = Vec::with_capacity(half);
            let mut stretches = Vec::with_capacity(half);
            let mut uniforms = Vec::with_capacity(half);
            for k in movers.clone() {
                let mut rng = DesignRng::for_stream(seed, SAMPLER_DOMAIN, (step * w + k) as u64);
                let j = others.start + rng.below_usize(others.len());
                // Inverse CDF of g(z) ~ 1/sqrt(z) on [1/a, a].
                let z = ((STRETCH - 1.0) * rng.unit_f64() + 1.0).powi(2) / STRETCH;
                let y: Vec<f64> = (0..d).map(|i| x[j][i] + z * (x[k][i] - x[j][i])).collect();
                proposals.push(y);
                stretches.push(z);
                uniforms.push(rng.unit_f64());
            }
            let lq = log_density(&proposals);
            for (n, k) in movers.enumerate() {
                let log_ratio = (d as f64 - 1.0) * stretches[n].ln() + lq[n] - lp[k];
                if lq[n].is_finite() && uniforms[n].ln() < log_ratio {
                    x[k] = proposals[n].clone();
                    lp[k] = lq[n];
                    accepted += 1;
                }
            }
        }
        if step >= burn_in {
            for k in 0..w {
                points[k].push(x[k].clone());
                densities[k].push(lp[k]);
            }
        }
    }
    Chains {
        points,
        log_density: densities,
        acceptance: accepted as f64 / ((burn_in + kept) * w).max(1) as f64,
    }
}

/// The series of coordinate `i` of every walker: `[walker][step]`.
pub fn coordinate(chains: &Chains, i: usize) -> Vec<Vec<f64>> {
    chains
        .points
        .iter()
        .map(|walker| walker.iter().map(|p| p[i]).collect())
        .collect()
}

/// The integrated autocorrelation time of one coordinate, in steps: the autocorrelation
/// function averaged over walkers (emcee's estimator), summed up to Sokal's window (the
/// smallest M with M >= c tau(M)). `None` for a series too short or constant.
pub fn autocorrelation_time(series: &[Vec<f64>]) -> Option<f64> {
    let n = series.first()?.len();
    if n < 4 {
        return None;
    }
    // Centred series and their variances; constant walkers carry no information.
    let centred: Vec<(Vec<f64>, f64)> = series
        .iter()
        .filter_map(|s| {
            let mean = s.iter().sum::<f64>() / n as f64;
            let c: Vec<f64> = s.iter().map(|v| v - mean).collect();
            let c0 = c.iter().map(|v| v * v).sum::<f64>() / n as f64;
            (c0 > 0.0).then_some((c, c0))
        })
        .collect();
    if centred.is_empty() {
        return None;
    }
    // Lag by lag, up to the window: the cost is the window, not the series' length squared.
    let mut tau = 1.0;
    for m in 1..n {
        let rho = centred
            .iter()
            .map(|(c, c0)| (0..n - m).map(|t| c[t] * c[t + m]).sum::<f64>() / n as f64 / c0)
            .sum::<f64>()
            / centred.len() as f64;
        tau += 2.0 * rho;
        if (m as f64) >= SOKAL_C * tau {
            break;
        }
    }
    Some(tau.max(1.0))
}

/// The split R-hat of one coordinate (each walker's kept chain cut in two halves, so a walker
/// still drifting counts as two chains that disagree): 1 at convergence, above 1.01 a sign
/// that the walkers have not mixed. `None` for too short or constant chains.
pub fn split_r_hat(series: &[Vec<f64>]) -> Option<f64> {
    let n = series.first()?.len() / 2;
    if n < 2 {
        return None;
    }
    let halves: Vec<&[f64]> = series
        .iter()
        .flat_map(|s| [&s[..n], &s[n..2 * n]])
        .collect();
    let m = halves.len() as f64;
    let means: Vec<f64> = halves
        .iter()
        .map(|h| h.iter().sum::<f64>() / n as f64)
        .collect();
    let grand = means.iter().sum::<f64>() / m;
    let between = n as f64 / (m - 1.0) * means.iter().map(|x| (x - grand).powi(2)).sum::<f64>();
    let within = halves
        .iter()
        .zip(&means)
        .map(|(h, mu)| h.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (n as f64 - 1.0))
        .sum::<f64>()
        / m;
    if within <= 0.0 {
        return None;
    }
    let var_plus = (n as f64 - 1.0) / n as f64 * within + between / n as f64;
    Some((var_plus / within).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A correlated 3-D normal: mean (1, -2, 0.5), covariance with a 0.9 correlation ridge
    /// between the first two coordinates and scales 0.1 to 10 (the moments are the
    /// parameters themselves, so the test has a closed-form answer).
    fn gaussian() -> (Vec<f64>, [[f64; 3]; 3]) {
        let mean = vec![1.0, -2.0, 0.5];
        let sd = [0.1, 0.5, 10.0];
        let rho01 = 0.9;
        let mut cov = [[0.0; 3]; 3];
        for i in 0..3 {
            cov[i][i] = sd[i] * sd[i];
        }
        cov[0][1] = rho01 * sd[0] * sd[1];
        cov[1][0] = cov[0][1];
        (mean, cov)
    }

    fn inverse3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        let mut inv = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let (a, b) = ((j + 1) % 3, (j + 2) % 3);
                let (c, e) = ((i + 1) % 3, (i + 2) % 3);
                inv[i][j] = (m[a][c] * m[b][e] - m[a][e] * m[b][c]) / det;
            }
        }
        inv
    }

    fn moments(chains: &Chains) -> (Vec<f64>, Vec<Vec<f64>>) {
        let all: Vec<&Vec<f64>> = chains.points.iter().flatten().collect();
        let n = all.len() as f64;
        let d = all[0].len();
        let mean: Vec<f64> = (0..d)
            .map(|i| all.iter().map(|p| p[i]).sum::<f64>() / n)
            .collect();
        let cov = (0..d)
            .map(|i| {
                (0..d)
                    .map(|j| {
                        all.iter()
                            .map(|p| (p[i] - mean[i]) * (p[j] - mean[j]))
                            .sum::<f64>()
                            / n
                    })
                    .collect()
            })
            .collect();
        (mean, cov)
    }

    #[test]
    fn a_correlated_normal_is_sampled_with_its_moments() {
        let (mean, cov) = gaussian();
        let precision = inverse3(cov);
        let density = |xs: &[Vec<f64>]| -> Vec<f64> {
            xs.iter()
                .map(|x| {
                    let r: Vec<f64> = (0..3).map(|i| x[i] - mean[i]).collect();
                    let mut q = 0.0;
                    for i in 0..3 {
                        for j in 0..3 {
                            q += r[i] * precision[i][j] * r[j];
                        }
                    }
                    -0.5 * q
                })
                .collect()
        };
        // Start in a small ball away from the mode: the burn-in must find it. (The walkers
        // must span the space: the stretch move never leaves their affine hull.)
        let mut rng = DesignRng::new(17);
        let walkers: Vec<Vec<f64>> = (0..16)
            .map(|_| (0..3).map(|_| 0.01 * (rng.unit_f64() - 0.5)).collect())
            .collect();
        let chains = sample(&density, walkers, 2_000, 4_000, 11);
        let (m, c) = moments(&chains);
        for i in 0..3 {
            let sd = cov[i][i].sqrt();
            // 64,000 correlated draws, autocorrelation time about 40 steps: about 1,600
            // effective draws, so the mean's standard error is sd / 40; allow 5 of them.
            assert!(
                (m[i] - mean[i]).abs() < 5.0 * sd / 40.0,
                "mean {i}: {} vs {}",
                m[i],
                mean[i]
            );
            assert!(
                (c[i][i].sqrt() / sd - 1.0).abs() < 0.1,
                "sd {i}: {} vs {sd}",
                c[i][i].sqrt()
            );
        }
        let rho = c[0][1] / (c[0][0] * c[1][1]).sqrt();
        assert!((rho - 0.9).abs() < 0.03, "correlation {rho}");
        assert!(
            chains.acceptance > 0.2 && chains.acceptance < 0.8,
            "{}",
            chains.acceptance
        );
        for i in 0..3 {
            let series = coordinate(&chains, i);
            let tau = autocorrelation_time(&series).unwrap();
            assert!(tau > 1.0 && tau < 200.0, "tau {tau}");
            let r = split_r_hat(&series).unwrap();
            assert!(r < 1.05, "R-hat {r}");
        }
    }

    #[test]
    fn a_bounded_uniform_is_sampled_flat() {
        // Uniform on [0, 2] x [10, 11]: mean (1, 10.5), variance (4/12, 1/12).
        let density = |xs: &[Vec<f64>]| -> Vec<f64> {
            xs.iter()
                .map(|x| {
                    let inside = (0.0..=2.0).contains(&x[0]) && (10.0..=11.0).contains(&x[1]);
                    if inside {
                        0.0
                    } else {
                        f64::NEG_INFINITY
                    }
                })
                .collect()
        };
        let mut rng = DesignRng::new(23);
        let walkers: Vec<Vec<f64>> = (0..10)
            .map(|_| vec![0.9 + 0.2 * rng.unit_f64(), 10.4 + 0.2 * rng.unit_f64()])
            .collect();
        let chains = sample(&density, walkers, 500, 3_000, 5);
        let (m, c) = moments(&chains);
        assert!(
            (m[0] - 1.0).abs() < 0.05 && (m[1] - 10.5).abs() < 0.025,
            "{m:?}"
        );
        assert!((c[0][0] / (4.0 / 12.0) - 1.0).abs() < 0.08, "{}", c[0][0]);
        assert!((c[1][1] / (1.0 / 12.0) - 1.0).abs() < 0.08, "{}", c[1][1]);
        assert!(chains
            .points
            .iter()
            .flatten()
            .all(|p| (0.0..=2.0).contains(&p[0])));
    }

    #[test]
    fn the_same_seed_gives_the_same_draws_and_another_seed_others() {
        let density = |xs: &[Vec<f64>]| -> Vec<f64> {
            xs.iter()
                .map(|x| -0.5 * x[0] * x[0] - 0.5 * x[1] * x[1])
                .collect()
        };
        let walkers: Vec<Vec<f64>> = (0..8)
            .map(|k| vec![k as f64 * 0.1, -(k as f64) * 0.1])
            .collect();
        let a = sample(&density, walkers.clone(), 10, 50, 1);
        let b = sample(&density, walkers.clone(), 10, 50, 1);
        let c = sample(&density, walkers, 10, 50, 2);
        assert_eq!(a, b);
        assert_ne!(a.points, c.points);
    }

    #[test]
    fn diagnostics_tell_independent_from_stuck_chains() {
        // Independent draws: tau about 1, R-hat about 1.
        let mut rng = DesignRng::new(3);
        let white: Vec<Vec<f64>> = (0..8)
            .map(|_| (0..2_000).map(|_| rng.unit_f64()).collect())
            .collect();
        let tau = autocorrelation_time(&white).unwrap();
        assert!(tau < 1.5, "{tau}");
        assert!((split_r_hat(&white).unwrap() - 1.0).abs() < 0.01);
        // Chains that sit at different values: R-hat far above 1.
        let stuck: Vec<Vec<f64>> = (0..8)
            .map(|k| (0..200).map(|t| k as f64 + 0.01 * (t % 3) as f64).collect())
            .collect();
        assert!(split_r_hat(&stuck).unwrap() > 2.0);
        // An AR(1) series with phi = 0.9: tau = (1 + phi) / (1 - phi) = 19.
        let mut rng = DesignRng::new(9);
        let ar: Vec<Vec<f64>> = (0..16)
            .map(|_| {
                let mut v = 0.0;
                (0..20_000)
                    .map(|_| {
                        v = 0.9 * v + (rng.unit_f64() - 0.5);
                        v
                    })
                    .collect()
            })
            .collect();
        let tau = autocorrelation_time(&ar).unwrap();
        assert!((tau - 19.0).abs() < 2.0, "AR(1) tau {tau}");
    }
}
