//! Building a learner from a configuration, or restoring one from a saved state.

use super::{
    ExtendedSom, LearnError, Learner, LearnerConfig, LearnerState, NearestTable, NeuralGas,
};

/// A new learner with units drawn from `config.init` by a `ChaCha8Rng` seeded with `seed`.
pub fn build(config: &LearnerConfig, seed: u64) -> Result<Box<dyn Learner>, LearnError> {
    Ok(match config {
        LearnerConfig::NeuralGas(c) => Box::new(NeuralGas::new(c.clone(), seed)?),
        LearnerConfig::ExtendedSom(c) => Box::new(ExtendedSom::new(c.clone(), seed)?),
        LearnerConfig::NearestTable(c) => Box::new(NearestTable::new(c.clone(), seed)?),
    })
}

/// The learner saved in `state` (see [`LearnerState`]); checks version, configuration and data.
pub fn from_state(state: LearnerState) -> Result<Box<dyn Learner>, LearnError> {
    let (config, seed, steps, units) = state.into_parts()?;
    Ok(match config {
        LearnerConfig::NeuralGas(c) => Box::new(NeuralGas::from_parts(c, seed, steps, units)?),
        LearnerConfig::ExtendedSom(c) => Box::new(ExtendedSom::from_parts(c, seed, steps, units)?),
        LearnerConfig::NearestTable(c) => {
            Box::new(NearestTable::from_parts(c, seed, steps, units)?)
        }
    })
}
