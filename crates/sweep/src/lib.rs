//! sweep: turns a study file into many sim-core runs, run in parallel, and Parquet tables.
//!
//! Data flow: study file -> [`study::Study`] (validated) -> [`plan::Plan`] (run k's values,
//! from the seed and k) -> [`evaluate`] (one run: case, simulation, [`metrics`]) -> [`output`]
//! (Parquet parts) -> [`dataset`] (final tables, one file or a partitioned dataset) ->
//! [`indices`] (Sobol/Morris, streamed, with the estimators of the `design` crate; polynomial
//! chaos indices of sampled designs from the `surrogate` crate, [`pce_indices`]) and
//! [`manifest`]. [`summary`] says what a finished study found; [`folder`] keeps one writer
//! per output folder and [`owned`] names what the tools write in one; [`console`] prints without panicking on a closed pipe; [`error`] is the
//! one error type of this crate and of the `report`, `fit` and `cli` crates (its variant
//! decides the exit code).
#![warn(missing_docs)]

pub mod case_run;
pub mod console;
pub mod dataset;
pub mod error;
pub mod evaluate;
pub mod folder;
pub mod indices;
pub mod manifest;
pub mod merge;
pub mod metrics;
pub mod output;
pub mod owned;
pub mod paths;
pub mod pce_indices;
pub mod plan;
pub mod runner;
pub mod slurm;
pub mod study;
pub mod summary;
