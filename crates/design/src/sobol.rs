//! Sobol' low-discrepancy sequence, optionally scrambled, in [0, 1)^d.
//!
//! Construction: Sobol' (1967) digital sequence in base 2 with the Joe & Kuo (2008) direction
//! numbers `new-joe-kuo-6.21201` (first [`SOBOL_MAX_DIMENSION`] dimensions bundled), the same
//! numbers `scipy.stats.qmc.Sobol` uses, so the unscrambled sequence is point-for-point the one
//! of `Sobol(d, scramble=False)`, starting with the origin. Points are produced in Gray-code
//! order (Antonov & Saleev 1979): point i+1 is point i XOR the direction number indexed by the
//! number of trailing zeros of i+1, which is what scipy does too.
//!
//! Scrambling, when asked for, is the same *kind* as scipy's `scramble=True` (the default in
//! SALib's `sobol.sample`): a random linear matrix scramble ("LMS", Matoušek 1998, "On the
//! L2-discrepancy for anchored boxes", J. Complexity 14; analysed by Owen 2003, "Variance with
//! alternative scramblings of digital nets", ACM TOMACS 13) followed by a random digital shift.
//! For each dimension, a random lower-triangular binary matrix with unit diagonal multiplies
//! every direction number (digit k of a scrambled number depends on digits 1..k of the original),
//! then every point is XORed with a random 64-bit shift. Both steps are bijections on each
//! block of leading digits, so the scrambled sequence keeps the (t, m, s)-net properties of the
//! original: in particular, for n = 2^m, each 1-D projection of points 0..n has exactly one
//! point in every dyadic interval [k/n, (k+1)/n). The random bits come from this crate's
//! generator, not NumPy's, so the scrambled values differ from scipy's for the same seed.
//!
//! Digits: direction numbers carry 64 bits; outputs keep the top 53 (exactly representable in an
//! `f64`, always < 1). Up to 2^64 points can be indexed.

use super::joe_kuo::{JOE_KUO_6, MAX_DIMENSION};
use super::reserve_rows;
use super::rng::DesignRng;
use super::DesignError;

/// Number of binary digits carried by the direction numbers and the scrambling.
const BITS: usize = 64;

/// Largest dimension supported by [`sobol`] and [`SobolSequence`] (Joe-Kuo numbers bundled).
pub const SOBOL_MAX_DIMENSION: usize = MAX_DIMENSION;

/// A Sobol' sequence generator that remembers where it is, like `scipy.stats.qmc.Sobol`.
#[derive(Debug, Clone)]
pub struct SobolSequence {
    /// `direction_numbers[dim][j]` is V_{j+1} scaled by 2^64 (already scrambled if asked).
    direction_numbers: Vec<[u64; BITS]>,
    /// Digital shift per dimension (0 when unscrambled).
    shift: Vec<u64>,
    /// Integer form (scaled by 2^64) of the next point to emit.
    state: Vec<u64>,
    /// Index of the next point to emit; `None` once index 2^64 - 1 has been emitted.
    next_index: Option<u64>,
}

impl SobolSequence {
    /// The plain (unscrambled) sequence in `d` dimensions, starting at the origin.
    ///
    /// # Errors
    /// [`DesignError::ZeroDimensions`] or [`DesignError::TooManyDimensions`].
    pub fn unscrambled(d: usize) -> Result<Self, DesignError> {
        let direction_numbers = unscrambled_direction_numbers(d, "")?;
        Ok(Self::from_parts(direction_numbers, vec![0; d]))
    }

    /// The LMS + digital-shift scrambled sequence in `d` dimensions (see the module docs).
    ///
    /// Random draws, in order: for each dimension, 63 words giving the sub-diagonal bits of the
    /// rows of its scrambling matrix (the top digit's row has none), then its shift word.
    /// Dimension k's scrambling therefore does not depend on how many dimensions follow it.
    ///
    /// # Errors
    /// As [`SobolSequence::unscrambled`].
    pub fn scrambled(d: usize, seed: u64) -> Result<Self, DesignError> {
        Self::scrambled_with_hint(d, seed, "")
    }

    /// [`SobolSequence::scrambled`] with an explanation appended to a too-many-dimensions error.
    pub(crate) fn scrambled_with_hint(
        d: usize,
        seed: u64,
        hint: &'static str,
    ) -> Result<Self, DesignError> {
        let mut direction_numbers = unscrambled_direction_numbers(d, hint)?;
        let mut rng = DesignRng::new(seed);
        let mut shift = Vec::with_capacity(d);
        for numbers in &mut direction_numbers {
            let matrix = random_lower_triangular(&mut rng);
            for number in numbers.iter_mut() {
                *number = multiply_digits(&matrix, *number);
            }
            shift.push(rng.next_u64());
        }
        Ok(Self::from_parts(direction_numbers, shift))
    }

    fn from_parts(direction_numbers: Vec<[u64; BITS]>, shift: Vec<u64>) -> Self {
        Self {
            direction_numbers,
            state: shift.clone(),
            shift,
            next_index: Some(0),
        }
    }

    /// Number of dimensions.
    pub fn dimension(&self) -> usize {
        self.direction_numbers.len()
    }

    /// Index of the next point [`next_point`](Self::next_point) will return, if any is left.
    pub fn next_index(&self) -> Option<u64> {
        self.next_index
    }

    /// Jumps to point `index` (0-based, counted from the start of the sequence), so that it is
    /// the next one returned. `seek(k)` on a fresh sequence equals scipy's `fast_forward(k)`.
    pub fn seek(&mut self, index: u64) {
        for dim in 0..self.state.len() {
            self.state[dim] = self.digits(dim, index);
        }
        self.next_index = Some(index);
    }

    /// Point `index` (0-based) computed directly, without moving the sequence: O(64 d) work
    /// whatever the index, so run k of a design needs neither runs 0..k nor any state.
    pub fn point(&self, index: u64) -> Vec<f64> {
        (0..self.dimension())
            .map(|dim| to_unit_interval(self.digits(dim, index)))
            .collect()
    }

    /// The 64 scrambled digits of coordinate `dim` of point `index`: the XOR of the direction
    /// numbers selected by the bits of the Gray code of `index` (Antonov & Saleev 1979), then
    /// the digital shift.
    fn digits(&self, dim: usize, index: u64) -> u64 {
        let gray_code = index ^ (index >> 1);
        let mut x = self.shift[dim];
        for (bit, number) in self.direction_numbers[dim].iter().enumerate() {
            if (gray_code >> bit) & 1 == 1 {
                x ^= number;
            }
        }
        x
    }

    /// The next point in [0, 1)^d, or `None` after the last of the 2^64 indexable points.
    pub fn next_point(&mut self) -> Option<Vec<f64>> {
        let index = self.next_index?;
        let point = self.state.iter().map(|&x| to_unit_interval(x)).collect();
        match index.checked_add(1) {
            Some(next) => {
                // Gray-code step (Antonov & Saleev 1979): gray(i+1) = gray(i) ^ 2^tz(i+1).
                let digit = next.trailing_zeros() as usize;
                for (value, numbers) in self.state.iter_mut().zip(&self.direction_numbers) {
                    *value ^= numbers[digit];
                }
                self.next_index = Some(next);
            }
            None => self.next_index = None,
        }
        Some(point)
    }

    /// The next `n` points as rows.
    ///
    /// # Errors
    /// [`DesignError::TooLarge`] if fewer than `n` points are left or the rows cannot be
    /// allocated.
    pub fn take_points(&mut self, n: usize) -> Result<Vec<Vec<f64>>, DesignError> {
        let start = self.next_index.unwrap_or(u64::MAX);
        let fits = self.next_index.is_some()
            && u64::try_from(n).is_ok_and(|n| n == 0 || start.checked_add(n - 1).is_some());
        if !fits {
            return Err(DesignError::TooLarge {
                what: format!("{n} Sobol' points from index {start} run past index 2^64 - 1"),
            });
        }
        let mut rows = reserve_rows(n)?;
        for _ in 0..n {
            // Cannot be None: the index range was checked above.
            if let Some(point) = self.next_point() {
                rows.push(point);
            }
        }
        Ok(rows)
    }
}

/// `n` points of the scrambled Sobol' sequence in [0, 1)^d, skipping the first `skip` points
/// (SALib's `skip_values`; 0 is fine because the scrambled sequence does not start at the
/// origin). Scrambling: LMS + digital shift seeded by `seed`, see the module documentation.
///
/// Balance properties hold for blocks of 2^m points starting at a multiple of 2^m, so prefer
/// `n` and `skip` that are powers of two (scipy and SALib warn otherwise).
///
/// # Errors
/// [`DesignError::ZeroCount`], [`DesignError::ZeroDimensions`],
/// [`DesignError::TooManyDimensions`] (more than [`SOBOL_MAX_DIMENSION`]) or
/// [`DesignError::TooLarge`].
pub fn sobol(n: usize, d: usize, seed: u64, skip: u64) -> Result<Vec<Vec<f64>>, DesignError> {
    super::check_shape(n, d, "samples")?;
    let mut sequence = SobolSequence::scrambled(d, seed)?;
    sequence.seek(skip);
    sequence.take_points(n)
}

/// `n` points of the plain Sobol' sequence in [0, 1)^d after skipping `skip` points; with
/// `skip = 0` the first point is the origin, exactly as `scipy.stats.qmc.Sobol(d,
/// scramble=False).random(n)`.
///
/// # Errors
/// As [`sobol`].
pub fn sobol_unscrambled(n: usize, d: usize, skip: u64) -> Result<Vec<Vec<f64>>, DesignError> {
    super::check_shape(n, d, "samples")?;
    let mut sequence = SobolSequence::unscrambled(d)?;
    sequence.seek(skip);
    sequence.take_points(n)
}

/// The top 53 bits of a 64-bit digit string as a float in [0, 1).
fn to_unit_interval(x: u64) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (x >> 11) as f64 * SCALE
}

/// Direction numbers V_1..V_64 (scaled by 2^64) of the first `d` dimensions.
///
/// Dimension 1 has all m_j = 1. Dimension k >= 2 takes s, a and m_1..m_s from Joe & Kuo and
/// extends them with the recurrence of Bratley & Fox (1988, ACM TOMS 14, Algorithm 659), in
/// the scaled form used by Joe & Kuo's `sobol.cc`:
/// V_j = V_{j-s} ^ (V_{j-s} >> s) ^ XOR_{k=1}^{s-1} a_k V_{j-k}.
fn unscrambled_direction_numbers(
    d: usize,
    hint: &'static str,
) -> Result<Vec<[u64; BITS]>, DesignError> {
    if d == 0 {
        return Err(DesignError::ZeroDimensions);
    }
    if d > SOBOL_MAX_DIMENSION {
        return Err(DesignError::TooManyDimensions {
            requested: d,
            max: SOBOL_MAX_DIMENSION,
            hint,
        });
    }
    let mut all = Vec::with_capacity(d);
    let mut first = [0u64; BITS];
    for (j, number) in first.iter_mut().enumerate() {
        *number = 1u64 << (BITS - 1 - j);
    }
    all.push(first);
    for &(degree, coefficients, initial) in JOE_KUO_6.iter().take(d - 1) {
        let s = degree as usize;
        let mut numbers = [0u64; BITS];
        for (j, &m) in initial.iter().enumerate() {
            numbers[j] = u64::from(m) << (BITS - 1 - j);
        }
        for j in s..BITS {
            let mut v = numbers[j - s] ^ (numbers[j - s] >> s);
            for k in 1..s {
                if (coefficients >> (s - 1 - k)) & 1 == 1 {
                    v ^= numbers[j - k];
                }
            }
            numbers[j] = v;
        }
        all.push(numbers);
    }
    Ok(all)
}

/// Rows of a random lower-triangular binary matrix with unit diagonal, in digit terms.
///
/// Digit k (k = 1 is the most significant, bit 63) of the product depends on digits 1..k of the
/// input. Row `p` (indexed by output bit position p = 64 - k) therefore has bit p set and random
/// bits at the more significant positions p+1..63.
fn random_lower_triangular(rng: &mut DesignRng) -> [u64; BITS] {
    let mut rows = [0u64; BITS];
    rows[BITS - 1] = 1u64 << (BITS - 1);
    for (position, row) in rows.iter_mut().enumerate().take(BITS - 1) {
        let more_significant = u64::MAX << (position + 1);
        *row = (rng.next_u64() & more_significant) | (1u64 << position);
    }
    rows
}

/// Matrix-vector product over GF(2): output bit p is the parity of `rows[p] & x`.
fn multiply_digits(rows: &[u64; BITS], x: u64) -> u64 {
    rows.iter().enumerate().fold(0u64, |acc, (position, row)| {
        acc | (u64::from((row & x).count_ones() & 1) << position)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: `scipy.stats.qmc.Sobol(d=4, scramble=False).random(8)` (SciPy 1.17), which
    /// uses the same Joe-Kuo numbers and Gray-code order. These are also the textbook first
    /// Sobol' points (Bratley & Fox 1988): 0, 1/2, 3/4 | 1/4, ...
    #[test]
    fn unscrambled_first_points_match_scipy() {
        let expected = [
            [0.0, 0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25, 0.25],
            [0.25, 0.75, 0.75, 0.75],
            [0.375, 0.375, 0.625, 0.875],
            [0.875, 0.875, 0.125, 0.375],
            [0.625, 0.125, 0.875, 0.625],
            [0.125, 0.625, 0.375, 0.125],
        ];
        let points = sobol_unscrambled(8, 4, 0).unwrap();
        for (point, want) in points.iter().zip(&expected) {
            assert_eq!(point.as_slice(), want.as_slice());
        }
    }

    /// Reference: scipy `Sobol(d=10, scramble=False)`, `fast_forward(1000)`, `random(2)` and
    /// the point at index 12345 in dimensions 1..10, printed by SciPy 1.17 (exact dyadic values).
    #[test]
    fn unscrambled_later_points_match_scipy() {
        let points = sobol_unscrambled(2, 10, 1000).unwrap();
        assert_eq!(points[0], SCIPY_INDEX_1000.to_vec());
        assert_eq!(points[1], SCIPY_INDEX_1001.to_vec());
        let mut sequence = SobolSequence::unscrambled(10).unwrap();
        sequence.seek(12345);
        assert_eq!(sequence.next_point().unwrap(), SCIPY_INDEX_12345.to_vec());
    }
    const SCIPY_INDEX_1000: [f64; 10] = [
        0.2197265625,
        0.0966796875,
        0.5185546875,
        0.6767578125,
        0.2802734375,
        0.9072265625,
        0.0458984375,
        0.8994140625,
        0.5009765625,
        0.0693359375,
    ];
    const SCIPY_INDEX_1001: [f64; 10] = [
        0.7197265625,
        0.5966796875,
        0.0185546875,
        0.1767578125,
        0.7802734375,
        0.4072265625,
        0.5458984375,
        0.3994140625,
        0.0009765625,
        0.5693359375,
    ];
    const SCIPY_INDEX_12345: [f64; 10] = [
        0.64093017578125,
        0.81341552734375,
        0.16033935546875,
        0.52679443359375,
        0.88848876953125,
        0.05889892578125,
        0.12725830078125,
        0.11334228515625,
        0.80181884765625,
        0.42962646484375,
    ];

    /// Reference: scipy `Sobol(d=1024, scramble=False)`, `fast_forward(12345)`, `random(3)`,
    /// dimensions 1020..=1024 (the end of the bundled table, SciPy 1.17).
    #[test]
    fn unscrambled_high_dimensions_match_scipy() {
        let points = sobol_unscrambled(3, SOBOL_MAX_DIMENSION, 12345).unwrap();
        for (point, want) in points.iter().zip(&SCIPY_LAST_DIMENSIONS) {
            assert_eq!(&point[SOBOL_MAX_DIMENSION - 5..], want.as_slice());
        }
    }
    const SCIPY_LAST_DIMENSIONS: [[f64; 5]; 3] = [
        [
            0.72186279296875,
            0.42279052734375,
            0.88934326171875,
            0.34539794921875,
            0.57708740234375,
        ],
        [
            0.47186279296875,
            0.17279052734375,
            0.63934326171875,
            0.59539794921875,
            0.82708740234375,
        ],
        [
            0.97186279296875,
            0.67279052734375,
            0.13934326171875,
            0.09539794921875,
            0.32708740234375,
        ],
    ];

    /// Sequential Gray-code stepping and direct jumps (`seek`) agree.
    #[test]
    fn seek_agrees_with_stepping() {
        let mut stepping = SobolSequence::scrambled(7, 99).unwrap();
        let all = stepping.take_points(300).unwrap();
        for index in [0usize, 1, 2, 63, 64, 255, 299] {
            let mut jumped = SobolSequence::scrambled(7, 99).unwrap();
            jumped.seek(index as u64);
            assert_eq!(jumped.next_point().unwrap(), all[index], "index {index}");
        }
    }

    /// Direct construction equals stepping, far into the sequence too.
    #[test]
    fn points_by_index_agree_with_stepping() {
        let mut stepping = SobolSequence::scrambled(9, 5).unwrap();
        let all = stepping.take_points(1000).unwrap();
        let direct = SobolSequence::scrambled(9, 5).unwrap();
        for index in [0usize, 1, 511, 512, 999] {
            assert_eq!(direct.point(index as u64), all[index], "index {index}");
        }
        let mut far = SobolSequence::scrambled(9, 5).unwrap();
        far.seek((1 << 40) + 3);
        assert_eq!(far.next_point().unwrap(), direct.point((1 << 40) + 3));
    }

    /// Checks that every dyadic interval [k/n, (k+1)/n) of every coordinate holds exactly one
    /// of the `n` points (n a power of two): the 1-D projections of a (0, m, 1)-net.
    fn assert_one_point_per_dyadic_interval(points: &[Vec<f64>]) {
        let n = points.len();
        assert!(n.is_power_of_two());
        for dim in 0..points[0].len() {
            let mut hits = vec![0u32; n];
            for point in points {
                let x = point[dim];
                assert!((0.0..1.0).contains(&x), "{x} outside [0,1)");
                // Exact: n is a power of two, so x * n only changes the exponent.
                hits[(x * n as f64) as usize] += 1;
            }
            assert!(hits.iter().all(|&h| h == 1), "dim {dim}: {hits:?}");
        }
    }

    /// Net property (Sobol' 1967; Niederreiter 1992, Def. 4.1) preserved by LMS + shift
    /// scrambling (Matoušek 1998; Owen 2003): for n = 2^m, one point per interval of length 1/n
    /// in every dimension, also for blocks starting at a multiple of n.
    #[test]
    fn scrambled_points_keep_the_net_property() {
        for m in [0u32, 1, 3, 6, 10] {
            let n = 1usize << m;
            assert_one_point_per_dyadic_interval(&sobol(n, 40, 12345, 0).unwrap());
            assert_one_point_per_dyadic_interval(&sobol(n, 40, 1, 4096).unwrap());
            assert_one_point_per_dyadic_interval(&sobol_unscrambled(n, 40, 0).unwrap());
        }
        assert_one_point_per_dyadic_interval(&sobol(256, SOBOL_MAX_DIMENSION, 3, 0).unwrap());
    }

    /// The first two Sobol' dimensions form a (0, m, 2)-net in base 2 (Sobol' 1967): every
    /// elementary box [a/2^i, (a+1)/2^i) x [b/2^(m-i), (b+1)/2^(m-i)) of area 1/n holds exactly
    /// one of the first n = 2^m points. A wrong scrambling matrix (e.g. upper- instead of
    /// lower-triangular) breaks this even where the 1-D check still passes.
    #[test]
    fn scrambled_first_two_dimensions_form_a_zero_m_two_net() {
        let m = 8;
        let n = 1usize << m;
        for points in [
            sobol(n, 2, 77, 0).unwrap(),
            sobol_unscrambled(n, 2, 0).unwrap(),
        ] {
            for i in 0..=m {
                let (rows, cols) = (1usize << i, 1usize << (m - i));
                let mut hits = vec![0u32; n];
                for p in &points {
                    let a = (p[0] * rows as f64) as usize;
                    let b = (p[1] * cols as f64) as usize;
                    hits[a * cols + b] += 1;
                }
                assert!(
                    hits.iter().all(|&h| h == 1),
                    "box shape 2^-{i} x 2^-{}",
                    m - i
                );
            }
        }
    }

    /// A scrambled point set is not the unscrambled one, is not stuck at the origin, and its
    /// columns have mean close to 1/2 (for a scrambled net the mean error is tiny).
    #[test]
    fn scrambling_changes_points_but_not_uniformity() {
        let plain = sobol_unscrambled(1024, 5, 0).unwrap();
        let scrambled = sobol(1024, 5, 8, 0).unwrap();
        assert_ne!(plain, scrambled);
        assert!(scrambled[0].iter().all(|&x| x != 0.0));
        for dim in 0..5 {
            let mean: f64 = scrambled.iter().map(|p| p[dim]).sum::<f64>() / 1024.0;
            assert!((mean - 0.5).abs() < 1e-3, "dim {dim}: mean {mean}");
        }
    }

    /// Different dimensions of the scrambled sequence are scrambled differently (a shared matrix
    /// would keep the unscrambled equality of dimensions 2..4 at point 1).
    #[test]
    fn scrambling_is_independent_per_dimension_and_prefix_stable() {
        let wide = sobol(16, 6, 5, 0).unwrap();
        let narrow = sobol(16, 3, 5, 0).unwrap();
        for (w, n) in wide.iter().zip(&narrow) {
            assert_eq!(&w[..3], n.as_slice());
        }
        assert_ne!(wide[1][1], wide[1][2]);
    }

    #[test]
    fn determinism_same_seed_same_bits_other_seed_other_points() {
        let bits =
            |v: Vec<Vec<f64>>| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(
            bits(sobol(64, 8, 1, 0).unwrap()),
            bits(sobol(64, 8, 1, 0).unwrap())
        );
        assert_ne!(
            bits(sobol(64, 8, 1, 0).unwrap()),
            bits(sobol(64, 8, 2, 0).unwrap())
        );
    }

    /// Joe & Kuo's table must satisfy the conditions of their paper: m_k odd and m_k < 2^k; a
    /// transcription slip would break the sequence silently.
    #[test]
    fn direction_number_table_is_well_formed() {
        for (row, &(degree, coefficients, initial)) in JOE_KUO_6.iter().enumerate() {
            assert_eq!(initial.len(), degree as usize, "dimension {}", row + 2);
            assert!(coefficients < (1 << degree.saturating_sub(1)).max(1));
            for (k, &m) in initial.iter().enumerate() {
                assert!(
                    m % 2 == 1 && m < (2 << k),
                    "dimension {} m_{}",
                    row + 2,
                    k + 1
                );
            }
        }
    }

    #[test]
    fn impossible_settings_are_errors() {
        assert_eq!(
            sobol(0, 2, 1, 0),
            Err(DesignError::ZeroCount { what: "samples" })
        );
        assert_eq!(sobol(4, 0, 1, 0), Err(DesignError::ZeroDimensions));
        assert!(matches!(
            sobol(4, SOBOL_MAX_DIMENSION + 1, 1, 0),
            Err(DesignError::TooManyDimensions { requested, .. }) if requested == SOBOL_MAX_DIMENSION + 1
        ));
        assert!(matches!(
            sobol(4, 2, 1, u64::MAX - 1),
            Err(DesignError::TooLarge { .. })
        ));
        assert_eq!(sobol(2, 2, 1, u64::MAX - 1).unwrap().len(), 2);
        let mut sequence = SobolSequence::unscrambled(1).unwrap();
        sequence.seek(u64::MAX);
        assert!(sequence.next_point().is_some());
        assert!(sequence.next_point().is_none());
        assert!(sequence.take_points(1).is_err());
    }
}
