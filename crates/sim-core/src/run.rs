//! One descent: `simulate(&RunSpec) -> Result<RunResult, SimError>`.
//!
//! Pure and thread-safe (no globals but the read-only atmosphere tables). The run integrates
//! from the release until the CG falls through the stop altitude, locating that event, and
//! every kink of the wind profile on the way, on the integrator's dense output; it restarts
//! the integrator at each kink. The trajectory is sampled every `output_interval_s` from the
//! release (t = 0) from dense output, plus a last row at the stop event itself.

use crate::atmosphere::Atmosphere;
use crate::dynamics::{
    point_mass_state, rigid_body_state, rotation_body_to_ground, PointMass, PointMassState,
    RigidBody, RigidBodyParts, RigidBodyState, StateParts, ALTITUDE_SLOT,
};
use crate::integrate::{
    locate_root, AdaptiveSettings, Dopri5, IntegrationError, Integrator, Rk4, System,
};
use crate::parachute::Parachute;
use crate::trajectory::{Column, Row, Trajectory, TRAJECTORY_WIDTH};
use crate::units::{DEG_PER_RAD, G0_FPS2};
use crate::wind::{Wind, WindProfile};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Most trajectory rows one run keeps (176 MB): a tiny `output.interval_s` over a long
/// descent would otherwise exhaust memory and abort the whole study instead of failing the
/// run. At the report's 1-s interval this is 11 days of descent.
pub const MAX_SAMPLES: usize = 1_000_000;

/// How far below its stop altitude a run's state may be at the end of a step (ft) before
/// the run fails: a step meets the stop event on the way down, so a state this far below
/// means a step far too coarse for the motion (RK4 at 100 s leaves a hemisphere at
/// -8e97 ft), not a descent. The triangle wind's half-period is 10,000 ft in the report's
/// reference field, so no step that resolves the wind gets near it.
pub const MAX_DEPTH_BELOW_STOP_FT: f64 = 10_000.0;

/// How many times its release speed through the air (the terminal fall rate at the
/// release, or the given release velocity relative to the wind when that is faster) a
/// run's speed through the air may reach before the run fails. Drag holds a falling
/// parachute near its terminal velocity, which only decreases as the air thickens, so ten
/// times it is no descent.
pub const MAX_SPEED_FACTOR: f64 = 10.0;

/// Which equations of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// Appendix A: 3-DOF, drag only.
    PointMass,
    /// Appendix C: 6-DOF rigid body.
    RigidBody,
}

impl ModelKind {
    /// The name used in study files.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::PointMass => "point-mass",
            ModelKind::RigidBody => "rigid-body",
        }
    }
}

/// The release velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReleaseVelocity {
    /// Terminal fall rate at alpha = 0 in the local air, moving with the wind horizontally.
    Terminal,
    /// Given ground-axis velocity (ft/s).
    Given(Vector3<f64>),
}

/// Initial conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Release {
    /// Altitude (ft).
    pub altitude_ft: f64,
    /// Velocity.
    pub velocity: ReleaseVelocity,
    /// Angle of b3 from the vertical (rad).
    pub tilt_rad: f64,
    /// Direction b3 leans toward, clockwise from north (rad).
    pub tilt_azimuth_rad: f64,
    /// Body rates about b1, b2 (rad/s).
    pub transverse_rates_rad_s: [f64; 2],
    /// Spin about b3 (rad/s).
    pub spin_rate_rad_s: f64,
}

/// When the run ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Stop when the CG falls through this altitude (ft).
    pub altitude_ft: f64,
    /// Fail beyond this simulated time (s).
    pub max_time_s: f64,
    /// Fail beyond this many integration steps.
    pub max_steps: u64,
}

/// Integration method and its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IntegratorChoice {
    /// Adaptive Dormand-Prince 5(4).
    Dopri5(AdaptiveSettings),
    /// Fixed-step RK4.
    Rk4 {
        /// Step (s).
        step_s: f64,
    },
}

/// Everything one run needs, validated (build it with `CaseConfig::build`).
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Equations of motion.
    pub model: ModelKind,
    /// The system.
    pub parachute: Parachute,
    /// The air.
    pub atmosphere: Atmosphere,
    /// The wind.
    pub wind: Wind,
    /// Initial conditions.
    pub release: Release,
    /// End conditions.
    pub stop: Stop,
    /// Trajectory sample interval (s).
    pub output_interval_s: f64,
    /// Numerical method.
    pub integrator: IntegratorChoice,
    /// Aerodynamic loads on (off only for conservation tests).
    pub aerodynamics: bool,
    /// Gravity on (off only for conservation tests).
    pub gravity: bool,
}

/// Why a run failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The integrator could not continue.
    #[error("integration failed: {0}")]
    Integration(#[from] IntegrationError),
    /// Simulated time ran past the limit before the stop altitude.
    #[error(
        "time limit: still at h = {altitude_ft:.0} ft after {max_time_s} s (case.stop.max_time_s)"
    )]
    TimeLimit {
        /// The limit (s).
        max_time_s: f64,
        /// Altitude reached (ft).
        altitude_ft: f64,
    },
    /// Too many integration steps.
    #[error("step budget: {max_steps} steps used by t = {t_s:.1} s (case.stop.max_steps)")]
    StepBudget {
        /// The budget.
        max_steps: u64,
        /// Time reached (s).
        t_s: f64,
    },
    /// The trajectory would hold more samples than a run may keep in memory.
    #[error("sample budget: more than {max_samples} trajectory samples by t = {t_s:.1} s; raise case.output.interval_s")]
    SampleBudget {
        /// The budget ([`MAX_SAMPLES`]).
        max_samples: usize,
        /// Time reached (s).
        t_s: f64,
    },
    /// The body left the altitude range of the atmosphere model.
    #[error("altitude {altitude_ft:.0} ft at t = {t_s:.1} s is outside the atmosphere model's range [{low_ft:.0}, {high_ft:.0}] ft")]
    OutsideAtmosphere {
        /// Altitude (ft).
        altitude_ft: f64,
        /// Time (s).
        t_s: f64,
        /// Range low end (ft).
        low_ft: f64,
        /// Range high end (ft).
        high_ft: f64,
    },
    /// The state left the physical range ([`MAX_DEPTH_BELOW_STOP_FT`],
    /// [`MAX_SPEED_FACTOR`]): the numbers no longer describe a descent.
    #[error("left the physical range at t = {t_s:.1} s: {what}; the integrator's step is too coarse for the motion (case.integrator)")]
    OutsidePhysicalRange {
        /// What left the range, with its value and the bound.
        what: String,
        /// Time (s).
        t_s: f64,
    },
    /// The specification cannot be run (e.g. no terminal velocity exists).
    #[error("invalid run: {0}")]
    Invalid(String),
}

/// Figures about the run itself.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunSummary {
    /// Time of the stop event (s).
    pub t_end_s: f64,
    /// Altitude at the end (ft).
    pub h_end_ft: f64,
    /// Accepted integration steps.
    pub steps: u64,
    /// Rejected integration steps.
    pub rejected_steps: u64,
    /// Right-hand side evaluations.
    pub rhs_evaluations: u64,
    /// Integrator restarts at wind kinks.
    pub restarts: u64,
    /// Largest | |q| - 1 | of the attitude quaternion seen at accepted steps (rigid body).
    pub attitude_drift: f64,
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Samples every output interval, plus the stop event.
    pub trajectory: Trajectory,
    /// Work and end-state figures.
    pub summary: RunSummary,
    /// The final state: [x, y, h, vx, vy, vz] and, for the rigid body, q and w.
    pub final_state: Vec<f64>,
}

/// Terminal fall rate (ft/s, positive) at `altitude_ft`: W = rho Vz^2 S C_D / 2.
pub fn terminal_fall_rate_fps(
    parachute: &Parachute,
    atmosphere: &Atmosphere,
    drag_coefficient: f64,
    altitude_ft: f64,
) -> f64 {
    let (rho, _) = atmosphere.density_viscosity(altitude_ft);
    (2.0 * parachute.weight_lbf / (rho * parachute.reference_area_ft2 * drag_coefficient)).sqrt()
}

impl RunSpec {
    /// The drag coefficient of the release's terminal velocity: nominal for the point mass,
    /// C_T at alpha = 0 (which is C_D there) for the rigid body, at the Mach number of the
    /// terminal fall itself when the tables depend on Mach (a fixed point, found by
    /// iteration: C_T varies slowly with Mach, so a few passes settle it).
    fn release_fall_rate(&self) -> Result<f64, SimError> {
        let h = self.release.altitude_ft;
        let fall = |cd: f64| -> Result<f64, SimError> {
            if !(cd > 0.0) {
                return Err(SimError::Invalid(format!(
                    "no terminal velocity: the drag coefficient at alpha = 0 is {cd}"
                )));
            }
            Ok(terminal_fall_rate_fps(
                &self.parachute,
                &self.atmosphere,
                cd,
                h,
            ))
        };
        match self.model {
            ModelKind::PointMass => fall(self.parachute.nominal_drag_coefficient),
            ModelKind::RigidBody if !self.parachute.aero.mach_dependent => {
                fall(self.parachute.aero.coefficients(0.0, 0.0).0)
            }
            ModelKind::RigidBody => {
                let sound = self.atmosphere.speed_of_sound_fps(h);
                let mut vz = fall(self.parachute.aero.coefficients(0.0, 0.0).0)?;
                for _ in 0..20 {
                    let next = fall(self.parachute.aero.coefficients(0.0, vz / sound).0)?;
                    let settled = (next - vz).abs() <= 1e-12 * vz;
                    vz = next;
                    if settled {
                        break;
                    }
                }
                Ok(vz)
            }
        }
    }

    fn release_velocity(&self) -> Result<Vector3<f64>, SimError> {
        match self.release.velocity {
            ReleaseVelocity::Given(v) => Ok(v),
            ReleaseVelocity::Terminal => {
                let vz = self.release_fall_rate()?;
                let w = self.wind.velocity_fps(self.release.altitude_ft);
                Ok(Vector3::new(w.x, w.y, w.z - vz))
            }
        }
    }

    fn new_integrator<const N: usize, S: System<N>>(
        &self,
        system: &S,
        y0: SVector<f64, N>,
    ) -> Integrator<N> {
        match self.integrator {
            IntegratorChoice::Dopri5(settings) => {
                Integrator::Dopri5(Dopri5::new(system, settings, 0.0, y0))
            }
            IntegratorChoice::Rk4 { step_s } => Integrator::Rk4(Rk4::new(system, step_s, 0.0, y0)),
        }
    }
}

/// Simulates one descent.
pub fn simulate(spec: &RunSpec) -> Result<RunResult, SimError> {
    let v0 = spec.release_velocity()?;
    let p0 = Vector3::new(0.0, 0.0, spec.release.altitude_ft);
    match spec.model {
        ModelKind::PointMass => {
            let system = PointMass::new(&spec.parachute, &spec.atmosphere, &spec.wind);
            let sample = |t: f64, y: &PointMassState| sample_row(spec, t, y, None);
            drive(spec, &system, point_mass_state(p0, v0), sample, |_| 0.0)
        }
        ModelKind::RigidBody => {
            let system = RigidBody {
                parachute: &spec.parachute,
                atmosphere: &spec.atmosphere,
                wind: &spec.wind,
                aerodynamics: spec.aerodynamics,
                gravity: spec.gravity,
            };
            let r = &spec.release;
            // b3 leans by tilt toward the azimuth: rotate g3 about (-cos az, sin az, 0).
            let (sa, ca) = r.tilt_azimuth_rad.sin_cos();
            let (sh, ch) = (0.5 * r.tilt_rad).sin_cos();
            let q = [ch, -ca * sh, sa * sh, 0.0];
            let [w1, w2] = r.transverse_rates_rad_s;
            let rates = Vector3::new(w1, w2, r.spin_rate_rad_s);
            let y0 = rigid_body_state(p0, v0, q, rates);
            let sample = |t: f64, y: &RigidBodyState| sample_row(spec, t, y, Some((&system, y)));
            let drift = |y: &RigidBodyState| {
                let q = y.attitude();
                ((q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt() - 1.0).abs()
            };
            drive(spec, &system, y0, sample, drift)
        }
    }
}

/// One output row at time t of either model's state; `rigid` gives the rigid body's
/// attitude and air data.
fn sample_row<const N: usize>(
    spec: &RunSpec,
    t: f64,
    state: &SVector<f64, N>,
    rigid: Option<(&RigidBody<'_>, &RigidBodyState)>,
) -> Row {
    let position = state.position_ft();
    let vel = state.velocity_fps();
    let h = position.z;
    let air = spec.atmosphere.properties(h);
    let wind = spec.wind.velocity_fps(h);
    let err = vel - wind;
    let (alpha_deg, spin, q_psf, speed, tilt_deg) = match rigid {
        Some((body, state)) => {
            let rotation = rotation_body_to_ground(state.attitude());
            let data = body.air_data(state, &rotation);
            let b3_up = rotation[(2, 2)].clamp(-1.0, 1.0);
            (
                data.alpha_rad * DEG_PER_RAD,
                state.spin_rate_rad_s(),
                0.5 * air.density_slug_ft3 * data.relative_velocity_body_fps.norm_squared(),
                data.relative_velocity_body_fps.norm(),
                b3_up.acos() * DEG_PER_RAD,
            )
        }
        None => {
            let vr = (wind - vel).norm();
            (0.0, 0.0, 0.5 * air.density_slug_ft3 * vr * vr, vr, 0.0)
        }
    };
    let cd_eff = spec.parachute.weight_lbf
        / (0.5 * air.density_slug_ft3 * vel.z * vel.z * spec.parachute.reference_area_ft2);
    let mut row = [0.0; TRAJECTORY_WIDTH];
    for (column, value) in [
        (Column::TS, t),
        (Column::XFt, position.x),
        (Column::YFt, position.y),
        (Column::HFt, h),
        (Column::WindXFps, wind.x),
        (Column::WindYFps, wind.y),
        (Column::WindZFps, wind.z),
        (Column::WindFps, wind.norm()),
        (Column::VelXFps, vel.x),
        (Column::VelYFps, vel.y),
        (Column::VelZFps, vel.z),
        (Column::VelFps, vel.norm()),
        (Column::ErrXFps, err.x),
        (Column::ErrYFps, err.y),
        (Column::ErrZFps, err.z),
        (Column::ErrFps, err.norm()),
        (Column::AlphaDeg, alpha_deg),
        (Column::SpinRateRadS, spin),
        (Column::QPsf, q_psf),
        (Column::Mach, speed / air.speed_of_sound_fps),
        (Column::CdEff, cd_eff),
        (Column::TiltDeg, tilt_deg),
    ] {
        row[column] = value;
    }
    row
}

/// The event loop shared by both models: step, sample, locate kinks and the stop event.
fn drive<const N: usize, S: System<N>>(
    spec: &RunSpec,
    system: &S,
    y0: SVector<f64, N>,
    sample: impl Fn(f64, &SVector<f64, N>) -> Row,
    attitude_drift: impl Fn(&SVector<f64, N>) -> f64,
) -> Result<RunResult, SimError> {
    const ALTITUDE: usize = ALTITUDE_SLOT;
    let stop_ft = spec.stop.altitude_ft;
    let h0 = y0[ALTITUDE];
    let (low_ft, high_ft) = spec.atmosphere.altitude_range_ft();
    // Kinks strictly inside (stop, release), highest first; the body normally meets them in
    // order, but rising through one (a strong updraft) is handled the same way.
    let mut kinks: Vec<f64> = spec
        .wind
        .breakpoints_ft()
        .into_iter()
        .filter(|&k| k > stop_ft && (k - h0).abs() > 1e-9)
        .collect();
    kinks.sort_by(|a, b| b.total_cmp(a));
    kinks.dedup();
    // kinks[..below] are above the body, kinks[below..] are below it.
    let mut below = kinks.partition_point(|&k| k > h0);

    let interval = spec.output_interval_s;
    let mut rows = vec![sample(0.0, &y0)];
    let mut next_sample = 1u64;
    let mut integrator = spec.new_integrator(system, y0);
    let mut summary = RunSummary {
        attitude_drift: attitude_drift(&y0),
        ..RunSummary::default()
    };
    let range = PhysicalRange::of(spec, &y0);
    loop {
        if integrator.stats().accepted >= spec.stop.max_steps {
            return Err(SimError::StepBudget {
                max_steps: spec.stop.max_steps,
                t_s: integrator.t(),
            });
        }
        integrator.step(system, spec.stop.max_time_s)?;
        range.check(spec, integrator.t(), integrator.y())?;
        let (t0, t1) = (integrator.t_prev(), integrator.t());
        let h1 = integrator.y()[ALTITUDE];
        let h_prev = integrator.interpolate(t0)[ALTITUDE];
        summary.attitude_drift = summary.attitude_drift.max(attitude_drift(integrator.y()));
        let altitude_at = |t: f64| integrator.interpolate(t)[ALTITUDE];

        // The earliest event in this step: stop, the next kink below, the kink above.
        let mut event: Option<(f64, Event)> = None;
        let mut consider = |level: f64, kind: Event, falling: bool| {
            // Strict on the starting side, so a segment that starts on a kink does not fire it.
            let crossed = if falling {
                h_prev > level && h1 <= level
            } else {
                h_prev < level && h1 >= level
            };
            if crossed {
                let t = locate_root(
                    |t| altitude_at(t) - level,
                    t0,
                    t1,
                    h_prev - level,
                    h1 - level,
                );
                if event.is_none_or(|(te, _)| t < te) {
                    event = Some((t, kind));
                }
            }
        };
        consider(stop_ft, Event::Stop, true);
        if let Some(&k) = kinks.get(below) {
            consider(k, Event::KinkBelow, true);
        }
        if below > 0 {
            consider(kinks[below - 1], Event::KinkAbove, false);
        }
        let t_until = event.map_or(t1, |(t, _)| t);
        while (next_sample as f64) * interval <= t_until {
            if rows.len() >= MAX_SAMPLES {
                return Err(SimError::SampleBudget {
                    max_samples: MAX_SAMPLES,
                    t_s: integrator.t(),
                });
            }
            let t = next_sample as f64 * interval;
            rows.push(sample(t, &integrator.interpolate(t)));
            next_sample += 1;
        }
        match event {
            Some((t, Event::Stop)) => {
                let y = integrator.interpolate(t);
                if rows.last().is_some_and(|r| r[Column::TS] < t) {
                    rows.push(sample(t, &y));
                }
                let stats = integrator.stats();
                summary.t_end_s = t;
                summary.h_end_ft = y[ALTITUDE];
                summary.steps = stats.accepted;
                summary.rejected_steps = stats.rejected;
                summary.rhs_evaluations = stats.rhs_evaluations;
                return Ok(RunResult {
                    trajectory: Trajectory { rows },
                    summary,
                    final_state: y.iter().copied().collect(),
                });
            }
            Some((t, kind)) => {
                let mut y = integrator.interpolate(t);
                // Put the state exactly on the kink so the next segment starts on it.
                y[ALTITUDE] = match kind {
                    Event::KinkBelow => kinks[below],
                    _ => kinks[below - 1],
                };
                match kind {
                    Event::KinkBelow => below += 1,
                    _ => below -= 1,
                }
                integrator.restart(system, t, y);
                summary.restarts += 1;
            }
            None => {}
        }
        let h = integrator.y()[ALTITUDE];
        if !(h >= low_ft && h <= high_ft) {
            return Err(SimError::OutsideAtmosphere {
                altitude_ft: h,
                t_s: integrator.t(),
                low_ft,
                high_ft,
            });
        }
        if integrator.t() >= spec.stop.max_time_s {
            return Err(SimError::TimeLimit {
                max_time_s: spec.stop.max_time_s,
                altitude_ft: h,
            });
        }
    }
}

/// The bounds a run's state must stay within (see [`MAX_DEPTH_BELOW_STOP_FT`] and
/// [`MAX_SPEED_FACTOR`]), checked once per accepted step: the integrator refuses NaN and
/// infinity itself, but a coarse fixed step can carry a finite state anywhere.
#[derive(Debug, Clone, Copy)]
struct PhysicalRange {
    /// Lowest altitude at the end of a step (ft).
    lowest_ft: f64,
    /// Fastest speed through the air (ft/s).
    fastest_fps: f64,
    /// The release speed the limit is a multiple of (ft/s), for the message.
    release_fps: f64,
}

impl PhysicalRange {
    fn of<const N: usize>(spec: &RunSpec, y0: &SVector<f64, N>) -> PhysicalRange {
        let h0 = y0[ALTITUDE_SLOT];
        let through_air = (y0.velocity_fps() - spec.wind.velocity_fps(h0)).norm();
        let release_fps = spec.release_fall_rate().unwrap_or(0.0).max(through_air);
        PhysicalRange {
            lowest_ft: spec.stop.altitude_ft - MAX_DEPTH_BELOW_STOP_FT,
            // No release speed at all (at rest in the air, no terminal velocity): no bound.
            fastest_fps: if release_fps > 0.0 {
                MAX_SPEED_FACTOR * release_fps
            } else {
                f64::INFINITY
            },
            release_fps,
        }
    }

    fn check<const N: usize>(
        &self,
        spec: &RunSpec,
        t_s: f64,
        y: &SVector<f64, N>,
    ) -> Result<(), SimError> {
        let h = y[ALTITUDE_SLOT];
        let what = if !y.iter().all(|v| v.is_finite()) {
            "the state is not finite (NaN or infinity)".to_string()
        } else if h < self.lowest_ft {
            format!(
                "altitude {h:.4e} ft is more than {MAX_DEPTH_BELOW_STOP_FT} ft below the stop altitude ({} ft)",
                spec.stop.altitude_ft
            )
        } else {
            let speed = (y.velocity_fps() - spec.wind.velocity_fps(h)).norm();
            if speed <= self.fastest_fps {
                return Ok(());
            }
            format!(
                "speed through the air {speed:.4e} ft/s is more than {MAX_SPEED_FACTOR} times the release's ({:.1} ft/s)",
                self.release_fps
            )
        };
        Err(SimError::OutsidePhysicalRange { what, t_s })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Event {
    Stop,
    KinkBelow,
    KinkAbove,
}

/// The lag distance Vz^2 / g (ft) of the report's Appendix A.
pub fn lag_distance_ft(fall_rate_fps: f64) -> f64 {
    fall_rate_fps * fall_rate_fps / G0_FPS2
}
