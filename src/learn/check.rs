//! The input guards every learner applies before anything changes. They are public so that a
//! learner of one's own (see [`Learner`]) rejects bad inputs with the same typed errors.

#[cfg(doc)]
use super::Learner;
use super::{INPUT_LIMIT, LearnError, Recall, TrialData};

/// Every value finite and at most [`INPUT_LIMIT`] in magnitude, else
/// [`LearnError::NonFinite`] or [`LearnError::OutOfRange`] naming `field` (e.g. `"u_target"`).
pub fn check_finite(field: &'static str, values: &[f64]) -> Result<(), LearnError> {
    for &value in values {
        if !value.is_finite() {
            return Err(LearnError::NonFinite { field, value });
        }
        if value.abs() > INPUT_LIMIT {
            return Err(LearnError::OutOfRange {
                field,
                value,
                limit: INPUT_LIMIT,
            });
        }
    }
    Ok(())
}

/// [`check_finite`] of the four parts of a trial, named `trial.theta0`, `trial.v0`,
/// `trial.theta1`, `trial.v1`.
pub fn check_trial(trial: &TrialData) -> Result<(), LearnError> {
    check_finite("trial.theta0", trial.theta0.as_slice())?;
    check_finite("trial.v0", trial.v0.as_slice())?;
    check_finite("trial.theta1", trial.theta1.as_slice())?;
    check_finite("trial.v1", trial.v1.as_slice())
}

/// [`LearnError::StaleRecall`] unless `recall` was made by a learner that is now at `steps`
/// learning steps with `units` units, i.e. unless it is a snapshot of the learner as it is now
/// (see [`Recall::begin`]).
pub fn check_recall(recall: &Recall, steps: u64, units: usize) -> Result<(), LearnError> {
    if recall.steps != steps || recall.units != units {
        return Err(LearnError::StaleRecall {
            recall_step: recall.steps,
            recall_units: recall.units,
            learner_step: steps,
            learner_units: units,
        });
    }
    Ok(())
}
