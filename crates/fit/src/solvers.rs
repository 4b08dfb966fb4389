//! The optimisers: argmin's, driven through one `Executor` chain each with an observer for
//! progress, and the surrogate solver of [`crate::search`]. An interrupted calibration is
//! continued by running its solver again from the start against the journal of evaluations
//! (`crate::calibrate`): every solver here is deterministic, so it retraces its path.
//!
//! Bounds: Nelder-Mead and Gauss-Newton work on unbounded internal coordinates z with
//! x = low + (high - low) (1 + sin z) / 2 (the transform of MINUIT, James & Roos 1975), so
//! every trial point lies inside the bounds; the particle swarm takes the bounds directly.

use crate::config::SolverKind;
use crate::objective::{Objective, Stop, FAILED_COST};
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Error, Executor, Jacobian, Operator, State, KV};
use argmin::solver::gaussnewton::GaussNewton;
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use nalgebra::{DMatrix, DVector};
use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// How the optimiser ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    /// Human-readable reason.
    pub reason: String,
    /// Whether every target was met.
    pub targets_met: bool,
}

/// The sine transform between internal z and bounded x.
#[derive(Debug, Clone)]
pub struct Bounds {
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
}

impl Bounds {
    /// x(z).
    fn to_x(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(z, (lo, hi))| lo + (hi - lo) * 0.5 * (1.0 + z.sin()))
            .collect()
    }

    /// z(x), the branch in [-pi/2, pi/2].
    fn to_z(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.low.iter().zip(&self.high))
            .map(|(x, (lo, hi))| (2.0 * (x - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin())
            .collect()
    }
}

/// Nelder-Mead's view: cost of internal coordinates.
struct Transformed<'o, 'a> {
    objective: &'o Objective<'a>,
    bounds: Bounds,
}

impl CostFunction for Transformed<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.objective.evaluation_at(&self.bounds.to_x(z))?.cost)
    }
}

/// The particle swarm's view: cost of bounded x; a swarm step is evaluated in parallel.
struct Direct<'o, 'a> {
    objective: &'o Objective<'a>,
}

impl CostFunction for Direct<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.objective.evaluation_at(x)?.cost)
    }
    fn bulk_cost<P>(&self, params: &[P]) -> Result<Vec<f64>, Error>
    where
        P: std::borrow::Borrow<Vec<f64>>,
    {
        let xs: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        Ok(self
            .objective
            .evaluations_at(&xs)?
            .iter()
            .map(|e| e.cost)
            .collect())
    }
}

/// Gauss-Newton's view: weighted residuals of internal coordinates and their Jacobian.
struct LeastSquares<'o, 'a> {
    objective: &'o Objective<'a>,
    bounds: Bounds,
}

/// Forward-difference step in internal coordinates (rad): about 1 % of a bound's range at
/// the centre, large against the noise of period estimates, small against their curvature.
const JACOBIAN_STEP: f64 = 0.02;

impl Operator for LeastSquares<'_, '_> {
    type Param = DVector<f64>;
    type Output = DVector<f64>;
    fn apply(&self, z: &DVector<f64>) -> Result<DVector<f64>, Error> {
        let e = self
            .objective
            .evaluation_at(&self.bounds.to_x(z.as_slice()))?;
        Ok(DVector::from_vec(e.residuals))
    }
}

impl Jacobian for LeastSquares<'_, '_> {
    type Param = DVector<f64>;
    type Jacobian = DMatrix<f64>;
    fn jacobian(&self, z: &DVector<f64>) -> Result<DMatrix<f64>, Error> {
        let n = z.len();
        let mut points = vec![z.as_slice().to_vec()];
        for j in 0..n {
            let mut zj = z.as_slice().to_vec();
            // Step away from the nearer stationary point of the sine transform.
            zj[j] += if zj[j] > 0.0 {
                -JACOBIAN_STEP
            } else {
                JACOBIAN_STEP
            };
            points.push(zj);
        }
        let xs: Vec<Vec<f64>> = points.iter().map(|p| self.bounds.to_x(p)).collect();
        let evals = self.objective.evaluations_at(&xs)?;
        let r0 = DVector::from_vec(evals[0].residuals.clone());
        let mut jac = DMatrix::zeros(r0.len(), n);
        for j in 0..n {
            let dz = points[j + 1][j] - z[j];
            let rj = DVector::from_vec(evals[j + 1].residuals.clone());
            jac.set_column(j, &((rj - &r0) / dz));
        }
        Ok(jac)
    }
}

/// Prints one line per solver iteration (the per-evaluation line is the progress bar's).
struct IterationLog {
    bar: indicatif::ProgressBar,
}

impl<I: State<Float = f64>> Observe<I> for IterationLog {
    fn observe_iter(&mut self, state: &I, _kv: &KV) -> Result<(), Error> {
        self.bar.println(format!(
            "iteration {:>3}: best cost {:.5e}",
            state.get_iter(),
            state.get_best_cost()
        ));
        Ok(())
    }
}

/// The termination of one of our own stops.
fn stopped(stop: Stop) -> Termination {
    match stop {
        Stop::TargetsMet => Termination {
            reason: "targets met: every target within its tolerance".into(),
            targets_met: true,
        },
        Stop::Budget => Termination {
            reason: "max_evaluations reached".into(),
            targets_met: false,
        },
    }
}

/// Reads why argmin stopped: our own stops come back as errors.
fn termination<T, S: State>(
    result: Result<argmin::core::OptimizationResult<T, impl Sized, S>, Error>,
) -> Result<Termination, Error> {
    match result {
        Ok(r) => Ok(Termination {
            reason: format!("solver: {}", r.state().get_termination_status()),
            targets_met: false,
        }),
        Err(e) => match e.downcast_ref::<Stop>() {
            Some(stop) => Ok(stopped(*stop)),
            None => Err(e),
        },
    }
}

/// What a solver needs besides the objective.
#[derive(Debug, Clone)]
pub struct SolverOptions {
    /// Which solver.
    pub kind: SolverKind,
    /// Seed (particle swarm, surrogate designs).
    pub seed: u64,
    /// Swarm size (particle swarm).
    pub particles: Option<usize>,
    /// The surrogate solver's settings.
    pub search: Option<crate::search::SearchSettings>,
}

/// Runs the chosen solver until the targets are met, the budget is spent or it converges.
pub fn run(
    options: &SolverOptions,
    objective: &Objective,
    bar: indicatif::ProgressBar,
) -> sweep::error::Result<Termination> {
    let (kind, seed, particles) = (options.kind, options.seed, options.particles);
    if kind == SolverKind::Surrogate {
        let settings = options.search.clone().unwrap_or_else(|| {
            let space = objective.space();
            crate::search::SearchSettings::defaults(
                space.dim(),
                objective.max_evaluations(),
                1,
                seed,
            )
        });
        return crate::search::run(objective, &settings);
    }
    // argmin speaks its own error type; ours are translated once, at the end.
    let outcome = (|| -> Result<Termination, Error> {
        let space = objective.space();
        let bounds = Bounds {
            low: space.low.clone(),
            high: space.high.clone(),
        };
        let x0 = space.initial.clone();
        let d = x0.len();
        let iterations = objective.max_evaluations() as u64;
        let mut outcome = match kind {
            SolverKind::NelderMead => {
                let z0 = bounds.to_z(&x0);
                // Initial simplex: z0 and one step of 0.4 rad along each axis, toward the
                // interior (x moves by 8 to 20 % of its range).
                let mut simplex = vec![z0.clone()];
                for j in 0..d {
                    let mut z = z0.clone();
                    z[j] += if z0[j] > 0.0 { -0.4 } else { 0.4 };
                    simplex.push(z);
                }
                // argmin evaluates the whole initial simplex in its setup and cannot stop there:
                // evaluate it first (within the budget), so a budget smaller than the simplex
                // ends the calibration with what was evaluated instead of a panic.
                let corners: Vec<Vec<f64>> = simplex.iter().map(|z| bounds.to_x(z)).collect();
                if let Err(stop) = objective.evaluations_at(&corners) {
                    return Ok(stopped(stop));
                }
                let solver = NelderMead::new(simplex).with_sd_tolerance(1e-10)?;
                let problem = Transformed {
                    objective,
                    bounds: bounds.clone(),
                };
                termination(
                    Executor::new(problem, solver)
                        .configure(|s| s.max_iters(iterations))
                        .add_observer(IterationLog { bar: bar.clone() }, ObserverMode::Always)
                        .run(),
                )?
            }
            SolverKind::ParticleSwarm => {
                let count = particles.unwrap_or(10 + 2 * d);
                let solver = ParticleSwarm::new((bounds.low.clone(), bounds.high.clone()), count)
                    .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
                termination(
                    Executor::new(Direct { objective }, solver)
                        .configure(|s| s.max_iters(iterations))
                        .add_observer(IterationLog { bar: bar.clone() }, ObserverMode::Always)
                        .run(),
                )?
            }
            SolverKind::Surrogate => unreachable!("run by crate::search above"),
            SolverKind::GaussNewton => {
                let z0 = DVector::from_vec(bounds.to_z(&x0));
                let solver: GaussNewton<f64> = GaussNewton::new().with_tolerance(1e-12)?;
                let problem = LeastSquares {
                    objective,
                    bounds: bounds.clone(),
                };
                termination(
                    Executor::new(problem, solver)
                        .configure(|s| s.param(z0).max_iters(iterations))
                        .add_observer(IterationLog { bar: bar.clone() }, ObserverMode::Always)
                        .run(),
                )?
            }
        };
        if !outcome.targets_met && objective.best().is_some_and(|b| b.within_tolerance) {
            outcome.targets_met = true;
        }
        Ok(outcome)
    })();
    outcome.map_err(from_argmin)
}

/// Our error from argmin's (argmin's `Error` is an `anyhow::Error`: this is the one place
/// where fit meets it). An error of ours that went through argmin (a journal or file that
/// could not be written) comes back as itself, with its exit code; anything else argmin raised
/// is a fault beneath us.
fn from_argmin(e: Error) -> sweep::error::Error {
    match e.downcast::<sweep::error::Error>() {
        Ok(ours) => ours,
        Err(other) => sweep::error::Error::Internal(format!("the solver stopped: {other:#}")),
    }
}

/// Parameter standard errors and 95 % intervals from the Jacobian of the residuals at `x`
/// (as Dakota's NL2SOL reports): cov = s^2 (J^T J)^-1 with s^2 = SSR / (m - n) when there
/// are more residuals than parameters, else 1 (residuals are in units of each target's
/// tolerance, so the tolerance is taken as one standard deviation). Costs up to n + 1
/// evaluations of `objective`. None where J^T J is singular.
pub fn confidence(objective: &Objective, x: &[f64]) -> Result<Vec<Option<(f64, f64)>>, Stop> {
    let space = objective.space();
    let n = x.len();
    let mut points = vec![x.to_vec()];
    for j in 0..n {
        let (low, high) = (space.low[j], space.high[j]);
        let h = 1e-2 * (high - low);
        let mut xj = x.to_vec();
        xj[j] = if xj[j] + h <= high {
            xj[j] + h
        } else {
            xj[j] - h
        };
        points.push(xj);
    }
    let evals = objective.evaluations_at(&points)?;
    if evals.iter().any(|e| e.cost >= FAILED_COST) {
        return Ok(vec![None; n]);
    }
    let r0 = DVector::from_vec(evals[0].residuals.clone());
    let m = r0.len();
    let mut jac = DMatrix::zeros(m, n);
    for j in 0..n {
        let dx = points[j + 1][j] - x[j];
        let rj = DVector::from_vec(evals[j + 1].residuals.clone());
        jac.set_column(j, &((rj - &r0) / dx));
    }
    let s2 = if m > n {
        r0.norm_squared() / (m - n) as f64
    } else {
        1.0
    };
    let Some(inverse) = (jac.transpose() * &jac).try_inverse() else {
        return Ok(vec![None; n]);
    };
    Ok((0..n)
        .into_par_iter()
        .map(|j| {
            let var = s2 * inverse[(j, j)];
            (var.is_finite() && var >= 0.0).then(|| {
                let se = var.sqrt();
                (se, 1.959_963_984_540_054 * se)
            })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Goal, ResidualRule};
    use crate::objective::{Evaluation, Objective, Scoring, Space};

    #[test]
    fn our_errors_come_back_through_argmin_as_themselves() {
        // An error of ours raised inside argmin's executor (a file that cannot be written):
        // the user must still see the path and the system's reason, and exit 3, not a
        // generic failure.
        let ours = sweep::error::Error::io(
            "write",
            std::path::Path::new("out/.fit/evaluations.jsonl"),
            std::io::Error::from(std::io::ErrorKind::StorageFull),
        );
        match from_argmin(Error::from(ours)) {
            sweep::error::Error::Io { action, path, .. } => {
                assert_eq!(action, "write");
                assert_eq!(path, std::path::Path::new("out/.fit/evaluations.jsonl"));
            }
            other => panic!("came back as {other:?}"),
        }
        match from_argmin(Error::msg("a solver fault")) {
            sweep::error::Error::Internal(m) => {
                assert!(
                    m.contains("the solver stopped") && m.contains("a solver fault"),
                    "{m}"
                )
            }
            other => panic!("came back as {other:?}"),
        }
    }

    /// A least-squares problem with a known minimum: residuals `f(x)`, met when the cost
    /// falls below `met_below`.
    struct Known {
        residuals: fn(&[f64]) -> Vec<f64>,
        space: Space,
        budget: usize,
        met_below: f64,
    }

    impl Scoring for Known {
        fn score(&self, x: &[f64]) -> Evaluation {
            let residuals = (self.residuals)(x);
            let cost = residuals.iter().map(|r| r * r).sum::<f64>();
            Evaluation {
                evaluation: 0,
                params: x.to_vec(),
                achieved: residuals.iter().map(|r| Some(*r)).collect(),
                observed: Vec::new(),
                residuals,
                cost,
                error: None,
                within_tolerance: cost < self.met_below,
            }
        }
        fn column_names(&self) -> Vec<String> {
            (0..(self.residuals)(&self.space.initial).len())
                .map(|i| format!("r{i}"))
                .collect()
        }
        fn rules(&self) -> Vec<ResidualRule> {
            vec![
                ResidualRule {
                    goal: Goal::Value(0.0),
                    tolerance: 1.0,
                    weight: 1.0,
                };
                (self.residuals)(&self.space.initial).len()
            ]
        }
        fn space(&self) -> Space {
            self.space.clone()
        }
        fn max_evaluations(&self) -> usize {
            self.budget
        }
    }

    /// Rosenbrock's banana as residuals, 10 (x2 - x1^2) and 1 - x1: minimum 0 at (1, 1).
    fn rosenbrock(x: &[f64]) -> Vec<f64> {
        vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]
    }

    /// A shifted sphere: minimum 0 at (0.3, -0.7, 1.1).
    fn sphere(x: &[f64]) -> Vec<f64> {
        vec![x[0] - 0.3, x[1] + 0.7, x[2] - 1.1]
    }

    fn solve(kind: SolverKind, problem: Known) -> (Termination, Evaluation) {
        let objective =
            Objective::of(Box::new(problem), None, indicatif::ProgressBar::hidden()).unwrap();
        let options = SolverOptions {
            kind,
            seed: 3,
            particles: None,
            search: None,
        };
        let outcome = run(&options, &objective, indicatif::ProgressBar::hidden()).unwrap();
        (outcome, objective.best().unwrap())
    }

    fn banana(budget: usize) -> Known {
        Known {
            residuals: rosenbrock,
            space: Space {
                low: vec![-2.0, -2.0],
                high: vec![2.0, 3.0],
                initial: vec![-1.2, 1.0],
            },
            budget,
            met_below: 1e-10,
        }
    }

    #[test]
    fn nelder_mead_finds_the_rosenbrock_minimum() {
        let (outcome, best) = solve(SolverKind::NelderMead, banana(2_000));
        assert!(outcome.targets_met, "{outcome:?}");
        assert!(
            (best.params[0] - 1.0).abs() < 1e-4 && (best.params[1] - 1.0).abs() < 1e-4,
            "{:?}",
            best.params
        );
    }

    #[test]
    fn gauss_newton_finds_the_rosenbrock_minimum() {
        let (outcome, best) = solve(SolverKind::GaussNewton, banana(500));
        assert!(outcome.targets_met, "{outcome:?}");
        assert!(
            (best.params[0] - 1.0).abs() < 1e-4 && (best.params[1] - 1.0).abs() < 1e-4,
            "{:?}",
            best.params
        );
    }

    #[test]
    fn particle_swarm_finds_the_sphere_minimum_within_its_bounds() {
        let problem = Known {
            residuals: sphere,
            space: Space {
                low: vec![-2.0; 3],
                high: vec![2.0; 3],
                initial: vec![0.0; 3],
            },
            budget: 3_000,
            met_below: 1e-6,
        };
        let (outcome, best) = solve(SolverKind::ParticleSwarm, problem);
        assert!(outcome.targets_met, "{outcome:?}");
        for (x, truth) in best.params.iter().zip([0.3, -0.7, 1.1]) {
            assert!((x - truth).abs() < 1e-3, "{:?}", best.params);
        }
    }

    #[test]
    fn a_budget_stops_every_solver_with_its_best_so_far() {
        for kind in [
            SolverKind::NelderMead,
            SolverKind::GaussNewton,
            SolverKind::ParticleSwarm,
        ] {
            let (outcome, best) = solve(kind, banana(7));
            assert!(
                !outcome.targets_met && outcome.reason.contains("max_evaluations"),
                "{kind:?}: {outcome:?}"
            );
            assert!(best.cost.is_finite());
        }
    }

    #[test]
    fn the_bounds_transform_round_trips_and_never_leaves_the_box() {
        let b = Bounds {
            low: vec![-1.0, 10.0],
            high: vec![2.0, 11.0],
        };
        let x = vec![0.5, 10.25];
        let back = b.to_x(&b.to_z(&x));
        assert!((back[0] - 0.5).abs() < 1e-12 && (back[1] - 10.25).abs() < 1e-12);
        for z in [-100.0, -3.0, 0.0, 1.5, 77.0] {
            let x = b.to_x(&[z, -z]);
            assert!(x[0] >= -1.0 && x[0] <= 2.0 && x[1] >= 10.0 && x[1] <= 11.0);
        }
    }
}
