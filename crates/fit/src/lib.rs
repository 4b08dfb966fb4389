//! fit: calibrates parachute coefficients with argmin until simulated behaviour matches
//! observed behaviour (the report's Section II: 63 runs to make the hemisphere cone at 7 s).
//!
//! Data flow: calibration file -> [`config::Calibration`] (validated) -> [`objective`]
//! (coefficients -> scenarios -> metrics -> residuals, every evaluation logged) ->
//! [`solvers`] (argmin Nelder-Mead, particle swarm, Gauss-Newton; [`search`], the surrogate
//! solver on the Kriging models of [`surrogates`]) -> [`calibrate`] (evaluations.parquet,
//! best.toml, fit.json).
#![warn(missing_docs)]

pub mod calibrate;
pub mod config;
pub mod objective;
pub mod outputs;
pub mod posterior;
pub mod search;
pub mod solvers;
pub mod surrogates;
