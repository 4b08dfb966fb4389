//! Sobol' and Morris indices from a runs table read block by block, in memory that does not
//! grow with the number of runs, with the same point estimates as the in-memory estimators of
//! the parent module ([`super::sobol_indices`], [`super::morris_indices`]) and Poisson
//! bootstrap intervals.
//!
//! A block is one base sample of a Saltelli design (its d + 2 runs, or 2d + 2 with the
//! second-order rows) or one Morris trajectory (d + 1 runs); blocks arrive in run_id order,
//! more than once: each estimator reads the table in a fixed number of passes
//! ([`SOBOL_PASSES`], [`MORRIS_PASSES`]) and keeps a few sums per parameter (and pair) and per
//! resample. A block with a non-finite output (a failed run, an undefined metric) is dropped,
//! as the in-memory path drops it.
//!
//! One driver, [`run_passes`], feeds every estimator (anything [`StreamEstimator`]) from any
//! source of blocks: the runs table read batch by batch (`sweep`'s indices), or outputs held
//! in memory ([`run_in_memory`], the tests' check against the in-memory estimators).
//!
//! Equal point estimates, to the bit: the in-memory estimators standardise the outputs with
//! their mean and standard deviation, then take means of products of the standardised values.
//! The passes compute exactly those sums, each in the same order (run_id order, left to right),
//! so every floating-point operation is the same one:
//!
//! | pass | Sobol' | Morris |
//! |---|---|---|
//! | 1 | which blocks are kept; sum of the outputs (their mean) | elementary effects: sums of EE and of abs(EE) (mu, mu_star) |
//! | 2 | sum of squared deviations (the standard deviation) | sum of squared deviations of EE (sigma) |
//! | 3 | sums of f_A + f_B, f_B (f_ABi - f_A), (f_A - f_ABi)^2 (and f_BAi f_ABj - f_A f_B) | |
//! | 4 | sum of squared deviations of f_A, f_B (the variance) | |
//!
//! Intervals: the Poisson bootstrap (Hanley & MacGibbon 2006, "Creating non-parametric
//! bootstrap samples using Poisson frequencies", Comput. Methods Programs Biomed. 83; used for
//! data streams by Chamandy, Muralidharan, Najmi & Naidu 2012, "Estimating uncertainty for
//! massive data streams", Google). Instead of drawing N blocks with replacement (which needs
//! all N at hand), resample r gives block b an independent Poisson(1) weight w_rb, the number
//! of times it would have been drawn, asymptotically the same as the multinomial counts. The
//! weights of block b come from stream b of the bootstrap seed (`crate::rng`), so they depend
//! on the seed and the block index alone: not on the shard split, the thread count or the order
//! a table was written in. Each resample's estimate is the weighted form of the point estimate
//! (resamples whose weights are all zero are skipped); the interval half-width is SALib's,
//! `Phi^-1(0.5 + conf_level / 2)` times the standard deviation (ddof = 1) of the estimates.

use super::{
    confidence_multiplier, parameter_pairs, sample_std_dev, square, MorrisIndex, SobolIndex,
    SobolPair, SobolSecondOrder,
};
use crate::rng::{DesignRng, BOOTSTRAP_DOMAIN};
use crate::{DesignError, SaltelliOrder};

/// Passes over the table the Sobol' estimator needs.
pub const SOBOL_PASSES: usize = 4;
/// Passes over the table the Morris estimator needs.
pub const MORRIS_PASSES: usize = 2;

/// Poisson(1) draws by inversion of one 64-bit word: the weight is the number of CDF
/// thresholds (scaled to 2^64) at or below the word, so it needs no floating point per draw.
#[derive(Debug, Clone)]
pub struct PoissonWeights {
    thresholds: [u64; 20],
    seed: u64,
}

impl PoissonWeights {
    /// Weights for the bootstrap seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        let mut thresholds = [u64::MAX; 20];
        let mut term = libm::exp(-1.0);
        let mut cdf = 0.0;
        for (k, threshold) in thresholds.iter_mut().enumerate() {
            if k > 0 {
                term /= k as f64;
            }
            cdf += term;
            // `as` saturates: a CDF that rounds to 1 gives u64::MAX (never exceeded).
            *threshold = (cdf * 18_446_744_073_709_551_616.0) as u64;
        }
        Self { thresholds, seed }
    }

    /// One Poisson(1) draw from a uniform 64-bit word.
    pub fn draw(&self, word: u64) -> u32 {
        self.thresholds.iter().take_while(|&&t| word >= t).count() as u32
    }

    /// The weights of block `block` in every resample (`weights.len()` resamples).
    pub fn block(&self, block: u64, weights: &mut [f64]) {
        let mut rng = DesignRng::for_stream(self.seed, BOOTSTRAP_DOMAIN, block);
        for w in weights.iter_mut() {
            *w = f64::from(self.draw(rng.next_u64()));
        }
    }
}

/// One estimator of the streaming passes: it reads every block of the table once per pass, in
/// block order, and closes each pass before the next. [`run_passes`] drives it.
pub trait StreamEstimator {
    /// Passes over the table it needs.
    fn passes(&self) -> usize;

    /// Whether pass `pass` (0-based) reads the bootstrap weights.
    fn needs_weights(&self, pass: usize) -> bool;

    /// Feeds one block in pass `pass`: its unit-cube `rows` (empty when the estimator does not
    /// read them), its outputs `y` and its bootstrap `weights` (one per resample; only
    /// meaningful in the passes that need them).
    ///
    /// # Errors
    /// A block that cannot belong to the estimator's design (a Morris step that moves two
    /// factors, ...): the caller records it as that estimator's failure.
    fn block(
        &mut self,
        pass: usize,
        rows: &[Vec<f64>],
        y: &[f64],
        weights: &[f64],
    ) -> Result<(), DesignError>;

    /// Closes pass `pass`: the means and deviations the next pass needs.
    fn end_pass(&mut self, pass: usize);
}

/// One block as a source hands it to [`run_passes`]: its index in the design, its unit-cube
/// rows (empty unless an estimator reads them) and one output vector per estimator.
#[derive(Debug, Clone, Copy)]
pub struct Block<'a> {
    /// 0-based block index (base sample or trajectory): it keys the block's bootstrap weights.
    pub index: u64,
    /// The block's unit-cube rows (Morris trajectories), or empty.
    pub rows: &'a [Vec<f64>],
    /// The block's outputs, one vector per estimator, in the estimators' order.
    pub outputs: &'a [Vec<f64>],
}

/// The one streaming pass driver: `estimators` read every block in as many passes as the
/// most demanding of them needs. `each_pass` is called once per pass and must hand every block
/// of the table, in block order, to the visitor it is given. The bootstrap weights of block b
/// come from `bootstrap_seed` and b alone ([`PoissonWeights`]), `resamples` per block.
///
/// Returns, per estimator, the first error one of its blocks gave (None: none did; an
/// estimator that failed on a block is still fed the others, and its `finish` decides).
///
/// # Errors
/// Whatever `each_pass` returns (a table that cannot be read), at once.
pub fn run_passes<E: StreamEstimator, X>(
    estimators: &mut [E],
    bootstrap_seed: u64,
    resamples: usize,
    mut each_pass: impl FnMut(&mut dyn FnMut(Block<'_>)) -> Result<(), X>,
) -> Result<Vec<Option<DesignError>>, X> {
    let weights = PoissonWeights::new(bootstrap_seed);
    let mut w = vec![0.0; resamples];
    let mut failures: Vec<Option<DesignError>> = vec![None; estimators.len()];
    let passes = estimators.iter().map(|e| e.passes()).max().unwrap_or(0);
    for pass in 0..passes {
        let needs_weights = estimators.iter().any(|e| e.needs_weights(pass));
        each_pass(&mut |block: Block<'_>| {
            if needs_weights {
                weights.block(block.index, &mut w);
            }
            let fed = estimators.iter_mut().zip(block.outputs).zip(&mut failures);
            for ((estimator, y), failure) in fed {
                if pass < estimator.passes() {
                    if let Err(e) = estimator.block(pass, block.rows, y, &w) {
                        failure.get_or_insert(e);
                    }
                }
            }
        })?;
        for estimator in estimators.iter_mut() {
            if pass < estimator.passes() {
                estimator.end_pass(pass);
            }
        }
    }
    Ok(failures)
}

/// [`run_passes`] over a design and its outputs held in memory: `rows` the unit-cube rows (or
/// empty when the estimators do not read them), `outputs` one vector per estimator, in blocks
/// of `block_len` runs (a last, shorter block is passed as it is).
pub fn run_in_memory<E: StreamEstimator>(
    estimators: &mut [E],
    rows: &[Vec<f64>],
    outputs: &[&[f64]],
    block_len: usize,
    bootstrap_seed: u64,
    resamples: usize,
) -> Vec<Option<DesignError>> {
    let runs = outputs.iter().map(|y| y.len()).max().unwrap_or(0);
    let result: Result<_, std::convert::Infallible> =
        run_passes(estimators, bootstrap_seed, resamples, |visit| {
            for (b, start) in (0..runs).step_by(block_len.max(1)).enumerate() {
                let end = (start + block_len).min(runs);
                let block_outputs: Vec<Vec<f64>> =
                    outputs.iter().map(|y| y[start..end].to_vec()).collect();
                let block_rows = if rows.is_empty() {
                    &[][..]
                } else {
                    &rows[start..end]
                };
                visit(Block {
                    index: b as u64,
                    rows: block_rows,
                    outputs: &block_outputs,
                });
            }
            Ok(())
        });
    let Ok(failures) = result;
    failures
}

/// Streaming first-, total- and (optionally) second-order Sobol' indices of one output (see
/// the module docs).
#[derive(Debug, Clone)]
pub struct SobolStream {
    d: usize,
    order: SaltelliOrder,
    block_len: usize,
    pairs: Vec<(usize, usize)>,
    resamples: usize,
    z: f64,
    blocks: usize,
    kept: usize,
    // Pass 1.
    values: usize,
    sum: f64,
    first: Option<f64>,
    constant: bool,
    // Pass 2.
    mean: f64,
    squares: f64,
    // Pass 3.
    std_dev: f64,
    sum_ab: f64,
    first_sums: Vec<f64>,
    total_sums: Vec<f64>,
    pair_sums: Vec<f64>,
    w: Vec<f64>,
    w_ab: Vec<f64>,
    w_first: Vec<f64>,
    w_total: Vec<f64>,
    w_pair: Vec<f64>,
    // Pass 4.
    mean_ab: f64,
    var_sum: f64,
    w_mean: Vec<f64>,
    w_var: Vec<f64>,
}

impl SobolStream {
    /// A first- and total-order estimator for `d` parameters with `num_resamples` bootstrap
    /// resamples (blocks of d + 2 outputs).
    ///
    /// # Errors
    /// [`DesignError::ZeroDimensions`], [`DesignError::InvalidConfidenceLevel`],
    /// [`DesignError::TooFewResamples`].
    pub fn new(d: usize, conf_level: f64, num_resamples: usize) -> Result<Self, DesignError> {
        Self::of_order(d, SaltelliOrder::First, conf_level, num_resamples)
    }

    /// An estimator of a Saltelli design of `order`: with [`SaltelliOrder::Second`], blocks of
    /// 2d + 2 outputs and the second-order indices too.
    ///
    /// # Errors
    /// As [`SobolStream::new`]; [`DesignError::TooLarge`] when the sums per resample overflow.
    pub fn of_order(
        d: usize,
        order: SaltelliOrder,
        conf_level: f64,
        num_resamples: usize,
    ) -> Result<Self, DesignError> {
        if d == 0 {
            return Err(DesignError::ZeroDimensions);
        }
        let z = confidence_multiplier(conf_level, num_resamples)?;
        let r = num_resamples;
        let block_len = order.rows_per_sample(d).ok_or(DesignError::TooLarge {
            what: format!("the rows per base sample overflow for d = {d}"),
        })?;
        let pairs: Vec<(usize, usize)> = if order == SaltelliOrder::Second {
            parameter_pairs(d).collect()
        } else {
            Vec::new()
        };
        let too_large = || DesignError::TooLarge {
            what: format!("{r} resamples of {} indices", d + pairs.len()),
        };
        let per_pair = r.checked_mul(pairs.len()).ok_or_else(too_large)?;
        let per_parameter = r.checked_mul(d).ok_or_else(too_large)?;
        Ok(Self {
            d,
            order,
            block_len,
            resamples: r,
            z,
            blocks: 0,
            kept: 0,
            values: 0,
            sum: -0.0,
            first: None,
            constant: true,
            mean: 0.0,
            squares: -0.0,
            std_dev: 0.0,
            sum_ab: -0.0,
            first_sums: vec![-0.0; d],
            total_sums: vec![-0.0; d],
            pair_sums: vec![-0.0; pairs.len()],
            w: vec![0.0; r],
            w_ab: vec![0.0; r],
            w_first: vec![0.0; per_parameter],
            w_total: vec![0.0; per_parameter],
            w_pair: vec![0.0; per_pair],
            pairs,
            mean_ab: 0.0,
            var_sum: -0.0,
            w_mean: vec![0.0; r],
            w_var: vec![0.0; r],
        })
    }

    /// Whether pass `pass` (0-based) uses the bootstrap weights.
    pub fn needs_weights(pass: usize) -> bool {
        pass >= 2
    }

    /// Runs per block: d + 2, or 2d + 2 with the second-order rows.
    pub fn block_len(&self) -> usize {
        self.block_len
    }

    /// The order of the design it reads.
    pub fn order(&self) -> SaltelliOrder {
        self.order
    }

    /// Blocks seen and blocks kept (all outputs finite).
    pub fn blocks(&self) -> (usize, usize) {
        (self.blocks, self.kept)
    }

    fn standardised(&self) -> bool {
        !self.constant && self.std_dev > 0.0
    }

    /// Feeds block `y` (`f(A_j), f(AB_j^(1..d)), [f(BA_j^(1..d)),] f(B_j)`) in pass `pass`,
    /// with its bootstrap `weights` (one per resample; only read in the passes that need them).
    pub fn feed(&mut self, pass: usize, y: &[f64], weights: &[f64]) {
        let d = self.d;
        let b_row = self.block_len - 1;
        let complete = y.len() == self.block_len && y.iter().all(|v| v.is_finite());
        if pass == 0 {
            self.blocks += 1;
        }
        if !complete {
            return;
        }
        match pass {
            0 => {
                self.kept += 1;
                for &v in y {
                    self.sum += v;
                    self.values += 1;
                    let first = *self.first.get_or_insert(v);
                    if v != first {
                        self.constant = false;
                    }
                }
            }
            1 => {
                for &v in y {
                    self.squares += square(v - self.mean);
                }
            }
            2 | 3 if !self.standardised() => {}
            2 => {
                let s = |v: f64| (v - self.mean) / self.std_dev;
                let (fa, fb) = (s(y[0]), s(y[b_row]));
                self.sum_ab += fa + fb;
                for i in 0..d {
                    let fab = s(y[1 + i]);
                    self.first_sums[i] += fb * (fab - fa);
                    self.total_sums[i] += square(fa - fab);
                }
                // SALib's second_order: BA_i AB_j - A B, for each pair i < j.
                let joint = |i: usize, j: usize| s(y[1 + d + i]) * s(y[1 + j]) - fa * fb;
                for (p, &(i, j)) in self.pairs.iter().enumerate() {
                    self.pair_sums[p] += joint(i, j);
                }
                let pair_count = self.pairs.len();
                for (r, &w) in weights.iter().enumerate().take(self.resamples) {
                    if w == 0.0 {
                        continue;
                    }
                    self.w[r] += w;
                    self.w_ab[r] += w * (fa + fb);
                    for i in 0..d {
                        let fab = s(y[1 + i]);
                        self.w_first[r * d + i] += w * (fb * (fab - fa));
                        self.w_total[r * d + i] += w * square(fa - fab);
                    }
                    for (p, &(i, j)) in self.pairs.iter().enumerate() {
                        self.w_pair[r * pair_count + p] += w * joint(i, j);
                    }
                }
            }
            3 => {
                let s = |v: f64| (v - self.mean) / self.std_dev;
                let (fa, fb) = (s(y[0]), s(y[b_row]));
                self.var_sum += square(fa - self.mean_ab) + square(fb - self.mean_ab);
                for (r, &w) in weights.iter().enumerate().take(self.resamples) {
                    if w != 0.0 {
                        let m = self.w_mean[r];
                        self.w_var[r] += w * (square(fa - m) + square(fb - m));
                    }
                }
            }
            _ => {}
        }
    }

    /// Closes pass `pass`: the means and deviations the next pass needs.
    pub fn end_pass(&mut self, pass: usize) {
        match pass {
            0 if self.values > 0 => self.mean = self.sum / self.values as f64,
            1 if self.values > 0 => {
                self.std_dev = (self.squares / self.values as f64).sqrt();
            }
            2 if self.kept > 0 => {
                self.mean_ab = self.sum_ab / (2.0 * self.kept as f64);
                for r in 0..self.resamples {
                    if self.w[r] > 0.0 {
                        self.w_mean[r] = self.w_ab[r] / (2.0 * self.w[r]);
                    }
                }
            }
            _ => {}
        }
    }

    /// The first- and total-order indices after the last pass.
    ///
    /// # Errors
    /// [`DesignError::ShapeMismatch`] with fewer than 2 kept base samples.
    pub fn finish(&self) -> Result<Vec<SobolIndex>, DesignError> {
        self.finish_all().map(|indices| indices.first)
    }

    /// Every index after the last pass: first and total order, and the pairs' second order
    /// (none for a first-order design).
    ///
    /// # Errors
    /// [`DesignError::ShapeMismatch`] with fewer than 2 kept base samples.
    pub fn finish_all(&self) -> Result<SobolSecondOrder, DesignError> {
        let d = self.d;
        if self.kept < 2 {
            return Err(DesignError::ShapeMismatch {
                what: format!(
                    "the Sobol' estimators need at least 2 base samples with finite outputs, got {} of {}",
                    self.kept, self.blocks
                ),
            });
        }
        if !self.standardised() {
            // Constant output: every index is 0, as SALib returns.
            let zero = SobolIndex {
                s1: 0.0,
                s1_conf: 0.0,
                st: 0.0,
                st_conf: 0.0,
            };
            return Ok(SobolSecondOrder {
                first: vec![zero; d],
                pairs: self
                    .pairs
                    .iter()
                    .map(|&(i, j)| SobolPair {
                        i,
                        j,
                        s2: 0.0,
                        s2_conf: 0.0,
                    })
                    .collect(),
            });
        }
        let count = self.kept as f64;
        let variance = self.var_sum / (2.0 * count);
        let estimate = |first: f64, total: f64, variance: f64| {
            if variance <= f64::EPSILON {
                (0.0, 0.0)
            } else {
                (first / variance, total / variance)
            }
        };
        // The in-memory estimator's S2: joint / Var - S1_i - S1_j, in that order of operations.
        let pair_estimate = |joint: f64, variance: f64, s1: &[f64], (i, j): (usize, usize)| {
            if variance <= f64::EPSILON {
                0.0
            } else {
                joint / variance - s1[i] - s1[j]
            }
        };
        let pair_count = self.pairs.len();
        let mut boot_s1 = vec![Vec::new(); d];
        let mut boot_st = vec![Vec::new(); d];
        let mut boot_s2 = vec![Vec::new(); pair_count];
        let mut s1_r = vec![0.0; d];
        for r in 0..self.resamples {
            let w = self.w[r];
            if w <= 0.0 {
                continue;
            }
            let variance_r = self.w_var[r] / (2.0 * w);
            for i in 0..d {
                let (s1, st) = estimate(
                    self.w_first[r * d + i] / w,
                    self.w_total[r * d + i] / (2.0 * w),
                    variance_r,
                );
                s1_r[i] = s1;
                boot_s1[i].push(s1);
                boot_st[i].push(st);
            }
            for (p, &pair) in self.pairs.iter().enumerate() {
                let joint = self.w_pair[r * pair_count + p] / w;
                boot_s2[p].push(pair_estimate(joint, variance_r, &s1_r, pair));
            }
        }
        let first: Vec<SobolIndex> = (0..d)
            .map(|i| {
                let (s1, st) = estimate(
                    self.first_sums[i] / count,
                    self.total_sums[i] / (2.0 * count),
                    variance,
                );
                SobolIndex {
                    s1,
                    s1_conf: self.z * sample_std_dev(&boot_s1[i]),
                    st,
                    st_conf: self.z * sample_std_dev(&boot_st[i]),
                }
            })
            .collect();
        let s1: Vec<f64> = first.iter().map(|index| index.s1).collect();
        let pairs = self
            .pairs
            .iter()
            .enumerate()
            .map(|(p, &(i, j))| SobolPair {
                i,
                j,
                s2: pair_estimate(self.pair_sums[p] / count, variance, &s1, (i, j)),
                s2_conf: self.z * sample_std_dev(&boot_s2[p]),
            })
            .collect();
        Ok(SobolSecondOrder { first, pairs })
    }
}

impl StreamEstimator for SobolStream {
    fn passes(&self) -> usize {
        SOBOL_PASSES
    }

    fn needs_weights(&self, pass: usize) -> bool {
        SobolStream::needs_weights(pass)
    }

    fn block(
        &mut self,
        pass: usize,
        _rows: &[Vec<f64>],
        y: &[f64],
        weights: &[f64],
    ) -> Result<(), DesignError> {
        self.feed(pass, y, weights);
        Ok(())
    }

    fn end_pass(&mut self, pass: usize) {
        SobolStream::end_pass(self, pass);
    }
}

/// Streaming Morris measures of one output (see the module docs).
#[derive(Debug, Clone)]
pub struct MorrisStream {
    d: usize,
    levels: usize,
    resamples: usize,
    z: f64,
    blocks: usize,
    kept: usize,
    sums: Vec<f64>,
    abs_sums: Vec<f64>,
    mu: Vec<f64>,
    squares: Vec<f64>,
    w: Vec<f64>,
    w_abs: Vec<f64>,
}

impl MorrisStream {
    /// An estimator for `d` factors on `levels` levels with `num_resamples` resamples.
    ///
    /// # Errors
    /// [`DesignError::ZeroDimensions`], [`DesignError::InvalidLevels`],
    /// [`DesignError::InvalidConfidenceLevel`], [`DesignError::TooFewResamples`].
    pub fn new(
        d: usize,
        levels: usize,
        conf_level: f64,
        num_resamples: usize,
    ) -> Result<Self, DesignError> {
        if d == 0 {
            return Err(DesignError::ZeroDimensions);
        }
        crate::check_levels(levels)?;
        let z = confidence_multiplier(conf_level, num_resamples)?;
        Ok(Self {
            d,
            levels,
            resamples: num_resamples,
            z,
            blocks: 0,
            kept: 0,
            sums: vec![-0.0; d],
            abs_sums: vec![-0.0; d],
            mu: vec![0.0; d],
            squares: vec![-0.0; d],
            w: vec![0.0; num_resamples],
            w_abs: vec![0.0; num_resamples * d],
        })
    }

    /// Whether pass `pass` (0-based) uses the bootstrap weights.
    pub fn needs_weights(pass: usize) -> bool {
        pass == 0
    }

    /// Blocks seen and blocks kept.
    pub fn blocks(&self) -> (usize, usize) {
        (self.blocks, self.kept)
    }

    /// Feeds trajectory `y` (its d + 1 outputs) whose unit-cube rows are `x`, in pass `pass`.
    ///
    /// # Errors
    /// Those of [`super::elementary_effects`] when `x` is not a Morris trajectory.
    pub fn feed(
        &mut self,
        pass: usize,
        x: &[Vec<f64>],
        y: &[f64],
        weights: &[f64],
    ) -> Result<(), DesignError> {
        let d = self.d;
        let complete = y.len() == d + 1 && y.iter().all(|v| v.is_finite());
        if pass == 0 {
            self.blocks += 1;
        }
        if !complete {
            return Ok(());
        }
        let effects = super::elementary_effects(x, y, d, 1, self.levels)?;
        match pass {
            0 => {
                self.kept += 1;
                for (i, e) in effects.iter().enumerate() {
                    self.sums[i] += e[0];
                    self.abs_sums[i] += e[0].abs();
                }
                for (r, &w) in weights.iter().enumerate().take(self.resamples) {
                    if w == 0.0 {
                        continue;
                    }
                    self.w[r] += w;
                    for (i, e) in effects.iter().enumerate() {
                        self.w_abs[r * d + i] += w * e[0].abs();
                    }
                }
            }
            1 => {
                for (i, e) in effects.iter().enumerate() {
                    self.squares[i] += square(e[0] - self.mu[i]);
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Closes pass `pass`.
    pub fn end_pass(&mut self, pass: usize) {
        if pass == 0 && self.kept > 0 {
            let count = self.kept as f64;
            for (mu, sum) in self.mu.iter_mut().zip(&self.sums) {
                *mu = sum / count;
            }
        }
    }

    /// The measures after the last pass.
    ///
    /// # Errors
    /// [`DesignError::ZeroCount`] when no trajectory was kept.
    pub fn finish(&self) -> Result<Vec<MorrisIndex>, DesignError> {
        if self.kept == 0 {
            return Err(DesignError::ZeroCount {
                what: "trajectories",
            });
        }
        let d = self.d;
        let count = self.kept as f64;
        Ok((0..d)
            .map(|i| {
                let bootstrap: Vec<f64> = (0..self.resamples)
                    .filter(|&r| self.w[r] > 0.0)
                    .map(|r| self.w_abs[r * d + i] / self.w[r])
                    .collect();
                MorrisIndex {
                    mu: self.mu[i],
                    mu_star: self.abs_sums[i] / count,
                    sigma: if self.kept < 2 {
                        f64::NAN
                    } else {
                        (self.squares[i] / (count - 1.0)).sqrt()
                    },
                    mu_star_conf: self.z * sample_std_dev(&bootstrap),
                }
            })
            .collect())
    }
}

impl StreamEstimator for MorrisStream {
    fn passes(&self) -> usize {
        MORRIS_PASSES
    }

    fn needs_weights(&self, pass: usize) -> bool {
        MorrisStream::needs_weights(pass)
    }

    fn block(
        &mut self,
        pass: usize,
        rows: &[Vec<f64>],
        y: &[f64],
        weights: &[f64],
    ) -> Result<(), DesignError> {
        self.feed(pass, rows, y, weights)
    }

    fn end_pass(&mut self, pass: usize) {
        MorrisStream::end_pass(self, pass);
    }
}

/// A [`SobolStream`] of `order` over outputs held in memory (the tests' check against the
/// in-memory estimator): `y` in the Saltelli row order.
#[cfg(test)]
fn sobol_streamed_of(
    y: &[f64],
    d: usize,
    order: SaltelliOrder,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<SobolSecondOrder, DesignError> {
    let mut stream = [SobolStream::of_order(d, order, conf_level, num_resamples)?];
    let block_len = stream[0].block_len();
    run_in_memory(&mut stream, &[], &[y], block_len, seed, num_resamples);
    stream[0].finish_all()
}

/// [`sobol_streamed_of`] of a first-order design.
#[cfg(test)]
fn sobol_streamed(
    y: &[f64],
    d: usize,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<Vec<SobolIndex>, DesignError> {
    sobol_streamed_of(y, d, SaltelliOrder::First, conf_level, num_resamples, seed)
        .map(|indices| indices.first)
}

/// Runs a [`MorrisStream`] over a design and outputs held in memory (the tests' check).
#[cfg(test)]
fn morris_streamed(
    x: &[Vec<f64>],
    y: &[f64],
    d: usize,
    levels: usize,
    conf_level: f64,
    num_resamples: usize,
    seed: u64,
) -> Result<Vec<MorrisIndex>, DesignError> {
    let mut stream = [MorrisStream::new(d, levels, conf_level, num_resamples)?];
    let failures = run_in_memory(&mut stream, x, &[y], d + 1, seed, num_resamples);
    if let Some(e) = failures.into_iter().flatten().next() {
        return Err(e);
    }
    stream[0].finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ishigami::{analytic_indices, ishigami_rows, ishigami_unit, ISHIGAMI_A, ISHIGAMI_B};
    use crate::sensitivity::{morris_indices, sobol_indices, sobol_indices_second_order};
    use crate::{morris, saltelli, saltelli_of};

    /// Poisson(1): mean 1, variance 1, P(0) = 1/e; every weight from the same (seed, block).
    #[test]
    fn poisson_weights_have_the_poisson_moments_and_repeat() {
        let p = PoissonWeights::new(3);
        let mut w = vec![0.0; 200];
        let (mut sum, mut squares, mut zeros, mut n) = (0.0, 0.0, 0.0, 0.0);
        for block in 0..500 {
            p.block(block, &mut w);
            for &x in &w {
                sum += x;
                squares += x * x;
                zeros += f64::from(u8::from(x == 0.0));
                n += 1.0;
            }
        }
        let mean = sum / n;
        let variance = squares / n - mean * mean;
        // 10^5 draws: sd of the mean 0.003, of the variance about 0.005, of P(0) 0.0015.
        assert!((mean - 1.0).abs() < 0.015, "{mean}");
        assert!((variance - 1.0).abs() < 0.03, "{variance}");
        assert!((zeros / n - (-1.0f64).exp()).abs() < 0.008, "{}", zeros / n);
        let mut again = vec![0.0; 200];
        p.block(17, &mut w);
        p.block(17, &mut again);
        assert_eq!(w, again);
        assert_eq!(p.draw(0), 0);
        assert_eq!(p.draw(u64::MAX), 20);
    }

    /// The streamed point estimates are the in-memory ones, to the bit.
    #[test]
    fn streamed_point_estimates_equal_the_in_memory_ones() {
        for (n, d, seed) in [(64, 3, 11), (256, 5, 2), (2, 1, 9)] {
            let rows = saltelli(n, d, seed).unwrap();
            let y: Vec<f64> = rows
                .iter()
                .map(|u| ishigami_unit(&[u[0], u[d / 2], u[d - 1]], ISHIGAMI_A, ISHIGAMI_B) + 40.0)
                .collect();
            let memory = sobol_indices(&y, d, 0.95, 100, 1).unwrap();
            let streamed = sobol_streamed(&y, d, 0.95, 100, 1).unwrap();
            for (m, s) in memory.iter().zip(&streamed) {
                assert_eq!(m.s1.to_bits(), s.s1.to_bits(), "n={n} {m:?} {s:?}");
                assert_eq!(m.st.to_bits(), s.st.to_bits(), "n={n} {m:?} {s:?}");
                assert!(s.s1_conf.is_finite() && s.st_conf.is_finite());
            }
        }
        for (n, d, seed) in [(64, 3, 11), (128, 5, 2), (2, 2, 9)] {
            let rows = saltelli_of(n, d, seed, SaltelliOrder::Second).unwrap();
            let y: Vec<f64> = rows
                .iter()
                .map(|u| ishigami_unit(&[u[0], u[d / 2], u[d - 1]], ISHIGAMI_A, ISHIGAMI_B) - 3.0)
                .collect();
            let memory = sobol_indices_second_order(&y, d, 0.95, 100, 1).unwrap();
            let streamed = sobol_streamed_of(&y, d, SaltelliOrder::Second, 0.95, 100, 1).unwrap();
            for (m, s) in memory.first.iter().zip(&streamed.first) {
                assert_eq!(m.s1.to_bits(), s.s1.to_bits(), "n={n} {m:?} {s:?}");
                assert_eq!(m.st.to_bits(), s.st.to_bits(), "n={n} {m:?} {s:?}");
            }
            assert_eq!(streamed.pairs.len(), d * (d - 1) / 2);
            for (m, s) in memory.pairs.iter().zip(&streamed.pairs) {
                assert_eq!((m.i, m.j), (s.i, s.j));
                assert_eq!(m.s2.to_bits(), s.s2.to_bits(), "n={n} {m:?} {s:?}");
                assert!(s.s2_conf.is_finite() && s.s2_conf >= 0.0, "{s:?}");
            }
        }
        for (r, d, levels, seed) in [(10, 3, 4, 21), (200, 4, 6, 3), (1, 2, 4, 5)] {
            let x = morris(r, d, levels, seed).unwrap();
            let y: Vec<f64> = x
                .iter()
                .map(|u| ishigami_unit(&[u[0], u[1 % d], u[d - 1]], ISHIGAMI_A, ISHIGAMI_B))
                .collect();
            let memory = morris_indices(&x, &y, d, r, levels, 0.95, 100, 1).unwrap();
            let streamed = morris_streamed(&x, &y, d, levels, 0.95, 100, 1).unwrap();
            for (m, s) in memory.iter().zip(&streamed) {
                assert_eq!(m.mu.to_bits(), s.mu.to_bits());
                assert_eq!(m.mu_star.to_bits(), s.mu_star.to_bits());
                assert_eq!(m.sigma.to_bits(), s.sigma.to_bits(), "{m:?} {s:?}");
            }
        }
    }

    /// A constant output gives zeros; fewer than two kept blocks is an error; a block with a
    /// NaN is dropped exactly as if it were not there.
    #[test]
    fn constant_short_and_failed_outputs() {
        let constant = sobol_streamed(&[4.2; 5 * 8], 3, 0.95, 10, 1).unwrap();
        assert!(constant.iter().all(|i| i.s1 == 0.0 && i.st_conf == 0.0));
        assert!(sobol_streamed(&[1.0; 5], 3, 0.95, 10, 1).is_err());
        let rows = saltelli(32, 3, 4).unwrap();
        let y = ishigami_rows(&rows);
        let mut failed = y.clone();
        failed[5 * 7 + 2] = f64::NAN;
        let without: Vec<f64> = y
            .chunks(5)
            .enumerate()
            .filter(|(b, _)| *b != 7)
            .flat_map(|(_, c)| c.to_vec())
            .collect();
        let a = sobol_streamed(&failed, 3, 0.95, 10, 1).unwrap();
        let b = sobol_indices(&without, 3, 0.95, 10, 1).unwrap();
        for (a, b) in a.iter().zip(&b) {
            assert_eq!((a.s1, a.st), (b.s1, b.st));
        }
    }

    /// Intervals of the right size: on i.i.d. (plain Monte Carlo) Saltelli blocks at N = 256,
    /// the nominal 95% Poisson-bootstrap intervals cover the analytic Ishigami indices about
    /// 95% of the time, and on scrambled Sobol' blocks (whose error the i.i.d. bootstrap
    /// overstates) at least that often. Coverage is counted over 200 seeds and the six
    /// indices: k = 1200 trials of p = 0.95 have a binomial sd of sqrt(k p (1 - p)) = 7.5
    /// (0.6 %); the test allows 4 sd (2.5 %), so a miscalibration to 90 % or 99 % fails it.
    /// The seeds are fixed, so the test is deterministic; the six intervals of one seed are
    /// correlated, which widens the real spread, so this checks calibration, not an exact
    /// level. Measured: i.i.d. 0.945, scrambled Sobol' 0.977 over 400 seeds.
    /// CHUTESWEEP_COVERAGE_SEEDS=N uses N seeds (about 1 s per 100 in a debug build).
    #[test]
    fn ishigami_interval_coverage_is_nominal() {
        let seeds: u64 = std::env::var("CHUTESWEEP_COVERAGE_SEEDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(200);
        let (n, d) = (256, 3);
        let exact = analytic_indices(ISHIGAMI_A, ISHIGAMI_B);
        let mut hits = [0usize; 2];
        let mut trials = 0usize;
        for seed in 0..seeds {
            // i.i.d. base samples: A and B from a 2d-dimensional Monte Carlo design.
            let base = crate::random(n, 2 * d, 1000 + seed).unwrap();
            let mut iid = Vec::with_capacity(n * (d + 2));
            for p in &base {
                let (a, b) = p.split_at(d);
                iid.push(a.to_vec());
                for i in 0..d {
                    let mut ab = a.to_vec();
                    ab[i] = b[i];
                    iid.push(ab);
                }
                iid.push(b.to_vec());
            }
            for (k, rows) in [iid, saltelli(n, d, 5000 + seed).unwrap()]
                .iter()
                .enumerate()
            {
                let indices = sobol_streamed(&ishigami_rows(rows), d, 0.95, 200, seed).unwrap();
                for (index, (s1, st)) in indices.iter().zip(exact) {
                    hits[k] += usize::from((index.s1 - s1).abs() <= index.s1_conf);
                    hits[k] += usize::from((index.st - st).abs() <= index.st_conf);
                }
            }
            trials += 2 * d;
        }
        let k = trials as f64;
        let sd = (k * 0.95 * 0.05).sqrt();
        let expected = 0.95 * k;
        let [iid, sobol] = hits.map(|h| h as f64);
        eprintln!(
            "coverage over {trials} intervals: i.i.d. {:.3}, scrambled Sobol' {:.3}",
            iid / k,
            sobol / k
        );
        assert!(
            (iid - expected).abs() <= 4.0 * sd + 1.0,
            "i.i.d. coverage {:.3} is not 0.95 (within 4 sd = {:.3})",
            iid / k,
            4.0 * sd / k
        );
        assert!(
            sobol >= expected - 4.0 * sd - 1.0,
            "scrambled Sobol' coverage {:.3} is below 0.95",
            sobol / k
        );
    }

    /// Morris mu_star intervals on Ishigami: the exact mu_star (a finite average over the
    /// grid) is covered about 95% of the time (200 seeds, two indices each, 4 binomial sd;
    /// measured 0.951 over 400 seeds).
    #[test]
    fn morris_interval_coverage_is_nominal() {
        let seeds: u64 = std::env::var("CHUTESWEEP_COVERAGE_SEEDS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(200);
        let (r, d, levels) = (100, 3, 4);
        let exact: Vec<f64> = (0..d).map(|i| exact_mu_star(i, levels)).collect();
        let (mut hits, mut trials) = (0usize, 0usize);
        for seed in 0..seeds {
            let x = morris(r, d, levels, 7000 + seed).unwrap();
            let indices =
                morris_streamed(&x, &ishigami_rows(&x), d, levels, 0.95, 200, seed).unwrap();
            for (index, e) in indices.iter().zip(&exact) {
                // x2's |EE| is the same in every trajectory with 4 levels: no spread at all.
                if index.mu_star_conf < 1e-9 {
                    continue;
                }
                hits += usize::from((index.mu_star - e).abs() <= index.mu_star_conf);
                trials += 1;
            }
        }
        let k = trials as f64;
        let sd = (k * 0.95 * 0.05).sqrt();
        eprintln!(
            "Morris coverage over {trials} intervals: {:.3}",
            hits as f64 / k
        );
        assert!(
            (hits as f64 - 0.95 * k).abs() <= 4.0 * sd + 1.0,
            "coverage {:.3}",
            hits as f64 / k
        );
    }

    /// E|EE_i| of Ishigami under the Morris design (as in the parent module's tests).
    fn exact_mu_star(factor: usize, levels: usize) -> f64 {
        let delta = crate::morris_delta(levels).unwrap();
        let grid = |k: usize| k as f64 / (levels - 1) as f64;
        let half = levels / 2;
        let (mut total, mut count) = (0.0, 0.0);
        for low in 0..half {
            for a in 0..levels {
                for b in 0..levels {
                    let others: Vec<usize> = (0..3).filter(|&j| j != factor).collect();
                    let mut u = [0.0; 3];
                    u[others[0]] = grid(a);
                    u[others[1]] = grid(b);
                    u[factor] = grid(low);
                    let y_low = ishigami_unit(&u, ISHIGAMI_A, ISHIGAMI_B);
                    u[factor] = grid(low + half);
                    let y_high = ishigami_unit(&u, ISHIGAMI_A, ISHIGAMI_B);
                    total += ((y_high - y_low) / delta).abs();
                    count += 1.0;
                }
            }
        }
        total / count
    }
}
