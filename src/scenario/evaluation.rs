//! `[evaluation]`: the held-out measurement of the frozen network during a run, and
//! `[figures]`: the seeds `visuomotor figures` runs a figure scenario with (docs/scenarios.md,
//! docs/measurement.md).

use crate::validate::ConfigError;
use serde::{Deserialize, Serialize};

/// Default of `[evaluation] every`: learning steps between two evaluations.
pub const EVAL_EVERY: usize = 250;
/// Default of `[evaluation] targets`: test targets per evaluation.
pub const EVAL_TARGETS: usize = 200;
/// Default of `[evaluation] seed`: the seed of the test targets (not the run's `seed`, so that
/// every run of a study, whatever its own seed, is measured on the same targets).
pub const EVAL_SEED: u64 = 1;
/// The largest `[evaluation] targets` accepted (an evaluation of 100 000 targets is already
/// 25 times a whole 4000-trial run).
pub const EVAL_TARGETS_MAX: usize = 100_000;

/// `[evaluation]`: every `every` learning steps (and at step 0 and at the end of the run) the
/// frozen network is measured on `targets` test targets drawn from the stream
/// `Stream::EvalTargets` of `seed`, without learning and without touching the training run
/// (its random streams, its rig, its files other than `eval.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Evaluation {
    /// Learning steps between two evaluations (at least 1).
    pub every: usize,
    /// Test targets per evaluation (1..=100000).
    pub targets: usize,
    /// Seed of the test targets and of the evaluation's camera noise.
    pub seed: u64,
}

impl Default for Evaluation {
    fn default() -> Self {
        Evaluation {
            every: EVAL_EVERY,
            targets: EVAL_TARGETS,
            seed: EVAL_SEED,
        }
    }
}

impl Evaluation {
    /// `every >= 1`, `targets` in `1..=EVAL_TARGETS_MAX`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.every == 0 {
            return Err(ConfigError::new(
                "every",
                "must be at least 1 (learning steps between two evaluations)",
            ));
        }
        if self.targets == 0 || self.targets > EVAL_TARGETS_MAX {
            return Err(ConfigError::new(
                "targets",
                format!(
                    "must be in 1..={EVAL_TARGETS_MAX} (test targets per evaluation), got {}",
                    self.targets
                ),
            ));
        }
        Ok(())
    }
}

/// `[figures]`: read only by `visuomotor figures`, which runs the scenario once per seed of
/// `seeds` (the first seed's run in `runs/<name>/`, the others in
/// `seeds/seed=<s>/runs/<name>/`) and gives every claim as the mean and 95% interval over
/// them. `visuomotor run` ignores it: it runs the scenario once, with its `seed`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Figures {
    /// The seeds, the first one the one the figures are drawn from (distinct; at most 64).
    pub seeds: Vec<u64>,
}

impl Figures {
    /// At least one seed, at most 64, no seed twice.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.seeds.is_empty() || self.seeds.len() > 64 {
            return Err(ConfigError::new(
                "seeds",
                format!("must list 1 to 64 seeds, got {}", self.seeds.len()),
            ));
        }
        for (i, s) in self.seeds.iter().enumerate() {
            if self.seeds[..i].contains(s) {
                return Err(ConfigError::new(
                    "seeds",
                    format!("seed {s} is listed twice"),
                ));
            }
        }
        Ok(())
    }
}
