//! Parameter distributions: map a unit-hypercube coordinate u to a parameter value by the
//! inverse CDF (quantile), as SALib's `scale_samples` and Dakota's `*_uncertain` variables do.
//!
//! Names and parametrisations follow SALib (`problem["dists"]`, with the bounds list in
//! SALib's order), with Dakota's names in the docs:
//!
//! | SALib       | Dakota                  | parameters                                   |
//! |-------------|-------------------------|----------------------------------------------|
//! | `unif`      | `uniform_uncertain`     | lower, upper                                 |
//! | `norm`      | `normal_uncertain`      | mean, std                                    |
//! | `lognorm`   | `lognormal_uncertain` (lambdas, zetas) | mu, sigma of ln X             |
//! | `logunif`   | `loguniform_uncertain`  | lower, upper (0 < lower < upper)             |
//! | `truncnorm` | `normal_uncertain` with bounds | lower, upper, mean, std               |
//!
//! The standard normal quantile is hand-written (Wichura's AS241, below) because `rand_distr`
//! only samples and has no inverse CDF, and `statrs` would pull in a second `nalgebra`. All
//! transcendental functions come from the pure-Rust `libm` crate rather than the platform's C
//! library, so scaled designs are bit-identical on every machine.

use super::DesignError;

/// A parameter distribution, addressed through its quantile function.
///
/// Build it with the validating constructors ([`Distribution::uniform`], ...) or
/// [`Distribution::from_salib`]; [`Distribution::quantile`] re-validates, so a value built
/// directly from the variants cannot produce nonsense silently either.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// Uniform on [lower, upper] (SALib `unif`).
    Uniform {
        /// Lower bound.
        lower: f64,
        /// Upper bound, > lower.
        upper: f64,
    },
    /// Normal with the given mean and standard deviation (SALib `norm`).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation, > 0.
        std_dev: f64,
    },
    /// Lognormal: ln X is normal with mean `mu` and standard deviation `sigma` (SALib
    /// `lognorm`, Dakota's lambda and zeta). These are not the mean and std of X itself.
    LogNormal {
        /// Mean of ln X.
        mu: f64,
        /// Standard deviation of ln X, > 0.
        sigma: f64,
    },
    /// Log-uniform (reciprocal): ln X uniform on [ln lower, ln upper] (SALib `logunif`).
    LogUniform {
        /// Lower bound, > 0.
        lower: f64,
        /// Upper bound, > lower.
        upper: f64,
    },
    /// Normal(mean, std_dev) restricted to [lower, upper] (SALib `truncnorm`).
    TruncatedNormal {
        /// Mean of the untruncated normal.
        mean: f64,
        /// Standard deviation of the untruncated normal, > 0.
        std_dev: f64,
        /// Lower truncation bound.
        lower: f64,
        /// Upper truncation bound, > lower.
        upper: f64,
    },
}

impl Distribution {
    /// Uniform on [lower, upper].
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] unless both are finite and lower < upper.
    pub fn uniform(lower: f64, upper: f64) -> Result<Self, DesignError> {
        let distribution = Self::Uniform { lower, upper };
        distribution.validate()?;
        Ok(distribution)
    }

    /// Normal(mean, std_dev).
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] unless both are finite and std_dev > 0.
    pub fn normal(mean: f64, std_dev: f64) -> Result<Self, DesignError> {
        let distribution = Self::Normal { mean, std_dev };
        distribution.validate()?;
        Ok(distribution)
    }

    /// Lognormal with ln X ~ Normal(mu, sigma).
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] unless both are finite and sigma > 0.
    pub fn lognormal(mu: f64, sigma: f64) -> Result<Self, DesignError> {
        let distribution = Self::LogNormal { mu, sigma };
        distribution.validate()?;
        Ok(distribution)
    }

    /// Log-uniform on [lower, upper].
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] unless both are finite and 0 < lower < upper.
    pub fn loguniform(lower: f64, upper: f64) -> Result<Self, DesignError> {
        let distribution = Self::LogUniform { lower, upper };
        distribution.validate()?;
        Ok(distribution)
    }

    /// Normal(mean, std_dev) truncated to [lower, upper].
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] unless all are finite, std_dev > 0, lower < upper,
    /// and the interval holds a representable share of the normal's mass (it fails for an
    /// interval more than ~37 standard deviations into a tail).
    pub fn truncated_normal(
        mean: f64,
        std_dev: f64,
        lower: f64,
        upper: f64,
    ) -> Result<Self, DesignError> {
        let distribution = Self::TruncatedNormal {
            mean,
            std_dev,
            lower,
            upper,
        };
        distribution.validate()?;
        Ok(distribution)
    }

    /// Builds a distribution from SALib's problem-dict spelling: `dist` as in
    /// `problem["dists"]` and `bounds` as in `problem["bounds"]` for that parameter:
    /// `unif` [lower, upper], `norm` [mean, std], `lognorm` [mu, sigma],
    /// `logunif` [lower, upper], `truncnorm` [lower, upper, mean, std].
    ///
    /// # Errors
    /// [`DesignError::UnknownDistribution`], [`DesignError::InvalidDistribution`] (wrong number
    /// of bounds or invalid values).
    pub fn from_salib(dist: &str, bounds: &[f64]) -> Result<Self, DesignError> {
        let expect = |count: usize, name: &'static str, layout: &str| {
            if bounds.len() == count {
                Ok(())
            } else {
                Err(DesignError::InvalidDistribution {
                    distribution: name,
                    reason: format!(
                        "SALib bounds for {name} are {layout} ({count} values), got {} values",
                        bounds.len()
                    ),
                })
            }
        };
        match dist {
            "unif" => {
                expect(2, "unif", "[lower, upper]")?;
                Self::uniform(bounds[0], bounds[1])
            }
            "norm" => {
                expect(2, "norm", "[mean, std]")?;
                Self::normal(bounds[0], bounds[1])
            }
            "lognorm" => {
                expect(2, "lognorm", "[mu, sigma] of ln X")?;
                Self::lognormal(bounds[0], bounds[1])
            }
            "logunif" => {
                expect(2, "logunif", "[lower, upper]")?;
                Self::loguniform(bounds[0], bounds[1])
            }
            "truncnorm" => {
                expect(4, "truncnorm", "[lower, upper, mean, std]")?;
                Self::truncated_normal(bounds[2], bounds[3], bounds[0], bounds[1])
            }
            other => Err(DesignError::UnknownDistribution {
                name: other.to_string(),
            }),
        }
    }

    /// SALib's name for this distribution (`"unif"`, `"norm"`, ...).
    pub fn salib_name(&self) -> &'static str {
        match self {
            Self::Uniform { .. } => "unif",
            Self::Normal { .. } => "norm",
            Self::LogNormal { .. } => "lognorm",
            Self::LogUniform { .. } => "logunif",
            Self::TruncatedNormal { .. } => "truncnorm",
        }
    }

    /// Checks the parameters (finite, positive scale, ordered bounds).
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] naming the offending parameter.
    pub fn validate(&self) -> Result<(), DesignError> {
        let name = self.salib_name();
        let fail = |reason: String| {
            Err(DesignError::InvalidDistribution {
                distribution: name,
                reason,
            })
        };
        let finite = |label: &str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                fail(format!("{label} must be finite (got {value})"))
            }
        };
        let positive = |label: &str, value: f64| {
            if value > 0.0 {
                Ok(())
            } else {
                fail(format!("{label} must be > 0 (got {value})"))
            }
        };
        let ordered = |lower: f64, upper: f64| {
            if lower < upper {
                Ok(())
            } else {
                fail(format!("lower bound {lower} must be < upper bound {upper}"))
            }
        };
        match *self {
            Self::Uniform { lower, upper } => {
                finite("lower bound", lower)?;
                finite("upper bound", upper)?;
                ordered(lower, upper)
            }
            Self::Normal { mean, std_dev } => {
                finite("mean", mean)?;
                finite("standard deviation", std_dev)?;
                positive("standard deviation", std_dev)
            }
            Self::LogNormal { mu, sigma } => {
                finite("mu (mean of ln X)", mu)?;
                finite("sigma (std of ln X)", sigma)?;
                positive("sigma (std of ln X)", sigma)
            }
            Self::LogUniform { lower, upper } => {
                finite("lower bound", lower)?;
                finite("upper bound", upper)?;
                positive("lower bound", lower)?;
                ordered(lower, upper)
            }
            Self::TruncatedNormal {
                mean,
                std_dev,
                lower,
                upper,
            } => {
                finite("mean", mean)?;
                finite("standard deviation", std_dev)?;
                finite("lower bound", lower)?;
                finite("upper bound", upper)?;
                positive("standard deviation", std_dev)?;
                ordered(lower, upper)?;
                let (alpha, beta) = ((lower - mean) / std_dev, (upper - mean) / std_dev);
                if truncated_mass(alpha, beta) > 0.0 {
                    Ok(())
                } else {
                    fail(format!(
                        "[{lower}, {upper}] lies {:.1} standard deviations from the mean, too \
                         far in the tail for double precision",
                        alpha.abs().min(beta.abs())
                    ))
                }
            }
        }
    }

    /// The parameter value at probability `u` (the inverse CDF).
    ///
    /// Domain: 0 <= u <= 1 for the bounded distributions (uniform, log-uniform, truncated
    /// normal; u = 0 and u = 1 give the bounds), 0 < u < 1 for the normal, 0 <= u < 1 for the
    /// lognormal (u = 0 gives 0). Morris designs contain 0 and 1 exactly, so they can only be
    /// scaled to bounded distributions.
    ///
    /// # Errors
    /// [`DesignError::InvalidDistribution`] for invalid parameters,
    /// [`DesignError::ProbabilityOutOfRange`] for u outside the domain (or NaN).
    pub fn quantile(&self, u: f64) -> Result<f64, DesignError> {
        self.validate()?;
        let out_of_range = |domain: &'static str| DesignError::ProbabilityOutOfRange {
            u,
            distribution: self.salib_name(),
            domain,
        };
        match *self {
            Self::Uniform { lower, upper } => {
                if !(0.0..=1.0).contains(&u) {
                    return Err(out_of_range("0 <= u <= 1"));
                }
                // SALib's formula: u * (upper - lower) + lower.
                Ok((u * (upper - lower) + lower).clamp(lower, upper))
            }
            Self::Normal { mean, std_dev } => {
                if !(u > 0.0 && u < 1.0) {
                    return Err(out_of_range("0 < u < 1"));
                }
                // scipy.stats.norm.ppf: loc + scale * ndtri(u).
                Ok(mean + std_dev * normal_quantile(u))
            }
            Self::LogNormal { mu, sigma } => {
                if !(0.0..1.0).contains(&u) {
                    return Err(out_of_range("0 <= u < 1"));
                }
                if u == 0.0 {
                    return Ok(0.0);
                }
                // SALib: exp(norm.ppf(u, loc=mu, scale=sigma)).
                Ok(libm::exp(mu + sigma * normal_quantile(u)))
            }
            Self::LogUniform { lower, upper } => {
                if !(0.0..=1.0).contains(&u) {
                    return Err(out_of_range("0 <= u <= 1"));
                }
                // The endpoints are returned exactly (exp(ln a) can be an ulp off a).
                if u == 0.0 {
                    return Ok(lower);
                }
                if u == 1.0 {
                    return Ok(upper);
                }
                // scipy.stats.loguniform (reciprocal) ppf: exp(ln a + u (ln b - ln a)).
                let log_lower = libm::log(lower);
                let value = libm::exp(log_lower + u * (libm::log(upper) - log_lower));
                Ok(value.clamp(lower, upper))
            }
            Self::TruncatedNormal {
                mean,
                std_dev,
                lower,
                upper,
            } => {
                if !(0.0..=1.0).contains(&u) {
                    return Err(out_of_range("0 <= u <= 1"));
                }
                let (alpha, beta) = ((lower - mean) / std_dev, (upper - mean) / std_dev);
                let z = truncated_standard_normal_quantile(u, alpha, beta);
                Ok((mean + std_dev * z).clamp(lower, upper))
            }
        }
    }
}

/// Maps unit-hypercube points to parameter values column by column, like SALib's
/// `scale_samples(samples, problem)`: column i goes through `distributions[i].quantile`.
///
/// # Errors
/// [`DesignError::ShapeMismatch`] if a row's length differs from `distributions.len()`, and the
/// errors of [`Distribution::quantile`] (with the offending coordinate).
pub fn scale_samples(
    points: &[Vec<f64>],
    distributions: &[Distribution],
) -> Result<Vec<Vec<f64>>, DesignError> {
    for distribution in distributions {
        distribution.validate()?;
    }
    points
        .iter()
        .enumerate()
        .map(|(row, point)| {
            if point.len() != distributions.len() {
                return Err(DesignError::ShapeMismatch {
                    what: format!(
                        "row {row} has {} coordinates but {} distributions were given",
                        point.len(),
                        distributions.len()
                    ),
                });
            }
            point
                .iter()
                .zip(distributions)
                .map(|(&u, distribution)| distribution.quantile(u))
                .collect()
        })
        .collect()
}

/// Standard normal CDF Phi(x) = erfc(-x / sqrt 2) / 2, accurate in both tails because `libm`'s
/// `erfc` (from FreeBSD's msun) keeps relative accuracy for large arguments.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Standard normal quantile Phi^-1(p) by Wichura's algorithm AS241 (PPND16), "The percentage
/// points of the normal distribution", Applied Statistics 37(3), 477-484, 1988: rational
/// approximations in three regions, relative accuracy about 1e-16.
///
/// Returns -inf for p = 0, +inf for p = 1 and NaN outside [0, 1], like scipy's `ndtri`
/// (the [`Distribution`] methods turn those cases into errors).
#[allow(
    clippy::excessive_precision,
    reason = "AS241's coefficients are kept digit for digit as published, to check the transcription"
)]
pub fn normal_quantile(p: f64) -> f64 {
    if p.is_nan() || !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    const SPLIT1: f64 = 0.425;
    const SPLIT2: f64 = 5.0;
    const CONST1: f64 = 0.180625;
    const CONST2: f64 = 1.6;
    // Coefficients for p close to 1/2, |p - 1/2| <= 0.425 (AS241's A and B), lowest order first.
    const A: [f64; 8] = [
        3.387_132_872_796_366_608_0,
        1.331_416_678_917_843_774_5e2,
        1.971_590_950_306_551_442_7e3,
        1.373_169_376_550_946_112_5e4,
        4.592_195_393_154_987_145_7e4,
        6.726_577_092_700_870_085_3e4,
        3.343_057_558_358_812_810_5e4,
        2.509_080_928_730_122_672_7e3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.231_333_070_160_091_125_2e1,
        6.871_870_074_920_579_083_0e2,
        5.394_196_021_424_751_107_7e3,
        2.121_379_430_158_659_586_7e4,
        3.930_789_580_009_271_061_0e4,
        2.872_908_573_572_194_267_4e4,
        5.226_495_278_852_854_561_0e3,
    ];
    // Coefficients for sqrt(-ln min(p, 1-p)) <= 5 (AS241's C and D).
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_90,
        5.769_497_221_460_691_405_50,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        2.417_807_251_774_506_117_70e-1,
        2.272_384_498_926_918_458_33e-2,
        7.745_450_142_783_414_076_40e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_40,
        6.897_673_349_851_000_045_50e-1,
        1.481_039_764_274_800_745_90e-1,
        1.519_866_656_361_645_719_66e-2,
        5.475_938_084_995_344_946_00e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    // Coefficients for the far tails, sqrt(-ln min(p, 1-p)) > 5 (AS241's E and F).
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_20,
        5.463_784_911_164_114_369_90,
        1.784_826_539_917_291_335_80,
        2.965_605_718_285_048_912_30e-1,
        2.653_218_952_657_612_309_30e-2,
        1.242_660_947_388_078_438_60e-3,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.998_322_065_558_879_376_90e-1,
        1.369_298_809_227_358_053_10e-1,
        1.487_536_129_085_061_485_25e-2,
        7.868_691_311_456_132_591_00e-4,
        1.846_318_317_510_054_681_80e-5,
        1.421_511_758_316_445_888_70e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    // Horner evaluation, highest coefficient first, as in the Fortran original.
    let polynomial = |coefficients: &[f64; 8], x: f64| {
        coefficients
            .iter()
            .rev()
            .fold(0.0, |acc, &coefficient| acc * x + coefficient)
    };

    let q = p - 0.5;
    if q.abs() <= SPLIT1 {
        let r = CONST1 - q * q;
        return q * polynomial(&A, r) / polynomial(&B, r);
    }
    // 1 - p is exact for p >= 1/2 (Sterbenz), so the upper tail loses nothing here.
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = libm::sqrt(-libm::log(tail));
    let magnitude = if r <= SPLIT2 {
        let r = r - CONST2;
        polynomial(&C, r) / polynomial(&D, r)
    } else {
        let r = r - SPLIT2;
        polynomial(&E, r) / polynomial(&F, r)
    };
    if q < 0.0 {
        -magnitude
    } else {
        magnitude
    }
}

/// Probability mass of the standard normal on [alpha, beta], computed in the tail where it is
/// accurate (upper-tail survival functions when alpha >= 0).
fn truncated_mass(alpha: f64, beta: f64) -> f64 {
    if alpha >= 0.0 {
        normal_cdf(-alpha) - normal_cdf(-beta)
    } else {
        normal_cdf(beta) - normal_cdf(alpha)
    }
}

/// Quantile of the standard normal truncated to [alpha, beta]:
/// Phi^-1(Phi(alpha) + u (Phi(beta) - Phi(alpha))). When the interval lies in the upper tail the
/// mirrored form -Phi^-1(Phi(-beta) + (1 - u) (Phi(-alpha) - Phi(-beta))) is used instead, so that
/// the probabilities stay small and accurate (scipy's `truncnorm._ppf` splits the same way).
fn truncated_standard_normal_quantile(u: f64, alpha: f64, beta: f64) -> f64 {
    if alpha >= 0.0 {
        let (low, high) = (normal_cdf(-beta), normal_cdf(-alpha));
        -normal_quantile(low + (1.0 - u) * (high - low))
    } else {
        let (low, high) = (normal_cdf(alpha), normal_cdf(beta));
        normal_quantile(low + u * (high - low))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_relative(got: f64, want: f64, tolerance: f64) {
        let error = ((got - want) / want).abs();
        assert!(
            error <= tolerance,
            "got {got:e}, want {want:e}, relative error {error:e}"
        );
    }

    /// Known quantiles to 1e-14 relative, covering the three AS241 regions and both tails.
    /// Reference values: mpmath `sqrt(2) * erfinv(2p - 1)` at 700 digits for the double nearest
    /// to each p, rounded to the nearest double (scipy.special.ndtri agrees to < 2e-16). The
    /// textbook Phi^-1(0.975) = 1.959963984540054 and Phi^-1(1e-10) = -6.361340902404056 are
    /// the same numbers to 16 digits.
    #[test]
    fn normal_quantile_matches_known_values() {
        let cases = [
            (0.975, 1.959_963_984_540_053_8),
            (0.025, -1.959_963_984_540_054_3),
            (1e-10, -6.361_340_902_404_057),
            (1.0 - 1e-10, 6.361_340_889_697_422),
            (0.6, 0.253_347_103_135_799_7),
            (0.9, 1.281_551_565_544_600_6),
            (1e-300, -37.047_096_299_361_2),
            (0.5 + 1e-9, 2.506_628_203_738_711_5e-9),
        ];
        for (p, want) in cases {
            assert_relative(normal_quantile(p), want, 1e-14);
        }
        assert_eq!(normal_quantile(0.5), 0.0);
        assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_quantile(1.0), f64::INFINITY);
        assert!(normal_quantile(1.5).is_nan() && normal_quantile(f64::NAN).is_nan());
    }

    /// Round trip Phi(Phi^-1(p)) = p across all three AS241 regions, down to p = 1e-300
    /// (libm's erfc is accurate to about 1 ulp).
    #[test]
    fn normal_quantile_inverts_the_cdf() {
        // Relative error in p is amplified by |d ln Phi / d ln x| ~ 1 + x^2 in the tails, so the
        // tolerance scales with it (at p = 1e-300, x = -37: 1.4e-12).
        let mut p = 1e-300;
        while p < 1.0 {
            let x = normal_quantile(p);
            assert_relative(normal_cdf(x), p, (1.0 + x * x) * 1e-15);
            p *= 1.7;
        }
        for k in 1..1000 {
            let p = k as f64 / 1000.0;
            let x = normal_quantile(p);
            assert_relative(normal_cdf(x), p, (1.0 + x * x) * 1e-15);
        }
    }

    /// Known values: uniform is SALib's u*(hi-lo)+lo; norm = mean + std*1.959963984540054 at
    /// 0.975; lognorm = exp(mu + sigma z); logunif at 1/2 is the geometric mean sqrt(lo*hi).
    #[test]
    fn quantiles_of_each_family() {
        let uniform = Distribution::uniform(2.0, 6.0).unwrap();
        assert_eq!(uniform.quantile(0.25).unwrap(), 3.0);
        assert_eq!(uniform.quantile(0.0).unwrap(), 2.0);
        assert_eq!(uniform.quantile(1.0).unwrap(), 6.0);

        let normal = Distribution::normal(10.0, 2.0).unwrap();
        assert_relative(
            normal.quantile(0.975).unwrap(),
            10.0 + 2.0 * 1.959_963_984_540_054,
            1e-15,
        );
        assert_eq!(normal.quantile(0.5).unwrap(), 10.0);

        let lognormal = Distribution::lognormal(1.0, 0.5).unwrap();
        assert_relative(lognormal.quantile(0.5).unwrap(), std::f64::consts::E, 1e-15);
        assert_relative(
            lognormal.quantile(0.975).unwrap(),
            (1.0 + 0.5 * 1.959_963_984_540_054_f64).exp(),
            1e-14,
        );
        assert_eq!(lognormal.quantile(0.0).unwrap(), 0.0);

        let loguniform = Distribution::loguniform(1e-3, 10.0).unwrap();
        assert_relative(
            loguniform.quantile(0.5).unwrap(),
            (1e-3_f64 * 10.0).sqrt(),
            1e-14,
        );
        assert_relative(loguniform.quantile(0.25).unwrap(), 1e-2, 1e-13);
        assert_eq!(loguniform.quantile(0.0).unwrap(), 1e-3);
        assert_eq!(loguniform.quantile(1.0).unwrap(), 10.0);
    }

    /// Truncated normal: symmetric truncation keeps the median at the mean; the bounds are hit
    /// at u = 0, 1; against scipy.stats.truncnorm.ppf for a one-sided and an upper-tail interval
    /// (SciPy 1.17 values).
    #[test]
    fn truncated_normal_quantiles() {
        let symmetric = Distribution::truncated_normal(5.0, 2.0, 3.0, 7.0).unwrap();
        assert_relative(symmetric.quantile(0.5).unwrap(), 5.0, 1e-15);
        assert_eq!(symmetric.quantile(0.0).unwrap(), 3.0);
        assert_eq!(symmetric.quantile(1.0).unwrap(), 7.0);

        // truncnorm.ppf(0.3, a=-1, b=2) with loc=0, scale=1.
        let left = Distribution::truncated_normal(0.0, 1.0, -1.0, 2.0).unwrap();
        assert_relative(left.quantile(0.3).unwrap(), SCIPY_TRUNCNORM_LEFT, 1e-13);
        // truncnorm.ppf(0.7, a=3, b=4) with loc=0, scale=1: deep upper tail.
        let right = Distribution::truncated_normal(0.0, 1.0, 3.0, 4.0).unwrap();
        assert_relative(right.quantile(0.7).unwrap(), SCIPY_TRUNCNORM_RIGHT, 1e-13);
        // Far lower tail, mirrored case of the above: -(truncnorm.ppf(0.3, 3, 4)).
        let far_left = Distribution::truncated_normal(0.0, 1.0, -4.0, -3.0).unwrap();
        assert_relative(
            far_left.quantile(0.3).unwrap(),
            -SCIPY_TRUNCNORM_RIGHT,
            1e-13,
        );
    }
    /// scipy.stats.truncnorm.ppf(0.3, -1, 2); mpmath at 50 digits gives -0.24240381788922682623.
    const SCIPY_TRUNCNORM_LEFT: f64 = -0.242_403_817_889_226_9;
    /// scipy.stats.truncnorm.ppf(0.7, 3, 4); mpmath at 50 digits gives 3.3345815213037898889.
    const SCIPY_TRUNCNORM_RIGHT: f64 = 3.334_581_521_303_79;

    #[test]
    fn invalid_parameters_are_errors() {
        assert!(Distribution::uniform(1.0, 1.0).is_err());
        assert!(Distribution::uniform(2.0, 1.0).is_err());
        assert!(Distribution::uniform(f64::NAN, 1.0).is_err());
        assert!(Distribution::normal(0.0, 0.0).is_err());
        assert!(Distribution::normal(0.0, -1.0).is_err());
        assert!(Distribution::normal(f64::INFINITY, 1.0).is_err());
        assert!(Distribution::lognormal(0.0, 0.0).is_err());
        assert!(Distribution::loguniform(0.0, 1.0).is_err());
        assert!(Distribution::loguniform(-1.0, 1.0).is_err());
        assert!(Distribution::loguniform(2.0, 1.0).is_err());
        assert!(Distribution::truncated_normal(0.0, 1.0, 1.0, 0.0).is_err());
        assert!(Distribution::truncated_normal(0.0, 1.0, 50.0, 51.0).is_err());
        let message = Distribution::normal(0.0, -1.0).unwrap_err().to_string();
        assert!(
            message.contains("norm") && message.contains("> 0"),
            "{message}"
        );
        // Built directly, bypassing the constructor: quantile still refuses.
        assert!(Distribution::Normal {
            mean: 0.0,
            std_dev: -1.0
        }
        .quantile(0.5)
        .is_err());
    }

    #[test]
    fn out_of_domain_probabilities_are_errors() {
        let normal = Distribution::normal(0.0, 1.0).unwrap();
        for u in [0.0, 1.0, -0.1, 1.1, f64::NAN] {
            assert!(normal.quantile(u).is_err(), "u = {u}");
        }
        let uniform = Distribution::uniform(0.0, 1.0).unwrap();
        assert!(uniform.quantile(1.0 + 1e-12).is_err());
        assert!(uniform.quantile(f64::NAN).is_err());
        assert!(Distribution::lognormal(0.0, 1.0)
            .unwrap()
            .quantile(1.0)
            .is_err());
    }

    /// SALib's problem-dict spellings, including truncnorm's [lower, upper, mean, std] order.
    #[test]
    fn from_salib_names_and_bounds() {
        assert_eq!(
            Distribution::from_salib("unif", &[0.0, 2.0]).unwrap(),
            Distribution::Uniform {
                lower: 0.0,
                upper: 2.0
            }
        );
        assert_eq!(
            Distribution::from_salib("truncnorm", &[0.0, 10.0, 4.0, 2.0]).unwrap(),
            Distribution::TruncatedNormal {
                mean: 4.0,
                std_dev: 2.0,
                lower: 0.0,
                upper: 10.0
            }
        );
        assert_eq!(
            Distribution::from_salib("lognorm", &[0.0, 1.0])
                .unwrap()
                .salib_name(),
            "lognorm"
        );
        assert!(matches!(
            Distribution::from_salib("triang", &[0.0, 1.0, 0.5]),
            Err(DesignError::UnknownDistribution { .. })
        ));
        assert!(Distribution::from_salib("norm", &[0.0]).is_err());
    }

    #[test]
    fn scale_samples_maps_columns() {
        let distributions = [
            Distribution::uniform(-1.0, 1.0).unwrap(),
            Distribution::normal(3.0, 1.0).unwrap(),
        ];
        let scaled = scale_samples(&[vec![0.5, 0.5], vec![0.75, 0.975]], &distributions).unwrap();
        assert_eq!(scaled[0], vec![0.0, 3.0]);
        assert_eq!(scaled[1][0], 0.5);
        assert_relative(scaled[1][1], 3.0 + 1.959_963_984_540_054, 1e-15);
        assert!(matches!(
            scale_samples(&[vec![0.5]], &distributions),
            Err(DesignError::ShapeMismatch { .. })
        ));
        assert!(scale_samples(&[vec![0.5, 0.0]], &distributions).is_err());
    }
}
