//! Sizes a study may have: limits that keep a mistyped number from exhausting memory or
//! running for ever, refused before anything is written.

/// Most runs one study may plan (all shards together). A plan computes run k's values from
/// the seed and k alone, so a shard pays only for its own runs whatever the study plans; the
/// cap keeps a mistyped `samples` from planning centuries of runs, and `lhs`, generated
/// whole, has its own cap ([`LHS_MAX_RUNS`]).
pub const MAX_RUNS: usize = 10_000_000_000;

/// Most bootstrap resamples of sensitivity intervals (SALib's default is 100).
pub const MAX_RESAMPLES: usize = 100_000;

/// Most runs a polynomial chaos study may fit (`sensitivity = "pce"`): the expansion is
/// fitted in memory, one design matrix of runs x candidate terms at a time (at most 2 x 10^7
/// elements), and a surrogate earns its keep on small designs; Saltelli's estimators, which
/// stream, are the tool for more runs.
pub const PCE_MAX_RUNS: usize = 20_000;

/// Most bootstrap resamples of a polynomial chaos study: each one refits every metric's
/// expansion.
pub const PCE_MAX_RESAMPLES: usize = 1_000;

/// Most sums (resamples x parameter pairs) the second-order bootstrap keeps per metric (8
/// bytes each: 80 MB).
pub const MAX_PAIR_SUMS: usize = 10_000_000;

/// Most runs of a Latin hypercube. Its column permutations couple all its runs, so it cannot
/// be computed run by run: every process, every shard included, generates it whole, 8 bytes
/// per value (10^7 runs of 10 parameters: 800 MB).
pub const LHS_MAX_RUNS: usize = 10_000_000;

/// Why a Latin hypercube of `runs` runs is refused (the study check and the plan say the
/// same).
pub fn lhs_too_large(runs: usize) -> String {
    format!(
        "sampler \"lhs\" plans {runs} runs, more than {LHS_MAX_RUNS}: a Latin hypercube's permutations couple all its runs, so every process (each shard too) generates it whole; use sampler \"random\" (run by run, up to {MAX_RUNS} runs) for more"
    )
}

/// Most worker threads (`--threads`) per core this process may use. The runs are CPU-bound,
/// so threads beyond the cores only wait, and idle worker threads spin looking for work:
/// measured on 2 cores, a one-run study took 0.2 s with 32 threads, 1 s with 256, 12 s with
/// 1,024, and did not finish in a minute with 3,000 (10,000 hung).
pub const MAX_THREADS_PER_CORE: usize = 16;

/// The worker threads of a run of `sweep` or `fit`: `requested` (`--threads`), or one per
/// core this process may use; refused outside 1 to [`MAX_THREADS_PER_CORE`] per core, with
/// the reason. Results do not depend on it (docs/reliability.md).
pub fn worker_threads(requested: Option<usize>) -> Result<usize, sim_core::InputError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let most = MAX_THREADS_PER_CORE * cores;
    match requested {
        None => Ok(cores),
        Some(0) => Err(sim_core::InputError::new("--threads: expected at least 1")),
        Some(n) if n > most => Err(sim_core::InputError::new(format!(
            "--threads {n}: expected at most {most} ({MAX_THREADS_PER_CORE} per core of the {cores} this process may use): the runs are CPU-bound, so more threads only wait, and thousands of idle threads spinning for work stall the study; the results do not depend on the thread count"
        ))),
        Some(n) => Ok(n),
    }
}
