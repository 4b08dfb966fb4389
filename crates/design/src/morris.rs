//! Morris elementary-effects design (one-at-a-time random trajectories on a level grid).
//!
//! Morris (1991), "Factorial sampling plans for preliminary computational experiments",
//! Technometrics 33(2), as implemented by SALib's `morris.sample(problem, N, num_levels)` without
//! optimal-trajectory selection: each trajectory starts at a random grid point and moves one
//! factor at a time, in random order, by +-delta.

use super::rng::{DesignRng, MORRIS_DOMAIN};
use super::{check_shape, reserve_rows, DesignError};

/// Morris step `delta = p / (2 (p - 1))` for `p` levels (Morris 1991, the choice that makes
/// every level equally likely; SALib's `_compute_delta`).
///
/// # Errors
/// [`DesignError::InvalidLevels`] unless `levels` is even and at least 2.
pub fn morris_delta(levels: usize) -> Result<f64, DesignError> {
    check_levels(levels)?;
    Ok(levels as f64 / (2.0 * (levels - 1) as f64))
}

/// Number of rows of a [`morris`] design: `trajectories * (d + 1)`, overflow checked.
///
/// # Errors
/// [`DesignError::TooLarge`] on overflow.
pub fn morris_len(trajectories: usize, d: usize) -> Result<usize, DesignError> {
    d.checked_add(1)
        .and_then(|per_trajectory| trajectories.checked_mul(per_trajectory))
        .ok_or_else(|| DesignError::TooLarge {
            what: format!("{trajectories} Morris trajectories of {d} factors overflow usize"),
        })
}

/// Morris design: `trajectories` trajectories of `d + 1` rows each, `trajectories * (d + 1)`
/// rows in total, with every coordinate on the grid {0, 1/(p-1), ..., 1} for `p = levels`.
///
/// Per trajectory (Morris 1991; SALib `_generate_trajectory`):
/// 1. a base level x*_i uniform on the lower half of the grid {0, ..., (p/2 - 1)/(p-1)} for each
///    factor i, and a direction D_i = +1 or -1 with equal probability;
/// 2. the starting row has factor i at x*_i if D_i = +1 and at x*_i + delta otherwise;
/// 3. a uniformly random order of the factors; row k+1 is row k with the k-th factor of that
///    order moved by D_i * delta (delta = p / (2 (p-1)), i.e. p/2 grid steps).
///
/// So each step changes exactly one factor, every factor exactly once per trajectory, and every
/// coordinate is uniformly distributed over all p levels. Trajectory t draws from stream t of
/// the design (`rng.rs`), so it depends on the seed and t alone ([`morris_trajectory`]); draw
/// order within it: the d base levels, then the d directions, then the Fisher-Yates shuffle of
/// the factor order.
///
/// # Errors
/// [`DesignError::ZeroCount`] (no trajectories), [`DesignError::ZeroDimensions`],
/// [`DesignError::InvalidLevels`] (odd or < 2), [`DesignError::TooLarge`].
pub fn morris(
    trajectories: usize,
    d: usize,
    levels: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>, DesignError> {
    check_shape(trajectories, d, "trajectories")?;
    check_levels(levels)?;
    let total_rows = morris_len(trajectories, d)?;
    let mut rows = reserve_rows(total_rows)?;
    let mut trajectory = MorrisTrajectory::new(d, levels)?;
    for t in 0..trajectories as u64 {
        trajectory.generate(seed, t);
        rows.extend((0..=d).map(|step| trajectory.row(step)));
    }
    Ok(rows)
}

/// Trajectory `t` (its d + 1 rows) of the Morris design seeded with `seed`; equal to rows
/// `t (d + 1) .. (t + 1) (d + 1)` of [`morris`] for any number of trajectories.
///
/// # Errors
/// [`DesignError::ZeroDimensions`], [`DesignError::InvalidLevels`].
pub fn morris_trajectory(
    t: u64,
    d: usize,
    levels: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>, DesignError> {
    let mut trajectory = MorrisTrajectory::new(d, levels)?;
    trajectory.generate(seed, t);
    Ok((0..=d).map(|step| trajectory.row(step)).collect())
}

/// One Morris trajectory as integer grid levels: its start and the order and direction of
/// its moves, from which any of its rows follows in O(d).
#[derive(Debug, Clone)]
pub struct MorrisTrajectory {
    levels: usize,
    start: Vec<usize>,
    moves_up: Vec<bool>,
    order: Vec<usize>,
}

impl MorrisTrajectory {
    /// Room for a trajectory of `d` factors on `levels` levels.
    pub fn new(d: usize, levels: usize) -> Result<Self, DesignError> {
        if d == 0 {
            return Err(DesignError::ZeroDimensions);
        }
        check_levels(levels)?;
        Ok(Self {
            levels,
            start: vec![0; d],
            moves_up: vec![false; d],
            order: (0..d).collect(),
        })
    }

    /// Draws trajectory `t` of the design seeded with `seed` (see [`morris`]).
    pub fn generate(&mut self, seed: u64, t: u64) {
        let half = self.levels / 2;
        let mut rng = DesignRng::for_stream(seed, MORRIS_DOMAIN, t);
        for base in self.start.iter_mut() {
            *base = rng.below_usize(half);
        }
        for up in self.moves_up.iter_mut() {
            *up = rng.coin();
        }
        for (base, &up) in self.start.iter_mut().zip(&self.moves_up) {
            if !up {
                *base += half;
            }
        }
        self.order
            .iter_mut()
            .enumerate()
            .for_each(|(i, slot)| *slot = i);
        rng.shuffle(&mut self.order);
    }

    /// Row `step` (0..=d) in unit coordinates: the start with the first `step` factors of the
    /// order moved. Coordinates come from integer levels, so they sit exactly on the grid.
    pub fn row(&self, step: usize) -> Vec<f64> {
        let half = self.levels / 2;
        let grid_step_count = (self.levels - 1) as f64;
        let mut level = self.start.clone();
        for &factor in &self.order[..step] {
            if self.moves_up[factor] {
                level[factor] += half;
            } else {
                level[factor] -= half;
            }
        }
        level.iter().map(|&l| l as f64 / grid_step_count).collect()
    }
}

/// Morris levels must be even and at least 2 (SALib only warns about odd levels).
pub(crate) fn check_levels(levels: usize) -> Result<(), DesignError> {
    if levels < 2 || !levels.is_multiple_of(2) {
        return Err(DesignError::InvalidLevels { levels });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Layout of a Morris (1991) design as SALib builds it: r(d+1) rows; within a trajectory
    /// each step changes exactly one coordinate, by exactly +-delta; every factor moves once;
    /// every coordinate lies on the grid {0, 1/(p-1), ..., 1}.
    #[test]
    fn morris_layout() {
        for &(r, d, p) in &[(1, 1, 2), (10, 4, 4), (25, 7, 6), (8, 3, 10)] {
            let rows = morris(r, d, p, 17).unwrap();
            assert_eq!(rows.len(), r * (d + 1));
            assert_eq!(morris_len(r, d).unwrap(), rows.len());
            let delta = morris_delta(p).unwrap();
            for trajectory in rows.chunks(d + 1) {
                let mut moved = vec![0; d];
                for step in trajectory.windows(2) {
                    let changed: Vec<usize> =
                        (0..d).filter(|&i| step[0][i] != step[1][i]).collect();
                    assert_eq!(changed.len(), 1, "{step:?}");
                    let i = changed[0];
                    let size = (step[1][i] - step[0][i]).abs();
                    assert!((size - delta).abs() < 1e-12, "step {size} vs delta {delta}");
                    moved[i] += 1;
                }
                assert!(moved.iter().all(|&m| m == 1), "{moved:?}");
                for x in trajectory.iter().flatten() {
                    let level = x * (p - 1) as f64;
                    assert!((0.0..=1.0).contains(x));
                    assert_eq!(level, level.round(), "{x} is off the {p}-level grid");
                }
            }
        }
    }

    /// Every level is used with equal probability (Morris 1991's reason for delta = p/(2(p-1))):
    /// with 4 levels and 4000 trajectories x 3 factors x 4 rows, each level gets ~25%
    /// (binomial sd of the share ~0.4%; tolerance 2%).
    #[test]
    fn morris_levels_are_equally_likely() {
        let (r, d, p) = (4000, 3, 4);
        let rows = morris(r, d, p, 3).unwrap();
        let mut counts = [0usize; 4];
        for x in rows.iter().flatten() {
            counts[(x * 3.0).round() as usize] += 1;
        }
        let total = (r * d * (d + 1)) as f64;
        for count in counts {
            assert!((count as f64 / total - 0.25).abs() < 0.02, "{counts:?}");
        }
    }

    /// SALib's `_compute_delta`: p / (2 (p - 1)); 4 levels give 2/3.
    #[test]
    fn delta_values() {
        assert_eq!(morris_delta(4).unwrap(), 4.0 / 6.0);
        assert_eq!(morris_delta(2).unwrap(), 1.0);
        assert_eq!(morris_delta(10).unwrap(), 10.0 / 18.0);
    }

    /// Trajectory t depends on the seed and t alone.
    #[test]
    fn trajectories_are_computed_by_index() {
        let (d, p) = (5, 6);
        let whole = morris(40, d, p, 12).unwrap();
        assert_eq!(
            &whole[..10 * (d + 1)],
            morris(10, d, p, 12).unwrap().as_slice()
        );
        for t in [0usize, 1, 17, 39] {
            let alone = morris_trajectory(t as u64, d, p, 12).unwrap();
            assert_eq!(alone.as_slice(), &whole[t * (d + 1)..(t + 1) * (d + 1)]);
        }
        assert_ne!(
            morris_trajectory(0, d, p, 12).unwrap(),
            morris_trajectory(1, d, p, 12).unwrap()
        );
    }

    #[test]
    fn determinism_same_seed_same_bits_other_seed_other_points() {
        let bits =
            |v: Vec<Vec<f64>>| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(
            bits(morris(10, 4, 4, 1).unwrap()),
            bits(morris(10, 4, 4, 1).unwrap())
        );
        assert_ne!(
            bits(morris(10, 4, 4, 1).unwrap()),
            bits(morris(10, 4, 4, 2).unwrap())
        );
    }

    #[test]
    fn impossible_settings_are_errors() {
        assert_eq!(
            morris(0, 3, 4, 1),
            Err(DesignError::ZeroCount {
                what: "trajectories"
            })
        );
        assert_eq!(morris(5, 0, 4, 1), Err(DesignError::ZeroDimensions));
        for levels in [0, 1, 3, 5] {
            assert_eq!(
                morris(5, 3, levels, 1),
                Err(DesignError::InvalidLevels { levels })
            );
        }
        assert!(morris(usize::MAX, 3, 4, 1).is_err());
        assert!(morris_delta(7).unwrap_err().to_string().contains("even"));
    }
}
