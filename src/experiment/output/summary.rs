//! `summary.json`: the run's final moving averages, failures and the recovery after each
//! geometry event.

use crate::scenario::{Event, Scenario};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A geometry event and how long the network took to re-adapt.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecovery {
    pub trial: usize,
    pub event: String,
    /// Moving average of the fine-move-1 error just before the event (mm).
    pub before_mm: Option<f64>,
    /// Its peak after the event (mm).
    pub peak_mm: Option<f64>,
    /// Trials from the event until that average is back within 10% of `before_mm` (None: not
    /// within the run).
    pub recovery_trials: Option<usize>,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub scenario: String,
    pub seed: u64,
    pub rig: String,
    pub trials_planned: usize,
    pub trials_done: usize,
    pub interrupted: bool,
    /// Moving averages at the last trial: `coarse`, `fine1`, ... (mm).
    pub final_error_mm: BTreeMap<String, Option<f64>>,
    pub ok_trials: usize,
    /// Learning steps made: trials whose learning step ran (failed trials do not learn; the
    /// oracle learns nothing). The learners' schedules run on this count.
    #[serde(default)]
    pub learning_steps: usize,
    /// Failed trials per reason.
    pub failed: BTreeMap<String, usize>,
    /// Trials whose coarse move or fine move 1 was executed other than commanded, per kind
    /// (`clamped`, `stopped_short`; `[learner] on_rejected = "nearest_safe"`). Such trials keep
    /// their `status`, so they are counted in `ok_trials` or `failed` too.
    #[serde(default)]
    pub executed: BTreeMap<String, usize>,
    pub events: Vec<EventRecovery>,
    /// Simulated (or real) time in moves (s) and wall time (s).
    pub arm_time_s: f64,
    pub wall_time_s: f64,
}

/// Trials from the event at `trial` (1-based) until the moving average of the fine-move-1
/// error is back within 10% of its value just before the event.
pub fn recovery(history: &[Option<f64>], trial: usize, what: &str) -> EventRecovery {
    let before = if trial >= 2 {
        history.get(trial - 2).copied().flatten()
    } else {
        None
    };
    let after = history.get(trial - 1..).unwrap_or(&[]);
    let peak = after
        .iter()
        .flatten()
        .copied()
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    // Back within 10%: the first trial, after the average first rose above 110% of its value
    // before the event, at which it is at or below that again (0 if it never rose).
    let recovery_trials =
        before.and_then(
            |b| match after.iter().position(|a| a.is_some_and(|a| a > 1.1 * b)) {
                None => Some(0),
                Some(i0) => after[i0..]
                    .iter()
                    .position(|a| a.is_some_and(|a| a <= 1.1 * b))
                    .map(|j| i0 + j),
            },
        );
    EventRecovery {
        trial,
        event: what.to_string(),
        before_mm: before,
        peak_mm: peak,
        recovery_trials,
    }
}

/// Geometry events of a scenario, for reports.
pub fn geometry_events(scn: &Scenario) -> Vec<usize> {
    scn.events
        .iter()
        .filter_map(|e| {
            if let Event::Segment { at_trial, .. } = e {
                Some(*at_trial)
            } else {
                None
            }
        })
        .collect()
}
