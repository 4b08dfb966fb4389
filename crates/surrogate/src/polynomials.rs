//! Orthonormal polynomial families of the standard input distributions ("germs") of a
//! polynomial chaos expansion: Legendre for the uniform distribution on [-1, 1], Hermite for
//! the standard normal, and the discrete Chebyshev (Gram) polynomials of a discrete uniform
//! distribution on {0, 1, ..., levels - 1} (a categorical input).
//!
//! Every family is evaluated by its orthonormal three-term recurrence
//! x psi_n = b_{n+1} psi_{n+1} + a_n psi_n + b_n psi_{n-1} (Gautschi 2004, "Orthogonal
//! Polynomials: Computation and Approximation", sec. 1.3 and Table 1.1), which never forms the
//! large, cancelling monomial coefficients of the textbook formulas, so degree 30 is as
//! accurate as degree 3. Orthonormal means E[psi_m(X) psi_n(X)] = delta_mn for X of the
//! family's distribution (not the weight-function normalisation of Abramowitz & Stegun).

/// An orthonormal polynomial family, with the distribution of its germ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// Legendre, orthonormal for the uniform distribution on [-1, 1]:
    /// psi_n = sqrt(2n + 1) P_n (psi_1 = sqrt(3) x, psi_2 = sqrt(5) (3x^2 - 1) / 2).
    Legendre,
    /// Probabilists' Hermite, orthonormal for the standard normal distribution:
    /// psi_n = He_n / sqrt(n!) (psi_1 = x, psi_2 = (x^2 - 1) / sqrt(2)).
    Hermite,
    /// Discrete Chebyshev (Gram) polynomials, orthonormal for the uniform distribution on the
    /// `levels` integers {0, ..., levels - 1}; degrees 0 to levels - 1 span every function of
    /// the level, so a categorical input needs no more.
    DiscreteUniform {
        /// Number of levels (at least 1).
        levels: usize,
    },
}

impl Family {
    /// The highest degree the family has (levels - 1 for a discrete uniform, none otherwise).
    pub fn max_degree(&self) -> Option<usize> {
        match self {
            Family::DiscreteUniform { levels } => Some(levels.saturating_sub(1)),
            _ => None,
        }
    }

    /// The recurrence coefficients (a_n, b_n) of the orthonormal polynomials: a_n the centre,
    /// b_n = sqrt(beta_n) the off-diagonal of the Jacobi matrix (Gautschi 2004, Table 1.1):
    /// Legendre beta_n = n^2 / (4n^2 - 1); Hermite beta_n = n; discrete Chebyshev on N points
    /// a_n = (N - 1) / 2, beta_n = n^2 (N^2 - n^2) / (4 (4n^2 - 1)).
    pub fn recurrence(&self, n: usize) -> (f64, f64) {
        let k = n as f64;
        match self {
            Family::Legendre => (
                0.0,
                if n == 0 {
                    0.0
                } else {
                    k / (4.0 * k * k - 1.0).sqrt()
                },
            ),
            Family::Hermite => (0.0, k.sqrt()),
            Family::DiscreteUniform { levels } => {
                let points = *levels as f64;
                let beta = if n == 0 {
                    0.0
                } else {
                    k * k * (points * points - k * k) / (4.0 * (4.0 * k * k - 1.0))
                };
                (0.5 * (points - 1.0), beta.max(0.0).sqrt())
            }
        }
    }

    /// psi_0(x), ..., psi_{out.len() - 1}(x). Degrees above [`Family::max_degree`] are 0 (a
    /// discrete family has no such polynomial; callers never select them).
    pub fn values(&self, x: f64, out: &mut [f64]) {
        let Some(first) = out.first_mut() else {
            return;
        };
        *first = 1.0;
        let top = self.max_degree().unwrap_or(usize::MAX);
        let mut previous = 0.0;
        for n in 0..out.len() - 1 {
            if n + 1 > top {
                out[n + 1..].iter_mut().for_each(|v| *v = 0.0);
                return;
            }
            let (a, b) = self.recurrence(n);
            let (_, b_next) = self.recurrence(n + 1);
            let next = ((x - a) * out[n] - b * previous) / b_next;
            previous = out[n];
            out[n + 1] = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, SymmetricEigen};

    /// The n-point Gauss rule of a classical family, for a probability measure: nodes from the
    /// eigenvalues of the Jacobi matrix (Golub & Welsch 1969, "Calculation of Gauss quadrature
    /// rules", Math. Comp. 23), polished by Newton's method on the textbook (unnormalised)
    /// polynomial, weights from the classical formulas: Gauss-Legendre w = 1 / ((1 - x^2)
    /// P_n'(x)^2) (A&S 25.4.29, halved for the uniform density on [-1, 1]); Gauss-Hermite for the
    /// standard normal w = n! / (n He_{n-1}(x))^2 (A&S 25.4.46 in probabilists' form). Nothing
    /// here uses `Family`; exact for polynomials of degree up to 2n - 1.
    fn gauss(hermite: bool, n: usize) -> Vec<(f64, f64)> {
        let beta = |k: usize| {
            let k = k as f64;
            if hermite {
                k
            } else {
                k * k / (4.0 * k * k - 1.0)
            }
        };
        let mut jacobi = DMatrix::<f64>::zeros(n, n);
        for k in 1..n {
            jacobi[(k - 1, k)] = beta(k).sqrt();
            jacobi[(k, k - 1)] = beta(k).sqrt();
        }
        // (p_n(x), p_{n-1}(x)) by the textbook three-term recurrences (A&S 22.7.10, 22.7.14).
        let textbook = |x: f64| {
            let (mut previous, mut current) = (1.0, x);
            for k in 1..n {
                let k = k as f64;
                let next = if hermite {
                    x * current - k * previous
                } else {
                    ((2.0 * k + 1.0) * x * current - k * previous) / (k + 1.0)
                };
                previous = current;
                current = next;
            }
            (current, previous)
        };
        let eigen = SymmetricEigen::new(jacobi);
        let factorial: f64 = (1..=n).map(|k| k as f64).product();
        eigen
            .eigenvalues
            .iter()
            .map(|&start| {
                let mut x = start;
                for _ in 0..3 {
                    let (p, q) = textbook(x);
                    let derivative = if hermite {
                        n as f64 * q
                    } else {
                        n as f64 * (x * p - q) / (x * x - 1.0)
                    };
                    x -= p / derivative;
                }
                let (p, q) = textbook(x);
                let weight = if hermite {
                    factorial / (n as f64 * q).powi(2)
                } else {
                    let derivative = n as f64 * (x * p - q) / (x * x - 1.0);
                    1.0 / ((1.0 - x * x) * derivative * derivative)
                };
                (x, weight)
            })
            .collect()
    }

    /// E[psi_m psi_n] by a quadrature that is exact for the degrees tested.
    fn gram(family: Family, degree: usize, rule: &[(f64, f64)]) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(degree + 1, degree + 1);
        let mut psi = vec![0.0; degree + 1];
        for &(x, w) in rule {
            family.values(x, &mut psi);
            for m in 0..=degree {
                for n in 0..=degree {
                    g[(m, n)] += w * psi[m] * psi[n];
                }
            }
        }
        g
    }

    fn assert_identity(g: &DMatrix<f64>, tolerance: f64, what: &str) {
        for m in 0..g.nrows() {
            for n in 0..g.ncols() {
                let want = if m == n { 1.0 } else { 0.0 };
                assert!(
                    (g[(m, n)] - want).abs() < tolerance,
                    "{what}: E[psi_{m} psi_{n}] = {}",
                    g[(m, n)]
                );
            }
        }
    }

    /// Orthonormality to degree 25 by 40-point Gauss-Legendre (beta_n = n^2 / (4n^2 - 1),
    /// Abramowitz & Stegun 22.7.10) and Gauss-Hermite (beta_n = n, A&S 22.7.14) rules, exact to
    /// degree 79; and for a discrete uniform by the exact sum over its levels.
    #[test]
    fn families_are_orthonormal_by_quadrature() {
        let legendre = gauss(false, 40);
        assert!((legendre.iter().map(|r| r.1).sum::<f64>() - 1.0).abs() < 1e-13);
        assert_identity(&gram(Family::Legendre, 25, &legendre), 1e-11, "Legendre");
        let hermite = gauss(true, 40);
        assert!((hermite.iter().map(|r| r.1).sum::<f64>() - 1.0).abs() < 1e-13);
        assert_identity(&gram(Family::Hermite, 25, &hermite), 1e-11, "Hermite");
        for levels in [1, 2, 3, 7] {
            let rule: Vec<(f64, f64)> = (0..levels)
                .map(|k| (k as f64, 1.0 / levels as f64))
                .collect();
            let family = Family::DiscreteUniform { levels };
            assert_identity(&gram(family, levels - 1, &rule), 1e-12, "discrete uniform");
            assert_eq!(family.max_degree(), Some(levels - 1));
        }
    }

    /// Closed forms (A&S 22.3.8, 22.3.11 / 22.2.15): sqrt(5) (3x^2 - 1)/2, sqrt(7) (5x^3 - 3x)/2
    /// for Legendre; (x^2 - 1)/sqrt(2), (x^3 - 3x)/sqrt(6) for Hermite; the discrete family on
    /// two levels is +-1, on three levels psi_1 = sqrt(3/2) (x - 1).
    #[test]
    fn low_degrees_have_their_closed_forms() {
        let mut psi = [0.0; 4];
        for x in [-1.0, -0.3, 0.0, 0.55, 1.0] {
            Family::Legendre.values(x, &mut psi);
            assert!((psi[1] - 3f64.sqrt() * x).abs() < 1e-14);
            assert!((psi[2] - 5f64.sqrt() * (3.0 * x * x - 1.0) / 2.0).abs() < 1e-14);
            assert!((psi[3] - 7f64.sqrt() * (5.0 * x * x * x - 3.0 * x) / 2.0).abs() < 1e-13);
            Family::Hermite.values(3.0 * x, &mut psi);
            let h = 3.0 * x;
            assert!((psi[2] - (h * h - 1.0) / 2f64.sqrt()).abs() < 1e-13);
            assert!((psi[3] - (h * h * h - 3.0 * h) / 6f64.sqrt()).abs() < 1e-13);
        }
        let mut two = [0.0; 2];
        Family::DiscreteUniform { levels: 2 }.values(0.0, &mut two);
        assert_eq!(two, [1.0, -1.0]);
        let mut three = [0.0; 3];
        Family::DiscreteUniform { levels: 3 }.values(2.0, &mut three);
        assert!((three[1] - 1.5f64.sqrt()).abs() < 1e-14);
        // Above its top degree a discrete family is 0.
        let mut beyond = [9.0; 4];
        Family::DiscreteUniform { levels: 2 }.values(1.0, &mut beyond);
        assert_eq!(beyond, [1.0, 1.0, 0.0, 0.0]);
    }

    /// The recurrence stays accurate at high degree: Legendre P_n(1) = 1, so psi_n(1) =
    /// sqrt(2n + 1) exactly (A&S 22.4.6); He_n(0) = (-1)^(n/2) (n - 1)!! for even n.
    #[test]
    fn high_degrees_stay_accurate() {
        let mut psi = vec![0.0; 31];
        Family::Legendre.values(1.0, &mut psi);
        for (n, v) in psi.iter().enumerate() {
            let want = (2.0 * n as f64 + 1.0).sqrt();
            assert!((v - want).abs() < 1e-12 * want, "psi_{n}(1) = {v}");
        }
        Family::Hermite.values(0.0, &mut psi);
        // psi_{2m}(0) = (-1)^m sqrt((2m)!) / (2^m m!).
        let mut log_value = 0.0f64;
        for m in 1..=15usize {
            log_value += 0.5 * ((2 * m - 1) as f64 / (2 * m) as f64).ln();
            let want = if m % 2 == 0 { 1.0 } else { -1.0 } * log_value.exp();
            assert!((psi[2 * m] - want).abs() < 1e-12, "psi_{}(0)", 2 * m);
            assert_eq!(psi[2 * m - 1], 0.0);
        }
    }
}
