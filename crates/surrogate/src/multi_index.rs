//! Candidate bases of a polynomial chaos expansion: sets of multi-indices alpha (one degree
//! per input, the term prod_i psi_{alpha_i}(xi_i)) truncated by total degree and by the
//! hyperbolic q-norm of Blatman & Sudret (2011, "Adaptive sparse polynomial chaos expansion
//! based on least angle regression", J. Comput. Phys. 230, eq. 30):
//!
//! ||alpha||_q = (sum_i alpha_i^q)^(1/q) <= p,  0 < q <= 1.
//!
//! q = 1 is the total-degree set; smaller q keeps every univariate term of degree up to p but
//! fewer, lower-order interactions (the sparsity-of-effects principle), so the number of
//! candidates grows far more slowly with the number of inputs.

/// One term of an expansion: the degree of each input's polynomial.
pub type MultiIndex = Vec<u16>;

/// The multi-indices of the candidate set for `degree` with q-norm `q`, each input's degree at
/// most `max_degrees[i]` (a discrete input has no polynomial above levels - 1), the constant
/// term first, then by total degree and, within it, in reverse lexicographic order (the first
/// input's degree highest first). `None` when the set would hold more than `limit` terms (the
/// enumeration stops there: the set is never built).
pub fn hyperbolic_set(
    max_degrees: &[usize],
    degree: usize,
    q: f64,
    limit: usize,
) -> Option<Vec<MultiIndex>> {
    let d = max_degrees.len();
    let mut out: Vec<MultiIndex> = Vec::new();
    // A small tolerance keeps terms whose q-norm is p up to rounding (e.g. (1, 1) at q = 0.5,
    // p = 4).
    let budget = (degree as f64).powf(q) * (1.0 + 1e-12);
    for total in 0..=degree {
        let mut current = vec![0u16; d];
        if !fill(
            max_degrees,
            &mut current,
            0,
            total,
            0.0,
            q,
            budget,
            &mut out,
            limit,
        ) {
            return None;
        }
    }
    Some(out)
}

/// Puts every completion of `current[..at]` with the remaining `left` degrees and q-norm^q
/// within `budget` into `out`; false when `out` would pass `limit`.
#[allow(
    clippy::too_many_arguments,
    reason = "the recursion's state, kept in arguments so the enumeration allocates nothing"
)]
fn fill(
    max_degrees: &[usize],
    current: &mut MultiIndex,
    at: usize,
    left: usize,
    used: f64,
    q: f64,
    budget: f64,
    out: &mut Vec<MultiIndex>,
    limit: usize,
) -> bool {
    if at == current.len() {
        if left == 0 {
            if out.len() >= limit {
                return false;
            }
            out.push(current.clone());
        }
        return true;
    }
    let top = left.min(max_degrees[at]);
    for k in (0..=top).rev() {
        let cost = if k == 0 { 0.0 } else { (k as f64).powf(q) };
        if used + cost > budget {
            continue;
        }
        current[at] = k as u16;
        if !fill(
            max_degrees,
            current,
            at + 1,
            left - k,
            used + cost,
            q,
            budget,
            out,
            limit,
        ) {
            return false;
        }
    }
    current[at] = 0;
    true
}

/// The inputs a term depends on (its nonzero degrees).
pub fn support(alpha: &[u16]) -> impl Iterator<Item = usize> + '_ {
    alpha
        .iter()
        .enumerate()
        .filter(|(_, &k)| k > 0)
        .map(|(i, _)| i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binomial(n: usize, k: usize) -> usize {
        (0..k).fold(1, |acc, i| acc * (n - i) / (i + 1))
    }

    /// q = 1: the total-degree set has C(d + p, p) terms (Xiu & Karniadakis 2002).
    #[test]
    fn total_degree_sets_have_the_binomial_size() {
        for (d, p) in [(1, 5), (3, 4), (5, 3), (10, 3)] {
            let set = hyperbolic_set(&vec![usize::MAX; d], p, 1.0, usize::MAX).unwrap();
            assert_eq!(set.len(), binomial(d + p, p), "d={d} p={p}");
            assert_eq!(set[0], vec![0u16; d]);
            let mut unique = set.clone();
            unique.sort();
            unique.dedup();
            assert_eq!(unique.len(), set.len());
            assert!(set.windows(2).all(|w| {
                let total = |a: &MultiIndex| a.iter().map(|&k| k as usize).sum::<usize>();
                total(&w[0]) <= total(&w[1])
            }));
        }
    }

    /// q < 1 keeps the univariate terms and drops high interactions: at p = 3, q = 0.5 no pair
    /// term survives ((1, 1) has norm 4); at p = 4 only (1, 1) pairs do; caps are respected.
    #[test]
    fn hyperbolic_sets_keep_univariate_terms() {
        let d = 4;
        let set = hyperbolic_set(&vec![9; d], 3, 0.5, usize::MAX).unwrap();
        assert_eq!(set.len(), 1 + 3 * d);
        let set = hyperbolic_set(&vec![9; d], 4, 0.5, usize::MAX).unwrap();
        assert_eq!(set.len(), 1 + 4 * d + d * (d - 1) / 2);
        assert!(set.iter().all(|a| support(a).count() <= 2));
        let capped = hyperbolic_set(&[1, 9], 3, 1.0, usize::MAX).unwrap();
        assert!(capped.iter().all(|a| a[0] <= 1));
        assert_eq!(capped.len(), 4 + 3);
        assert!(hyperbolic_set(&[9; 10], 4, 1.0, 100).is_none());
        assert_eq!(support(&[0, 2, 0, 1]).collect::<Vec<_>>(), [1, 3]);
    }
}
