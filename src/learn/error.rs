//! Typed errors of the `learn` module.

use thiserror::Error;

/// Everything that can go wrong when building, running, saving or loading a learner.
///
/// Every variant names the offending field, so that a scenario author can find it. No method of
/// this module ever produces a NaN or an infinity: such values are rejected with
/// [`LearnError::NonFinite`] before they can touch the network.
///
/// Non-exhaustive: a learner written outside the crate returns these too, and a new way to
/// fail must not break a `match` written today outside the crate, which needs a `_` arm.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LearnError {
    /// An input (target, observed position, commanded angles) contains a NaN or an infinity.
    #[error("{field} contains a non-finite value ({value}); every coordinate must be finite")]
    NonFinite {
        /// The argument or field that held the value, e.g. `"u_target"`, `"trial.v1"`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input is finite but larger in magnitude than [`crate::learn::INPUT_LIMIT`]; such values
    /// are not image coordinates or joint angles, and products of them could overflow.
    #[error("{field} = {value} exceeds the accepted magnitude {limit}")]
    OutOfRange {
        /// The argument or field that held the value.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// The accepted magnitude.
        limit: f64,
    },
    /// The configuration is invalid (zero units, a zero lattice dimension, a negative or
    /// non-finite rate or width, an empty range, ...).
    #[error("invalid learner configuration: {field}: {reason}")]
    InvalidConfig {
        /// Dotted path of the field, e.g. `"eps.initial"` or `"lattice"`.
        field: String,
        /// What is wrong and what is accepted.
        reason: String,
    },
    /// A [`crate::learn::Recall`] was used after the learner had learned (its ranking and
    /// averaged output are snapshots of the state at recall time), or with a different learner.
    #[error(
        "stale recall: made at step {recall_step} for {recall_units} units, but the learner is at \
         step {learner_step} with {learner_units} units; call recall() again for each trial"
    )]
    StaleRecall {
        /// `steps()` of the learner when the recall was made.
        recall_step: u64,
        /// Number of units of the learner that made the recall.
        recall_units: usize,
        /// `steps()` of the learner now.
        learner_step: u64,
        /// Number of units of the learner now.
        learner_units: usize,
    },
    /// A saved state has a format version this code does not read.
    #[error(
        "learner state has schema_version {found}, this build reads versions {} to {expected}",
        super::STATE_FORMAT_OLDEST
    )]
    FormatVersion {
        /// Version found in the state.
        found: u32,
        /// Version this build writes and reads.
        expected: u32,
    },
    /// A saved state is inconsistent (wrong number of units, non-finite unit data, ...).
    #[error("invalid learner state: {field}: {reason}")]
    InvalidState {
        /// Field of the state, e.g. `"units[3].a"`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A saved state could not be parsed as JSON.
    #[error("learner state is not valid JSON for this format: {0}")]
    Json(String),
}

impl LearnError {
    pub(crate) fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        LearnError::InvalidConfig {
            field: field.into(),
            reason: reason.into(),
        }
    }

    pub(crate) fn state(field: impl Into<String>, reason: impl Into<String>) -> Self {
        LearnError::InvalidState {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
