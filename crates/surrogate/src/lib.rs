//! surrogate: cheap models of expensive simulations, fitted on real runs, and the error each
//! one makes on runs it was not fitted on.
//!
//! Both users of a surrogate in this workspace (the calibration's posterior in `fit`, the
//! surrogate sensitivity indices in `sweep`) follow one rule: a number that comes from a
//! surrogate travels with its error measured on real runs ([`validation`]), and a warning
//! where that error is large. Models follow the shape config -> fit(data) -> fitted model, so a
//! model that was never fitted cannot be asked anything. Pure arithmetic: no files, no threads
//! of its own.
//!
//! Kriging ([`gp`], on egobox) and a feasibility classifier built on it ([`feasibility`])
//! serve the calibration's search and posterior. Polynomial chaos ([`pce`]) is built from
//! shared pieces: orthonormal polynomial families
//! ([`polynomials`]), candidate bases ([`multi_index`]), least squares with its closed-form
//! leave-one-out error ([`regression`]) and least-angle regression ([`lars`]).
#![warn(missing_docs)]

pub mod feasibility;
pub mod gp;
pub mod lars;
pub mod multi_index;
pub mod pce;
pub mod polynomials;
pub mod regression;
pub mod validation;

pub use feasibility::Feasibility;
pub use gp::{Hyper, Kriging, KrigingConfig};
pub use pce::{ChaosExpansion, ChaosIndices, ChaosSettings};
pub use polynomials::Family;
pub use validation::PredictionError;

/// Why a surrogate could not be fitted or asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurrogateError {
    /// Data of the wrong shape (a caller's mistake, named).
    #[error("surrogate data: {0}")]
    Shape(String),
    /// Too few points for the model.
    #[error("a surrogate needs at least {need} points, got {have}")]
    TooFewPoints {
        /// Points given.
        have: usize,
        /// Points needed.
        need: usize,
    },
    /// The fitting algorithm failed (e.g. a correlation matrix that cannot be factorised).
    #[error("surrogate fit failed: {0}")]
    Fit(String),
}
