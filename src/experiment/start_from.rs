//! `[learner] from`: a run that starts from a network saved by an earlier run (train on the
//! kinematic arm, go on on the rapier arm or the real one).

use crate::learn::{self, LearnError, Learner, LearnerConfig, LearnerState};
use crate::scenario::LearnerSection;
use std::path::{Path, PathBuf};

/// Why a saved network cannot start this run.
#[derive(Debug, thiserror::Error)]
pub enum StartFromError {
    /// The file cannot be read.
    #[error("cannot read it")]
    Read(#[source] std::io::Error),
    /// It is not a learner state this build reads (its schema version, its data).
    #[error(transparent)]
    State(LearnError),
    /// Its network is not the scenario's learner.
    #[error("the saved network is {saved}, the scenario's [learner] is {scenario}")]
    Mismatch { saved: String, scenario: String },
}

/// A learner error while starting from `path`.
#[derive(Debug, thiserror::Error)]
#[error("learner.from = {}: {kind}", path.display())]
pub struct StartFrom {
    pub path: PathBuf,
    #[source]
    pub kind: StartFromError,
}

/// The algorithm and size of a configuration, for the mismatch message.
fn shape(c: &LearnerConfig) -> String {
    match c {
        LearnerConfig::NeuralGas(ng) => format!("a neural gas of {} units", ng.units),
        LearnerConfig::ExtendedSom(som) => format!("an extended SOM of lattice {:?}", som.lattice),
        LearnerConfig::NearestTable(t) => format!("a nearest table of {} units", t.units),
    }
}

/// The network saved at `path`, continued with the scenario's learner parameters: its
/// algorithm and size must be the scenario's (else [`StartFromError::Mismatch`]); its step count
/// goes on unless `restart_schedules`.
pub fn start_from(path: &Path, section: &LearnerSection) -> Result<Box<dyn Learner>, StartFrom> {
    let err = |kind| StartFrom {
        path: path.to_path_buf(),
        kind,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(StartFromError::Read(e)))?;
    let mut state = LearnerState::from_json(&text).map_err(|e| err(StartFromError::State(e)))?;
    let same = match (&state.config, &section.config) {
        (LearnerConfig::NeuralGas(a), LearnerConfig::NeuralGas(b)) => a.units == b.units,
        (LearnerConfig::ExtendedSom(a), LearnerConfig::ExtendedSom(b)) => a.lattice == b.lattice,
        (LearnerConfig::NearestTable(a), LearnerConfig::NearestTable(b)) => a.units == b.units,
        _ => false,
    };
    if !same {
        return Err(err(StartFromError::Mismatch {
            saved: shape(&state.config),
            scenario: shape(&section.config),
        }));
    }
    state.config = section.config.clone();
    if section.restart_schedules {
        state.steps = 0;
    }
    learn::from_state(state).map_err(|e| err(StartFromError::State(e)))
}
