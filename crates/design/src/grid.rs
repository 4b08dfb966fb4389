//! Full-factorial grids: every combination of per-dimension level indices.

use super::{reserve_rows, DesignError};

/// Number of points of the full-factorial grid with `counts[i]` levels in dimension `i`,
/// i.e. the product of `counts`, with overflow checked.
///
/// # Errors
/// [`DesignError::ZeroDimensions`] if `counts` is empty, [`DesignError::EmptyGridDimension`] if a
/// count is 0, [`DesignError::TooLarge`] if the product overflows `usize`.
pub fn grid_len(counts: &[usize]) -> Result<usize, DesignError> {
    if counts.is_empty() {
        return Err(DesignError::ZeroDimensions);
    }
    counts
        .iter()
        .enumerate()
        .try_fold(1usize, |total, (dimension, &count)| {
            if count == 0 {
                return Err(DesignError::EmptyGridDimension { dimension });
            }
            total.checked_mul(count).ok_or_else(|| DesignError::TooLarge {
                what: format!("a full-factorial grid with level counts {counts:?} has more than {} points", usize::MAX),
            })
        })
}

/// All index tuples of the full-factorial grid with `counts[i]` levels in dimension `i`.
///
/// The last dimension varies fastest, as in `itertools.product(range(c0), range(c1), ...)` or
/// `numpy.meshgrid(..., indexing="ij")` flattened in C order: for `counts = [2, 3]` the tuples
/// are `[0,0], [0,1], [0,2], [1,0], [1,1], [1,2]`.
///
/// # Errors
/// As [`grid_len`], and [`DesignError::TooLarge`] if the index table itself would overflow.
pub fn grid_indices(counts: &[usize]) -> Result<Vec<Vec<usize>>, DesignError> {
    let len = grid_len(counts)?;
    len.checked_mul(counts.len())
        .ok_or_else(|| DesignError::TooLarge {
            what: format!(
                "{len} grid points of {} indices each overflow usize",
                counts.len()
            ),
        })?;
    let mut tuples = reserve_rows(len)?;
    let mut current = vec![0usize; counts.len()];
    for _ in 0..len {
        tuples.push(current.clone());
        // Odometer increment: bump the last digit, carrying into earlier ones.
        for (digit, &count) in current.iter_mut().zip(counts).rev() {
            *digit += 1;
            if *digit < count {
                break;
            }
            *digit = 0;
        }
    }
    Ok(tuples)
}

/// Index tuple `k` of the full-factorial grid, in [`grid_indices`]'s order, computed alone:
/// the mixed-radix digits of `k` with the last dimension least significant. `k` must be below
/// the grid's length ([`grid_len`]); higher digits wrap.
pub fn grid_point(mut k: u64, counts: &[usize]) -> Vec<usize> {
    let mut digits = vec![0usize; counts.len()];
    for (digit, &count) in digits.iter_mut().zip(counts).rev() {
        let count = count.max(1) as u64;
        *digit = (k % count) as usize;
        k /= count;
    }
    digits
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ordering reference: Python's `list(itertools.product(range(2), range(3)))` is
    /// [(0,0),(0,1),(0,2),(1,0),(1,1),(1,2)] (last factor fastest, numpy meshgrid 'ij').
    #[test]
    fn grid_order_matches_itertools_product() {
        let expected = vec![
            vec![0, 0],
            vec![0, 1],
            vec![0, 2],
            vec![1, 0],
            vec![1, 1],
            vec![1, 2],
        ];
        assert_eq!(grid_indices(&[2, 3]).unwrap(), expected);
    }

    /// Counts: the grid has prod(counts) distinct tuples, each in range, in lexicographic order.
    #[test]
    fn grid_counts_and_lexicographic_order() {
        let counts = [3, 1, 4, 2];
        let tuples = grid_indices(&counts).unwrap();
        assert_eq!(tuples.len(), 24);
        assert_eq!(grid_len(&counts).unwrap(), 24);
        for pair in tuples.windows(2) {
            assert!(pair[0] < pair[1], "not strictly increasing: {pair:?}");
        }
        for tuple in &tuples {
            assert!(tuple.iter().zip(&counts).all(|(i, c)| i < c));
        }
        assert_eq!(tuples.first().unwrap(), &vec![0, 0, 0, 0]);
        assert_eq!(tuples.last().unwrap(), &vec![2, 0, 3, 1]);
        assert_eq!(
            grid_indices(&[5]).unwrap(),
            (0..5).map(|i| vec![i]).collect::<Vec<_>>()
        );
    }

    /// Tuples computed alone equal the odometer's.
    #[test]
    fn grid_points_by_index_equal_the_odometer() {
        let counts = [3, 1, 4, 2];
        for (k, tuple) in grid_indices(&counts).unwrap().iter().enumerate() {
            assert_eq!(&grid_point(k as u64, &counts), tuple);
        }
        assert_eq!(
            grid_point(999_999_999, &[1000, 1000, 1000]),
            vec![999, 999, 999]
        );
    }

    #[test]
    fn grid_rejects_empty_zero_and_overflow() {
        assert_eq!(grid_len(&[]), Err(DesignError::ZeroDimensions));
        assert_eq!(
            grid_len(&[3, 0, 2]),
            Err(DesignError::EmptyGridDimension { dimension: 1 })
        );
        assert!(matches!(
            grid_len(&[usize::MAX, 2]),
            Err(DesignError::TooLarge { .. })
        ));
        assert!(matches!(
            grid_len(&[1 << 32, 1 << 32]),
            Err(DesignError::TooLarge { .. })
        ));
        assert_eq!(grid_len(&[usize::MAX, 1]), Ok(usize::MAX));
        assert!(grid_indices(&[0]).is_err());
    }
}
