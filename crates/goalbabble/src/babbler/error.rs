//! Why a babbler could not take a step: what the caller, the robot or a learner got wrong.

use thiserror::Error;

use crate::body::BodyError;

/// Why a command could not be observed or executed. What was learned stays.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BabblerError {
    /// [`GoalBabbler::observe`] without a command from [`GoalBabbler::next_command`].
    #[error("observe was called without a command: call next_command first")]
    NoCommand,
    /// An observed position of the wrong length; the command stays pending.
    #[error("the observed position should have {expected} coordinates, but has {got}")]
    ObservedDimension {
        /// Task dimensions `n`.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// An observed position with NaN or an infinite value; the command stays pending.
    #[error("coordinate {coordinate} of the observed position is {value}, but positions must be finite")]
    ObservedNonFinite {
        /// The coordinate.
        coordinate: usize,
        /// Its value.
        value: f64,
    },
    /// Too many commands in a row were refused or failed.
    #[error("the body refused or failed {count} commands in a row; the last reason: {reason}")]
    TooManyRefusals {
        /// Refusals in a row.
        count: usize,
        /// The last one's reason.
        reason: String,
    },
    /// A body error that is not a plain refusal; the command stays pending.
    #[error("the body failed: {0}")]
    Body(BodyError),
    /// A body of other dimensions than the babbler's.
    #[error("the body has m = {body_m} joints and n = {body_n} task dimensions, but the babbler has m = {m}, n = {n}")]
    BodyShape {
        /// The body's joints.
        body_m: usize,
        /// The body's task dimensions.
        body_n: usize,
        /// The babbler's joints.
        m: usize,
        /// The babbler's task dimensions.
        n: usize,
    },
    /// A query of the wrong size or with a non-finite value.
    #[error("{what} should have {expected} finite values, but is {}", crate::echo::values(got))]
    Query {
        /// Which argument.
        what: &'static str,
        /// Its expected length.
        expected: usize,
        /// What was given.
        got: Vec<f64>,
    },
    /// A learner diverged (too large a learning rate); the model stays finite.
    #[error("at sample {sample}, {reason}")]
    Diverged {
        /// The sample (1-based) at which it was detected.
        sample: u64,
        /// Which learner: "LLM", "OARBF", or "replay".
        learner: &'static str,
        /// What was seen.
        reason: String,
    },
    /// An observed position farther from home than is plausible for the arm.
    #[error("the observed position is {distance} m from the home position, beyond the plausible {limit} m: a wrong unit or a bad reading?")]
    ObservedImplausible {
        /// Its distance from the first home's hand position (m).
        distance: f64,
        /// The plausible distance (m).
        limit: f64,
    },
    /// [`GoalBabbler::inverse_from`] without an OARBF.
    #[error("inverse_from needs the OARBF, but this babbler learns none (enable it with the builder's oarbf)")]
    NoOarbf,
}

impl BabblerError {
    pub(super) fn diverged(sample: u64, learner: &'static str, reason: String) -> Self {
        BabblerError::Diverged {
            sample,
            learner,
            reason,
        }
    }
}
