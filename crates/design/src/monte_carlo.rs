//! Plain Monte Carlo and Latin hypercube designs on the unit hypercube [0, 1)^d.

use super::rng::{DesignRng, MONTE_CARLO_DOMAIN};
use super::{check_shape, reserve_rows, DesignError};

/// `n` independent uniform points in [0, 1)^d (plain Monte Carlo): rows 0..n of
/// [`random_point`].
///
/// # Errors
/// [`DesignError::ZeroCount`] if `n == 0`, [`DesignError::ZeroDimensions`] if `d == 0`,
/// [`DesignError::TooLarge`] if `n * d` overflows.
pub fn random(n: usize, d: usize, seed: u64) -> Result<Vec<Vec<f64>>, DesignError> {
    check_shape(n, d, "samples")?;
    let mut points = reserve_rows(n)?;
    points.extend((0..n as u64).map(|k| {
        let mut point = vec![0.0; d];
        random_point(seed, k, &mut point);
        point
    }));
    Ok(points)
}

/// Point `k` of the Monte Carlo design seeded with `seed`, written into `point` (its length is
/// the dimension): `d` uniforms in [0, 1), coordinate by coordinate, from stream k of the
/// design (`rng.rs`), so point k depends on the seed and k alone. A shard computes only its
/// own points, and a study with more samples extends, rather than changes, a smaller one.
pub fn random_point(seed: u64, k: u64, point: &mut [f64]) {
    let mut rng = DesignRng::for_stream(seed, MONTE_CARLO_DOMAIN, k);
    for x in point.iter_mut() {
        *x = rng.unit_f64();
    }
}

/// Latin hypercube sample of `n` points in [0, 1)^d (McKay, Beckman & Conover 1979).
///
/// In every dimension, each of the `n` strata `[k/n, (k+1)/n)` holds exactly one point, placed
/// uniformly at random inside its stratum ("jittered", not centred); the columns are permuted
/// independently. Draw order, as in SALib's `latin.sample`: for each column, one jitter per
/// stratum k = 0..n, then a Fisher-Yates shuffle of that column.
///
/// The permutations couple every point to every other, so a Latin hypercube cannot be computed
/// point by point: it is generated whole (see [`lhs_flat`]).
///
/// # Errors
/// As [`random`].
pub fn lhs(n: usize, d: usize, seed: u64) -> Result<Vec<Vec<f64>>, DesignError> {
    let flat = lhs_flat(n, d, seed)?;
    Ok(flat.chunks(d).map(<[f64]>::to_vec).collect())
}

/// [`lhs`] as one flat row-major table (`n * d` values, point k at `k * d ..`), 8 bytes a
/// value and no allocation per row: the form a study's plan keeps.
///
/// # Errors
/// As [`random`], and [`DesignError::TooLarge`] if the table cannot be allocated.
pub fn lhs_flat(n: usize, d: usize, seed: u64) -> Result<Vec<f64>, DesignError> {
    check_shape(n, d, "samples")?;
    let mut rng = DesignRng::new(seed);
    let mut table: Vec<f64> = reserve_rows(n * d)?;
    table.resize(n * d, 0.0);
    let mut column: Vec<f64> = reserve_rows(n)?;
    column.resize(n, 0.0);
    for dim in 0..d {
        for (stratum, value) in column.iter_mut().enumerate() {
            *value = jitter_in_stratum(stratum, n, rng.unit_f64());
        }
        rng.shuffle(&mut column);
        for (point, &value) in table.chunks_mut(d).zip(&column) {
            point[dim] = value;
        }
    }
    Ok(table)
}

/// The lower edge `k / n` of stratum `k` of `n`, as the tests compute it too.
pub(crate) fn stratum_lower_edge(stratum: usize, n: usize) -> f64 {
    stratum as f64 / n as f64
}

/// `(k + u) / n` for `u` in [0, 1), kept strictly below the next edge `(k + 1) / n`.
///
/// Rounding can push `(k + u) / n` onto the upper edge when `u` is within an ulp of 1, which would
/// put the point in the next stratum (or at 1.0); in that case the largest float below the edge is
/// used instead.
fn jitter_in_stratum(stratum: usize, n: usize, u: f64) -> f64 {
    let lower = stratum_lower_edge(stratum, n);
    let upper = stratum_lower_edge(stratum + 1, n);
    let value = (stratum as f64 + u) / n as f64;
    if value >= upper {
        // `upper` > 0 here, so stepping its bit pattern down by one gives the previous float.
        f64::from_bits(upper.to_bits() - 1).max(lower)
    } else {
        value.max(lower)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stratum index of `x` among `n` strata, with the same float edges as the design.
    fn stratum_of(x: f64, n: usize) -> usize {
        let guess = ((x * n as f64).floor() as usize).min(n - 1);
        // Correct a possible off-by-one from rounding in x * n.
        if x < stratum_lower_edge(guess, n) {
            guess - 1
        } else if guess + 1 < n && x >= stratum_lower_edge(guess + 1, n) {
            guess + 1
        } else {
            guess
        }
    }

    /// LHS definition (McKay, Beckman & Conover 1979): each 1-D projection has exactly one point
    /// per stratum [k/n, (k+1)/n), for several n and d including n = 1 and prime n.
    #[test]
    fn lhs_has_one_point_per_stratum_in_every_dimension() {
        for &(n, d) in &[(1, 1), (2, 3), (7, 2), (10, 5), (64, 4), (97, 3), (1000, 2)] {
            let points = lhs(n, d, 2024).unwrap();
            assert_eq!(points.len(), n);
            for dim in 0..d {
                let mut hits = vec![0usize; n];
                for point in &points {
                    assert_eq!(point.len(), d);
                    let x = point[dim];
                    assert!((0.0..1.0).contains(&x), "{x} outside [0,1)");
                    hits[stratum_of(x, n)] += 1;
                }
                assert!(
                    hits.iter().all(|&h| h == 1),
                    "n={n} d={d} dim={dim}: {hits:?}"
                );
            }
        }
    }

    /// The columns are permuted independently: with 50 strata two columns are (almost surely)
    /// not in the same stratum order, and a column is not sorted.
    #[test]
    fn lhs_columns_are_permuted_independently() {
        let n = 50;
        let points = lhs(n, 2, 5).unwrap();
        let order =
            |dim: usize| -> Vec<usize> { points.iter().map(|p| stratum_of(p[dim], n)).collect() };
        assert_ne!(order(0), order(1));
        assert_ne!(order(0), (0..n).collect::<Vec<_>>());
    }

    /// Rounding guard: u just below 1 must stay inside its stratum.
    #[test]
    fn jitter_stays_below_upper_edge() {
        let almost_one = 1.0 - f64::EPSILON / 2.0;
        for n in [1, 3, 10, 49, 1000] {
            for k in 0..n {
                let x = jitter_in_stratum(k, n, almost_one);
                assert!(x < stratum_lower_edge(k + 1, n), "n={n} k={k}");
                assert!(x >= stratum_lower_edge(k, n));
                assert!(x < 1.0);
            }
        }
    }

    /// Plain Monte Carlo points lie in [0,1)^d and their mean is near 1/2 (sd of the mean of
    /// 20000 uniforms is 0.002, the tolerance is 5 sd).
    #[test]
    fn random_points_are_uniform_in_unit_cube() {
        let points = random(20_000, 3, 9).unwrap();
        for dim in 0..3 {
            let mean: f64 = points.iter().map(|p| p[dim]).sum::<f64>() / 20_000.0;
            assert!((mean - 0.5).abs() < 0.01, "dim {dim} mean {mean}");
        }
        assert!(points.iter().flatten().all(|x| (0.0..1.0).contains(x)));
    }

    /// Point k depends on the seed and k alone: a longer design extends a shorter one, and
    /// a point computed alone equals the same row of the whole design.
    #[test]
    fn random_points_are_computed_by_index() {
        let whole = random(500, 3, 21).unwrap();
        let short = random(100, 3, 21).unwrap();
        assert_eq!(&whole[..100], short.as_slice());
        for k in [0usize, 1, 99, 499] {
            let mut point = [0.0; 3];
            random_point(21, k as u64, &mut point);
            assert_eq!(point.as_slice(), whole[k].as_slice());
        }
        let mut far = [0.0; 3];
        random_point(21, 99_999_999, &mut far);
        assert!(far.iter().all(|x| (0.0..1.0).contains(x)));
        // Neighbouring streams are not shifted copies of each other.
        assert_ne!(whole[0][1], whole[1][0]);
    }

    /// The flat table and the rows hold the same values.
    #[test]
    fn lhs_flat_equals_the_rows() {
        let rows = lhs(37, 4, 8).unwrap();
        let flat = lhs_flat(37, 4, 8).unwrap();
        assert_eq!(rows.concat(), flat);
    }

    #[test]
    fn determinism_same_seed_same_bits_other_seed_other_points() {
        let bits =
            |v: Vec<Vec<f64>>| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(
            bits(random(100, 4, 1).unwrap()),
            bits(random(100, 4, 1).unwrap())
        );
        assert_ne!(
            bits(random(100, 4, 1).unwrap()),
            bits(random(100, 4, 2).unwrap())
        );
        assert_eq!(bits(lhs(100, 4, 1).unwrap()), bits(lhs(100, 4, 1).unwrap()));
        assert_ne!(bits(lhs(100, 4, 1).unwrap()), bits(lhs(100, 4, 2).unwrap()));
    }

    #[test]
    fn impossible_shapes_are_errors() {
        assert_eq!(
            random(0, 2, 1),
            Err(DesignError::ZeroCount { what: "samples" })
        );
        assert_eq!(random(2, 0, 1), Err(DesignError::ZeroDimensions));
        assert_eq!(
            lhs(0, 2, 1),
            Err(DesignError::ZeroCount { what: "samples" })
        );
        assert_eq!(lhs(2, 0, 1), Err(DesignError::ZeroDimensions));
        assert!(matches!(
            random(usize::MAX, 2, 1),
            Err(DesignError::TooLarge { .. })
        ));
    }
}
