//! The input guards every learner applies before anything changes.

use super::{INPUT_LIMIT, LearnError, Recall, TrialData};

pub(crate) fn check_finite(field: &'static str, values: &[f64]) -> Result<(), LearnError> {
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

pub(crate) fn check_trial(trial: &TrialData) -> Result<(), LearnError> {
    check_finite("trial.theta0", trial.theta0.as_slice())?;
    check_finite("trial.v0", trial.v0.as_slice())?;
    check_finite("trial.theta1", trial.theta1.as_slice())?;
    check_finite("trial.v1", trial.v1.as_slice())
}

pub(crate) fn check_recall(recall: &Recall, steps: u64, units: usize) -> Result<(), LearnError> {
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
