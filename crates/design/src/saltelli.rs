//! Saltelli pick-and-freeze designs for first-, total- and second-order Sobol' indices.
//!
//! These are SALib's `sobol.sample(problem, N, calc_second_order=False)` (formerly
//! `saltelli.sample`), N (d + 2) rows, and `calc_second_order=True`, N (2d + 2) rows:
//! Saltelli (2002), "Making best use of model evaluations to compute sensitivity indices",
//! Comput. Phys. Commun. 145, with the estimators of Saltelli et al. (2010), Comput. Phys.
//! Commun. 181, applied in [`crate::sensitivity::sobol_indices`] and
//! [`crate::sensitivity::sobol_indices_second_order`].

use super::sobol::{SobolSequence, SOBOL_MAX_DIMENSION};
use super::{check_shape, reserve_rows, DesignError};

/// Which indices a Saltelli design serves, and so which blocks each base sample holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SaltelliOrder {
    /// First and total order: `A, AB^(1..d), B`, d + 2 rows per base sample (SALib's
    /// `calc_second_order=False`).
    #[default]
    First,
    /// First, total and second order: `A, AB^(1..d), BA^(1..d), B`, 2d + 2 rows per base
    /// sample (SALib's `calc_second_order=True`).
    Second,
}

impl SaltelliOrder {
    /// Rows per base sample for `d` parameters (`None` on overflow).
    pub fn rows_per_sample(self, d: usize) -> Option<usize> {
        match self {
            SaltelliOrder::First => d.checked_add(2),
            SaltelliOrder::Second => d.checked_mul(2).and_then(|t| t.checked_add(2)),
        }
    }
}

/// Number of rows of a [`saltelli`] design: `n * (d + 2)`, overflow checked.
///
/// # Errors
/// [`DesignError::TooLarge`] on overflow.
pub fn saltelli_len(n: usize, d: usize) -> Result<usize, DesignError> {
    saltelli_len_of(n, d, SaltelliOrder::First)
}

/// Number of rows of a Saltelli design of `order`: `n * (d + 2)` or `n * (2d + 2)`, overflow
/// checked.
///
/// # Errors
/// [`DesignError::TooLarge`] on overflow.
pub fn saltelli_len_of(n: usize, d: usize, order: SaltelliOrder) -> Result<usize, DesignError> {
    order
        .rows_per_sample(d)
        .and_then(|per_sample| n.checked_mul(per_sample))
        .ok_or_else(|| DesignError::TooLarge {
            what: format!(
                "a Saltelli design with N = {n} and d = {d} has more than usize::MAX rows"
            ),
        })
}

/// Saltelli design with `n * (d + 2)` rows in [0, 1)^d.
///
/// A and B are the first and last `d` columns of `n` points of a `2d`-dimensional scrambled
/// Sobol' sequence ([`super::sobol`] with `seed`, no skip). For each base sample j the rows are,
/// in SALib's order,
///
/// `A_j, AB_j^(1), ..., AB_j^(d), B_j`,
///
/// where `AB^(i)` is A with column i taken from B. Model outputs in this row order are what
/// [`crate::sensitivity::sobol_indices`] expects.
///
/// # Errors
/// [`DesignError::NotPowerOfTwo`] unless `n` is a power of two >= 2 (Sobol' balance only holds
/// for N = 2^k; SALib warns, this crate refuses), [`DesignError::ZeroDimensions`],
/// [`DesignError::TooManyDimensions`] if `2d > SOBOL_MAX_DIMENSION`, [`DesignError::TooLarge`].
pub fn saltelli(n: usize, d: usize, seed: u64) -> Result<Vec<Vec<f64>>, DesignError> {
    saltelli_of(n, d, seed, SaltelliOrder::First)
}

/// Saltelli design of `order`: [`saltelli`] for [`SaltelliOrder::First`]; for
/// [`SaltelliOrder::Second`], `n * (2d + 2)` rows, per base sample j, in SALib's
/// `calc_second_order=True` order,
///
/// `A_j, AB_j^(1), ..., AB_j^(d), BA_j^(1), ..., BA_j^(d), B_j`,
///
/// where `BA^(i)` is B with column i taken from A. The A and B points are the same as those of
/// the first-order design with the same `n` and `seed`.
///
/// # Errors
/// As [`saltelli`].
pub fn saltelli_of(
    n: usize,
    d: usize,
    seed: u64,
    order: SaltelliOrder,
) -> Result<Vec<Vec<f64>>, DesignError> {
    let mut sequence = saltelli_sequence(n, d, seed)?;
    let total_rows = saltelli_len_of(n, d, order)?;
    let base = sequence.take_points(n)?;

    let mut rows = reserve_rows(total_rows)?;
    for point in &base {
        let (a, b) = point.split_at(d);
        rows.push(a.to_vec());
        for column in 0..d {
            rows.push(pick(a, b, column));
        }
        if order == SaltelliOrder::Second {
            for column in 0..d {
                rows.push(pick(b, a, column));
            }
        }
        rows.push(b.to_vec());
    }
    Ok(rows)
}

/// `base` with column `column` taken from `other` (AB^(i) = pick(A, B, i), BA^(i) = pick(B, A, i)).
fn pick(base: &[f64], other: &[f64], column: usize) -> Vec<f64> {
    let mut row = base.to_vec();
    row[column] = other[column];
    row
}

/// Row `k` of a Saltelli design computed alone: block row `k mod (d + 2)` (A, AB^(1..d) or
/// B, in [`saltelli`]'s order) of base sample `k / (d + 2)`, whose point is computed directly
/// from the scrambled sequence (`SobolSequence::point`). `sequence` is the 2d-dimensional
/// sequence of [`saltelli_sequence`].
pub fn saltelli_row(sequence: &SobolSequence, k: u64) -> Vec<f64> {
    saltelli_row_of(sequence, k, SaltelliOrder::First)
}

/// Row `k` of a Saltelli design of `order` computed alone (as [`saltelli_row`], with the block
/// rows of [`saltelli_of`]).
pub fn saltelli_row_of(sequence: &SobolSequence, k: u64, order: SaltelliOrder) -> Vec<f64> {
    let d = sequence.dimension() / 2;
    let per_sample = order
        .rows_per_sample(d)
        .expect("checked by saltelli_sequence") as u64;
    let point = sequence.point(k / per_sample);
    let (a, b) = point.split_at(d);
    match (k % per_sample) as usize {
        0 => a.to_vec(),
        row if row + 1 == per_sample as usize => b.to_vec(),
        row if row <= d => pick(a, b, row - 1),
        row => pick(b, a, row - 1 - d),
    }
}

/// The scrambled 2d-dimensional Sobol' sequence behind a Saltelli design for `d` parameters
/// (what [`saltelli`] draws from), after the same checks as [`saltelli`] but without a table.
///
/// # Errors
/// As [`saltelli`].
pub fn saltelli_sequence(n: usize, d: usize, seed: u64) -> Result<SobolSequence, DesignError> {
    if n < 2 || !n.is_power_of_two() {
        return Err(DesignError::NotPowerOfTwo {
            n,
            suggestion: n.checked_next_power_of_two().unwrap_or(usize::MAX).max(2),
        });
    }
    check_shape(n, d, "base samples")?;
    let sobol_dimension = d.checked_mul(2).ok_or(DesignError::TooManyDimensions {
        requested: usize::MAX,
        max: SOBOL_MAX_DIMENSION,
        hint: SALTELLI_HINT,
    })?;
    saltelli_len(n, d)?;
    SobolSequence::scrambled_with_hint(sobol_dimension, seed, SALTELLI_HINT)
}

/// Explains the dimension limit for Saltelli designs.
const SALTELLI_HINT: &str =
    " (a Saltelli design for d parameters needs a 2d-dimensional Sobol' sequence)";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sobol;

    /// Layout of SALib's `sobol.sample(..., calc_second_order=False)`: per base sample j the
    /// blocks A_j, AB_j^(1..d), B_j; AB^(i) equals A except column i, which equals B's; A and B
    /// are the two halves of a 2d-dimensional scrambled Sobol' sequence.
    #[test]
    fn saltelli_layout_matches_salib() {
        let (n, d, seed) = (16, 5, 31);
        let rows = saltelli(n, d, seed).unwrap();
        assert_eq!(rows.len(), n * (d + 2));
        assert_eq!(saltelli_len(n, d).unwrap(), rows.len());
        let base = sobol(n, 2 * d, seed, 0).unwrap();
        for (j, block) in rows.chunks(d + 2).enumerate() {
            let a = &base[j][..d];
            let b = &base[j][d..];
            assert_eq!(block[0].as_slice(), a, "A_{j}");
            assert_eq!(block[d + 1].as_slice(), b, "B_{j}");
            for i in 0..d {
                let ab = &block[1 + i];
                assert_eq!(ab.len(), d);
                for k in 0..d {
                    let expected = if k == i { b[k] } else { a[k] };
                    assert_eq!(ab[k].to_bits(), expected.to_bits(), "AB^({i})_{j}[{k}]");
                }
            }
        }
    }

    /// Layout of SALib's `sobol.sample(..., calc_second_order=True)`: per base sample j the
    /// blocks A_j, AB_j^(1..d), BA_j^(1..d), B_j, where BA^(i) equals B except column i, which
    /// equals A's; the A and B points are those of the first-order design.
    #[test]
    fn second_order_layout_matches_salib() {
        let (n, d, seed) = (16, 4, 31);
        let rows = saltelli_of(n, d, seed, SaltelliOrder::Second).unwrap();
        assert_eq!(rows.len(), n * (2 * d + 2));
        assert_eq!(
            saltelli_len_of(n, d, SaltelliOrder::Second).unwrap(),
            rows.len()
        );
        let first = saltelli(n, d, seed).unwrap();
        for (j, block) in rows.chunks(2 * d + 2).enumerate() {
            let (a, b) = (&first[j * (d + 2)], &first[j * (d + 2) + d + 1]);
            assert_eq!(&block[0], a, "A_{j}");
            assert_eq!(&block[2 * d + 1], b, "B_{j}");
            for i in 0..d {
                assert_eq!(block[1 + i], first[j * (d + 2) + 1 + i], "AB^({i})_{j}");
                for k in 0..d {
                    let expected = if k == i { a[k] } else { b[k] };
                    assert_eq!(
                        block[1 + d + i][k].to_bits(),
                        expected.to_bits(),
                        "BA^({i})_{j}[{k}]"
                    );
                }
            }
        }
    }

    /// Rows computed alone equal the whole design's, in both layouts.
    #[test]
    fn rows_by_index_equal_the_design() {
        let (n, d) = (32, 4);
        let sequence = saltelli_sequence(n, d, 77).unwrap();
        let rows = saltelli(n, d, 77).unwrap();
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(&saltelli_row(&sequence, k as u64), row, "row {k}");
        }
        let rows = saltelli_of(n, d, 77, SaltelliOrder::Second).unwrap();
        for (k, row) in rows.iter().enumerate() {
            let alone = saltelli_row_of(&sequence, k as u64, SaltelliOrder::Second);
            assert_eq!(&alone, row, "row {k}");
        }
    }

    /// A and B columns each inherit the Sobol' net property: one point per 1/n interval.
    #[test]
    fn saltelli_a_and_b_are_balanced() {
        let (n, d) = (64, 3);
        let rows = saltelli(n, d, 4).unwrap();
        for offset in [0, d + 1] {
            for dim in 0..d {
                let mut hits = vec![0; n];
                for block in rows.chunks(d + 2) {
                    hits[(block[offset][dim] * n as f64) as usize] += 1;
                }
                assert!(hits.iter().all(|&h| h == 1));
            }
        }
    }

    #[test]
    fn determinism_same_seed_same_bits_other_seed_other_points() {
        let bits =
            |v: Vec<Vec<f64>>| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(
            bits(saltelli(8, 3, 1).unwrap()),
            bits(saltelli(8, 3, 1).unwrap())
        );
        assert_ne!(
            bits(saltelli(8, 3, 1).unwrap()),
            bits(saltelli(8, 3, 2).unwrap())
        );
    }

    #[test]
    fn impossible_settings_are_errors() {
        assert_eq!(
            saltelli(0, 3, 1),
            Err(DesignError::NotPowerOfTwo {
                n: 0,
                suggestion: 2
            })
        );
        assert_eq!(
            saltelli(1, 3, 1),
            Err(DesignError::NotPowerOfTwo {
                n: 1,
                suggestion: 2
            })
        );
        assert_eq!(
            saltelli(100, 3, 1),
            Err(DesignError::NotPowerOfTwo {
                n: 100,
                suggestion: 128
            })
        );
        assert_eq!(saltelli(8, 0, 1), Err(DesignError::ZeroDimensions));
        let too_many = saltelli(8, SOBOL_MAX_DIMENSION / 2 + 1, 1).unwrap_err();
        assert!(
            too_many.to_string().contains("2d-dimensional"),
            "{too_many}"
        );
        assert!(saltelli(8, SOBOL_MAX_DIMENSION / 2, 1).is_ok());
        assert!(saltelli(8, usize::MAX, 1).is_err());
        let message = saltelli(100, 3, 1).unwrap_err().to_string();
        assert!(
            message.contains("power of two") && message.contains("128"),
            "{message}"
        );
    }
}
