//! cli: the `sweep` and `fit` command lines: their arguments, what they print and their exit
//! codes. The libraries below (`sweep`, `report`, `fit`) return typed errors and print
//! nothing but warnings; this crate turns their results into text and exit codes.
//!
//! Exit codes, shared by both commands ([`exit`]): 0 success; 1 finished but some runs
//! failed (or, for `fit`, some target was not met); 2 bad input, or an output folder another
//! process is using (nothing was run or written); 3 any other error (I/O, a full disk, an
//! internal fault).
#![warn(missing_docs)]

pub mod exit;
pub mod fit_command;
pub mod sweep_command;
