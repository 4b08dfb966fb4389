//! design: experimental designs on the unit hypercube, the distributions that map them to
//! parameter values, and the sensitivity estimators ([`sensitivity`]) that read a model's
//! outputs in the designs' row order (SALib's `sample` and `analyze` pairs). Pure
//! arithmetic: no files, no threads.
//!
//! Designs return rows of coordinates in [0, 1)^d (Morris designs use the closed grid
//! {0, 1/(p-1), ..., 1}); [`scale_samples`] turns them into parameter values through each
//! parameter's [`Distribution`], as SALib's `scale_samples` does.
//!
//! | design                       | SALib / Dakota equivalent                          |
//! |------------------------------|----------------------------------------------------|
//! | [`random`]                   | Monte Carlo (`random` sampling, Dakota `random`)   |
//! | [`lhs`]                      | `latin.sample`, Dakota `lhs`                        |
//! | [`grid_indices`]             | full factorial (`itertools.product`)               |
//! | [`sobol`]                    | `scipy.stats.qmc.Sobol(scramble=True)`             |
//! | [`saltelli`]                 | `sobol.sample(..., calc_second_order=False)`       |
//! | [`saltelli_of`] (second order) | `sobol.sample(..., calc_second_order=True)`      |
//! | [`morris`]                   | `morris.sample` (no optimal trajectories)          |
//!
//! Determinism: no threads and no platform maths, so the same arguments give bit-identical
//! rows on any machine. Every design but the Latin hypercube gives its point k from the seed
//! and k alone, so a shard of a study computes only its own runs: Monte Carlo point k from
//! its own stream of the seeded generator (`rng.rs`), grid point k from the mixed-radix digits
//! of k, Sobol' and Saltelli point k by direct construction from the Gray code of k, Morris
//! trajectory t from its own stream. The Latin hypercube's column permutations couple all its
//! points, so it is generated whole, sequentially from one generator.

#![warn(missing_docs)]

mod distributions;
mod error;
mod grid;
pub mod ishigami;
mod joe_kuo;
mod monte_carlo;
mod morris;
pub mod rng;
mod saltelli;
pub mod sensitivity;
mod sobol;

pub use distributions::{normal_cdf, normal_quantile, scale_samples, Distribution};
pub use error::DesignError;
pub use grid::{grid_indices, grid_len, grid_point};
pub use monte_carlo::{lhs, lhs_flat, random, random_point};
pub use morris::{morris, morris_delta, morris_len, morris_trajectory};
pub use saltelli::{saltelli, saltelli_len, saltelli_len_of, saltelli_of, SaltelliOrder};
pub use sobol::{sobol, sobol_unscrambled, SobolSequence, SOBOL_MAX_DIMENSION};

pub use morris::MorrisTrajectory;
pub use saltelli::{saltelli_row, saltelli_row_of, saltelli_sequence};

pub(crate) use morris::check_levels;

/// Rejects empty designs and designs whose `n * d` coordinates overflow `usize`.
fn check_shape(n: usize, d: usize, what: &'static str) -> Result<(), DesignError> {
    if n == 0 {
        return Err(DesignError::ZeroCount { what });
    }
    if d == 0 {
        return Err(DesignError::ZeroDimensions);
    }
    n.checked_mul(d).ok_or_else(|| DesignError::TooLarge {
        what: format!("{n} {what} x {d} dimensions overflow usize"),
    })?;
    Ok(())
}

/// An empty row vector with room for `rows` rows, or an error instead of the allocation panic
/// (`Vec::with_capacity` aborts on capacity overflow; `try_reserve_exact` reports it).
fn reserve_rows<T>(rows: usize) -> Result<Vec<T>, DesignError> {
    let mut table = Vec::new();
    table
        .try_reserve_exact(rows)
        .map_err(|error| DesignError::TooLarge {
            what: format!("cannot allocate {rows} rows: {error}"),
        })?;
    Ok(table)
}
