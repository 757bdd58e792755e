//! The experiment's errors, as openrr's `arci` keeps its own in `src/error.rs`: what stops a
//! run ([`ExperimentError`]), what a policy answers instead of a move ([`PolicyError`]) and why
//! the lamp was not observed ([`ObserveError`]).
//!
//! A failed *trial* is no error of the run: it is recorded with its reason in the `status`
//! column of `trials.csv` (`target_not_seen`, `coarse_rejected_limits`, ...) and the text of the
//! error behind it in the `detail` column, and the run goes on.
//!
//! Variants that wrap another error with some context (a path, a trial) name the context in
//! their message and give the wrapped error as their [`std::error::Error::source`], so that
//! `anyhow`'s `{:#}` in the binary prints the whole chain once.

use crate::camera::{CameraError, DetectError};
use crate::learn::LearnError;
use crate::rig::RigError;
use crate::robot::RobotError;
use crate::validate::ConfigError;
use std::path::PathBuf;

/// Why a run of the experiment stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The output folder could not be created.
    #[error("cannot create the output folder {}", path.display())]
    OutputFolder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A results file could not be written.
    #[error("cannot write {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A results file could not be serialised (the learner's state, the summary).
    #[error("cannot serialise {}", path.display())]
    Json {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// The arm model could not be loaded.
    #[error(transparent)]
    Model(#[from] RobotError),
    /// The rig could not be built, or refused a geometry change of the scenario's events
    /// (boxed: a rig error is large, and every `Result` of a run would carry its size).
    #[error(transparent)]
    Rig(Box<RigError>),
    /// The hardware rig could not reach its controller.
    #[error("connecting to the controller at {controller}")]
    Connect {
        /// The controller's address (`hardware.controller`).
        controller: String,
        #[source]
        source: Box<RigError>,
    },
    /// The held-out evaluation could not draw its test targets.
    #[error("evaluation: {0}")]
    Evaluation(String),
    /// The scenario is too large for this machine (the estimate, by key).
    #[error("the scenario cannot run on this machine")]
    TooLarge(#[source] ConfigError),
    /// The cameras could not be built from the scenario.
    #[error("cameras")]
    Cameras(#[source] ConfigError),
    /// The cameras refused a disturbance of the scenario's events at a trial.
    #[error("trial {trial}: camera disturbance")]
    Disturbance {
        trial: usize,
        #[source]
        source: DisturbanceError,
    },
    /// The learner could not be built from the scenario.
    #[error(transparent)]
    Learner(#[from] LearnError),
    /// A checkpoint (or a file it refers to) cannot be read, or resume a run: bad or missing,
    /// of another schema version, of another scenario.
    #[error("{}: {problem}", path.display())]
    Checkpoint { path: PathBuf, problem: String },
    /// A policy could not give its state (for a checkpoint or its saved state), or a
    /// checkpoint's state did not fit it.
    #[error("the state of the policy `{name}`")]
    PolicyState {
        name: String,
        #[source]
        source: PolicyError,
    },
    /// `[learner] from` names a network that cannot start this run.
    #[error(transparent)]
    StartFrom(#[from] super::start_from::StartFrom),
}

/// The cameras refused a disturbance (a value outside what they accept): the cameras' message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(transparent)]
pub struct DisturbanceError(#[from] pub CameraError);

/// Why a [`super::Policy`] gave no move, no learning step or no state. Its text is the
/// `detail` of the failed trial. Names no policy of its own: a policy's own failures go into
/// [`PolicyError::Other`] (the oracle's among them).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// `fine` was called without a `coarse` move before it in this trial.
    #[error("fine move without a coarse move")]
    FineWithoutCoarse,
    /// `learn` was called without a `coarse` move before it in this trial.
    #[error("learning step without a coarse move")]
    LearnWithoutCoarse,
    /// The learner refused (a non-finite input, a stale recall, ...).
    #[error(transparent)]
    Learner(#[from] LearnError),
    /// The policy keeps no state to put back (`restore_state` of a policy without one).
    #[error("this policy keeps no state between trials")]
    NoState,
    /// A saved state that does not fit the policy (its text says why).
    #[error("its saved state: {0}")]
    BadState(String),
    /// A policy of one's own failed, with its own error.
    #[error(transparent)]
    Other(Box<dyn std::error::Error + Send + Sync>),
}

impl PolicyError {
    /// A policy's own error.
    pub fn other(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        PolicyError::Other(Box::new(e))
    }
}

/// Why the lamp was not observed after a move. Its text is the `detail` of the failed trial.
#[derive(Debug, thiserror::Error)]
pub enum ObserveError {
    /// The rig did not give its encoders or the lamp's position.
    #[error(transparent)]
    Rig(#[from] RigError),
    /// The cameras did not find the lamp.
    #[error(transparent)]
    Detect(#[from] DetectError),
}

impl From<RigError> for ExperimentError {
    fn from(e: RigError) -> Self {
        ExperimentError::Rig(Box::new(e))
    }
}
