//! The Ishigami test function and its analytic Sobol' indices, the standard benchmark for
//! variance-based sensitivity analysis (Ishigami & Homma 1990, "An importance quantification
//! technique in uncertainty analysis for computer models", ISUMA '90; SALib's
//! `SALib.test_functions.Ishigami`).
//!
//! f(x) = sin x1 + a sin^2 x2 + b x3^4 sin x1, with x1, x2, x3 independent and uniform on
//! [-pi, pi]. x3 acts only through its interaction with x1, so S1_3 = 0 while ST_3 > 0.

use std::f64::consts::PI;

/// SALib's default `a` (7), used throughout the sensitivity-analysis literature.
pub const ISHIGAMI_A: f64 = 7.0;

/// SALib's default `b` (0.1).
pub const ISHIGAMI_B: f64 = 0.1;

/// f(x1, x2, x3) = sin x1 + a sin^2 x2 + b x3^4 sin x1, for inputs in [-pi, pi].
pub fn ishigami(x1: f64, x2: f64, x3: f64, a: f64, b: f64) -> f64 {
    let sin_x1 = libm::sin(x1);
    let sin_x2 = libm::sin(x2);
    // Explicit products rather than `powi`, whose rounding Rust leaves platform-dependent.
    let x3_squared = x3 * x3;
    sin_x1 + a * sin_x2 * sin_x2 + b * (x3_squared * x3_squared) * sin_x1
}

/// The Ishigami function of a unit-hypercube point `u` (first three coordinates), each mapped
/// linearly to [-pi, pi], so that designs from [`crate`] can be fed to it directly.
/// Missing coordinates are taken as 0.5 (the centre, x = 0).
pub fn ishigami_unit(u: &[f64], a: f64, b: f64) -> f64 {
    let scale = |i: usize| -PI + 2.0 * PI * u.get(i).copied().unwrap_or(0.5);
    ishigami(scale(0), scale(1), scale(2), a, b)
}

/// [`ishigami_unit`] with the standard a = 7, b = 0.1 at every row of a design: the outputs
/// the estimators' tests check against [`analytic_indices`].
pub fn ishigami_rows(rows: &[Vec<f64>]) -> Vec<f64> {
    rows.iter()
        .map(|u| ishigami_unit(u, ISHIGAMI_A, ISHIGAMI_B))
        .collect()
}

/// Total variance of the Ishigami function:
/// V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2 (Ishigami & Homma 1990; Saltelli et al. 2008,
/// "Global Sensitivity Analysis. The Primer", sec. 4.5, Sobol' & Levitan 1999).
pub fn analytic_variance(a: f64, b: f64) -> f64 {
    let pi4 = pi_to_the_fourth();
    a * a / 8.0 + b * pi4 / 5.0 + b * b * pi4 * pi4 / 18.0 + 0.5
}

/// Analytic (S1, ST) of x1, x2, x3 from the partial variances
/// V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0, V13 = b^2 pi^8 (1/18 - 1/50) = 8 b^2 pi^8/225,
/// so S1 = (V1, V2, 0)/V and ST = (V1 + V13, V2, V13)/V. For a = 7, b = 0.1:
/// S1 = (0.3139, 0.4424, 0), ST = (0.5576, 0.4424, 0.2437).
pub fn analytic_indices(a: f64, b: f64) -> [(f64, f64); 3] {
    let pi4 = pi_to_the_fourth();
    let variance = analytic_variance(a, b);
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0) * (1.0 + b * pi4 / 5.0);
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * pi4 * pi4 / 225.0;
    [
        (v1 / variance, (v1 + v13) / variance),
        (v2 / variance, v2 / variance),
        (0.0, v13 / variance),
    ]
}

/// pi^4 by explicit multiplication (reproducible, unlike `powi`).
fn pi_to_the_fourth() -> f64 {
    let pi_squared = PI * PI;
    pi_squared * pi_squared
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published values for a = 7, b = 0.1 (Saltelli et al. 2008, The Primer, Table 4.1 /
    /// SALib's Ishigami test): S1 = 0.3139, 0.4424, 0; ST = 0.5576, 0.4424, 0.2437; V = 13.8446.
    #[test]
    fn analytic_indices_match_literature() {
        let [(s1_1, st_1), (s1_2, st_2), (s1_3, st_3)] = analytic_indices(ISHIGAMI_A, ISHIGAMI_B);
        let close = |got: f64, want: f64| (got - want).abs() < 5e-5;
        assert!(close(s1_1, 0.3139) && close(s1_2, 0.4424) && s1_3 == 0.0);
        assert!(close(st_1, 0.5576) && close(st_2, 0.4424) && close(st_3, 0.2437));
        assert!((analytic_variance(ISHIGAMI_A, ISHIGAMI_B) - 13.8446).abs() < 5e-4);
    }

    /// Point values: f(0, 0, 0) = 0; f(pi/2, pi/2, 1) = 1 + a + b; f(pi/2, 0, pi) = 1 + b pi^4.
    #[test]
    fn function_values() {
        let (a, b) = (ISHIGAMI_A, ISHIGAMI_B);
        assert_eq!(ishigami(0.0, 0.0, 0.0, a, b), 0.0);
        assert!((ishigami(PI / 2.0, PI / 2.0, 1.0, a, b) - (1.0 + a + b)).abs() < 1e-14);
        assert!((ishigami(PI / 2.0, 0.0, PI, a, b) - (1.0 + b * PI.powi(4))).abs() < 1e-12);
        assert_eq!(
            ishigami_unit(&[0.75, 0.75, 0.5], a, b),
            ishigami(PI / 2.0, PI / 2.0, 0.0, a, b)
        );
    }

    /// The analytic variance agrees with a brute-force Monte Carlo estimate (sd of the
    /// variance estimate at n = 200000 is ~0.03; tolerance 0.2).
    #[test]
    fn analytic_variance_matches_monte_carlo() {
        let points = crate::random(200_000, 3, 1).unwrap();
        let y = ishigami_rows(&points);
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let variance = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64;
        assert!(
            (variance - analytic_variance(ISHIGAMI_A, ISHIGAMI_B)).abs() < 0.2,
            "{variance}"
        );
        assert!(
            (mean - ISHIGAMI_A / 2.0).abs() < 0.05,
            "E f = a/2, got {mean}"
        );
    }
}
