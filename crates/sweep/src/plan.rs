//! From a study to its runs: run k's id, seed and parameter values, computed from the study
//! seed and k alone (for every sampler but the Latin hypercube), so a shard plans only its
//! own runs, a study can plan far more runs than fit in memory, and nothing depends on the
//! thread count, the order of the runs or the shard split.

use crate::study::{InputError, ParamValue, Parameter, SamplerKind, Study};
use design::{MorrisTrajectory, SaltelliOrder, SobolSequence};

pub use design::rng::splitmix64;

/// The seed of run `run_id` of a study seeded with `study_seed`.
pub fn run_seed(study_seed: u64, run_id: u64) -> u64 {
    splitmix64(splitmix64(study_seed) ^ run_id)
}

/// The version of the way a sampler draws its values, recorded in `manifest.json`, in
/// `.parts/state.json` and in every table's key-value metadata (`chutesweep.design_version`),
/// so that a resume or a merge never joins runs drawn two different ways.
///
/// * 1: the designs of chutesweep 0.1 (a folder without the field is version 1);
/// * 2, `random` and `morris`: Monte Carlo point k and Morris trajectory t come from their own
///   streams of the generator, keyed by the seed and k (or t), instead of one stream drawn
///   in order. Same distributions, other numbers (docs/study-file.md, "Changes").
///
/// Grid, list, single, Sobol (Saltelli) and Latin hypercube values are unchanged: the grid and
/// Saltelli designs always were functions of k, the Latin hypercube is still drawn whole.
pub fn design_version(sampler: SamplerKind) -> u32 {
    match sampler {
        SamplerKind::Random | SamplerKind::Morris => 2,
        _ => 1,
    }
}

/// [`design_version`] of a sampler named as manifest.json records it (`None` for an unknown
/// name).
pub fn design_version_named(name: &str) -> Option<u32> {
    use SamplerKind::*;
    [Single, List, Grid, Random, Lhs, Sobol, Morris]
        .into_iter()
        .find(|s| s.name() == name)
        .map(design_version)
}

/// The design version of a folder written before versions were recorded.
pub const FIRST_DESIGN_VERSION: u32 = 1;

pub use crate::study::limits::{lhs_too_large, LHS_MAX_RUNS};

/// How the runs of a study are chosen: a few numbers (the seed, the level counts, the Sobol'
/// direction numbers), or for a Latin hypercube its whole table.
#[derive(Debug, Clone)]
enum Design {
    Single,
    List(Vec<Vec<ParamValue>>),
    Grid {
        counts: Vec<usize>,
    },
    Random {
        seed: u64,
    },
    Lhs {
        unit: Vec<f64>,
    },
    Saltelli {
        sequence: SobolSequence,
        order: SaltelliOrder,
    },
    Morris {
        seed: u64,
        levels: usize,
    },
}

/// The runs of a study, by run_id: [`Plan::row`] computes run k's parameter values on demand.
/// Building a plan costs O(parameters) for every sampler but `lhs` (see [`LHS_MAX_RUNS`]).
#[derive(Debug, Clone)]
pub struct Plan {
    runs: usize,
    parameters: Vec<Parameter>,
    design: Design,
}

impl Plan {
    /// The plan of a study; errors are impossible designs (already excluded by `Study::load`,
    /// reported again here rather than trusted), as input errors of the study file.
    pub fn new(study: &Study) -> Result<Plan, InputError> {
        let d = study.parameters.len();
        let n = study.section.samples.unwrap_or(0);
        let seed = study.section.seed;
        let e = |e: design::DesignError| InputError::whole(&study.file, e.to_string());
        let design = match study.sampler {
            SamplerKind::Single => Design::Single,
            SamplerKind::List => Design::List(study.list_rows.clone()),
            SamplerKind::Grid => {
                let counts = study
                    .parameters
                    .iter()
                    .map(|p| {
                        p.grid_len().ok_or_else(|| {
                            InputError::whole(&study.file, format!("{}: not a grid factor", p.path))
                        })
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                design::grid_len(&counts).map_err(e)?;
                Design::Grid { counts }
            }
            SamplerKind::Random => {
                if d == 0 {
                    return Err(e(design::DesignError::ZeroDimensions));
                }
                if n == 0 {
                    return Err(e(design::DesignError::ZeroCount { what: "samples" }));
                }
                Design::Random { seed }
            }
            SamplerKind::Lhs => {
                if n > LHS_MAX_RUNS {
                    return Err(InputError::whole(&study.file, lhs_too_large(n)));
                }
                Design::Lhs {
                    unit: design::lhs_flat(n, d, seed).map_err(e)?,
                }
            }
            SamplerKind::Sobol => Design::Saltelli {
                sequence: design::saltelli_sequence(n, d, seed).map_err(e)?,
                order: if study.section.second_order {
                    SaltelliOrder::Second
                } else {
                    SaltelliOrder::First
                },
            },
            SamplerKind::Morris => {
                MorrisTrajectory::new(d, study.levels).map_err(e)?;
                if n == 0 {
                    return Err(e(design::DesignError::ZeroCount {
                        what: "trajectories",
                    }));
                }
                Design::Morris {
                    seed,
                    levels: study.levels,
                }
            }
        };
        Ok(Plan {
            runs: study.planned_runs(),
            parameters: study.parameters.clone(),
            design,
        })
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.runs
    }

    /// Whether the plan has no runs.
    pub fn is_empty(&self) -> bool {
        self.runs == 0
    }

    /// The unit-hypercube coordinates of run `run_id` for the sampled designs (random, lhs,
    /// sobol, morris; Morris coordinates on its level grid), `None` for single, list and grid.
    pub fn unit_row(&self, run_id: u64) -> Option<Vec<f64>> {
        let d = self.parameters.len();
        match &self.design {
            Design::Single | Design::List(_) | Design::Grid { .. } => None,
            Design::Random { seed } => {
                let mut point = vec![0.0; d];
                design::random_point(*seed, run_id, &mut point);
                Some(point)
            }
            Design::Lhs { unit } => {
                let start = usize::try_from(run_id).ok()?.checked_mul(d)?;
                unit.get(start..start + d).map(<[f64]>::to_vec)
            }
            Design::Saltelli { sequence, order } => {
                Some(design::saltelli_row_of(sequence, run_id, *order))
            }
            Design::Morris { seed, levels } => {
                let per_trajectory = d as u64 + 1;
                let mut trajectory = MorrisTrajectory::new(d, *levels).ok()?;
                trajectory.generate(*seed, run_id / per_trajectory);
                Some(trajectory.row((run_id % per_trajectory) as usize))
            }
        }
    }

    /// The unit coordinates of Morris trajectory `t` (its d + 1 rows); `None` for the other
    /// samplers.
    pub fn morris_trajectory(&self, t: u64) -> Option<Vec<Vec<f64>>> {
        match &self.design {
            Design::Morris { seed, levels } => {
                design::morris_trajectory(t, self.parameters.len(), *levels, *seed).ok()
            }
            _ => None,
        }
    }

    /// The parameter values of run `run_id`, in the study's parameter order. An error (a
    /// coordinate outside a distribution's support) is that run's failure, not the study's.
    pub fn row(&self, run_id: u64) -> Result<Vec<ParamValue>, String> {
        let index = usize::try_from(run_id).map_err(|_| format!("run_id {run_id} out of range"))?;
        if index >= self.runs {
            return Err(format!(
                "run_id {run_id} is outside the plan of {} runs",
                self.runs
            ));
        }
        match &self.design {
            Design::Single => Ok(Vec::new()),
            Design::List(rows) => Ok(rows[index].clone()),
            Design::Grid { counts } => {
                let digits = design::grid_point(run_id, counts);
                self.parameters
                    .iter()
                    .zip(digits)
                    .map(|(p, i)| {
                        p.grid_value(i)
                            .ok_or_else(|| format!("{}: no grid level {i}", p.path))
                    })
                    .collect()
            }
            Design::Morris { .. } => {
                let unit = self.unit_row(run_id).unwrap_or_default();
                Ok(self
                    .parameters
                    .iter()
                    .zip(&unit)
                    .map(|(p, &x)| p.at_level(x))
                    .collect())
            }
            Design::Random { .. } | Design::Lhs { .. } | Design::Saltelli { .. } => {
                let unit = self.unit_row(run_id).unwrap_or_default();
                self.parameters
                    .iter()
                    .zip(&unit)
                    .map(|(p, &x)| p.at_unit(x))
                    .collect()
            }
        }
    }
}

/// A share of a study's runs: shard `index` of `count` takes the contiguous run_ids
/// [index * n / count, (index + 1) * n / count), so merged shards concatenate in order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The run_id range of this shard in a plan of `n` runs.
    pub fn range(&self, n: usize) -> std::ops::Range<usize> {
        let (k, c) = (self.index as u128, self.count as u128);
        let n = n as u128;
        ((k * n / c) as usize)..(((k + 1) * n / c) as usize)
    }

    /// Parses "K/N" (0-based K).
    pub fn parse(text: &str) -> Result<Shard, InputError> {
        let (k, n) = text.split_once('/').ok_or_else(|| {
            InputError::new(format!(
                "--shard: expected K/N (e.g. 0/4) or auto, got {text:?}"
            ))
        })?;
        let index: usize = k.trim().parse().map_err(|_| {
            InputError::new(format!(
                "--shard: K in K/N must be a whole number, got {k:?}"
            ))
        })?;
        let count: usize = n.trim().parse().map_err(|_| {
            InputError::new(format!(
                "--shard: N in K/N must be a whole number, got {n:?}"
            ))
        })?;
        if count == 0 || index >= count {
            return Err(InputError::new(format!(
                "--shard: need 0 <= K < N (shards are numbered from 0), got {index}/{count}"
            )));
        }
        Ok(Shard { index, count })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs_in_order() {
        for n in [0, 1, 7, 100, 1001] {
            for count in [1, 2, 3, 8] {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(n);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, n);
            }
        }
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("x/3").is_err());
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    }

    #[test]
    fn run_seeds_differ_and_repeat() {
        assert_eq!(run_seed(7, 3), run_seed(7, 3));
        assert_ne!(run_seed(7, 3), run_seed(7, 4));
        assert_ne!(run_seed(7, 3), run_seed(8, 3));
    }
}
