//! `summary.json`: the run's final moving averages, failures and the recovery after each
//! geometry event.

use super::record::move_key;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

fn version_one() -> u32 {
    1
}

/// Learning steps before a geometry event over which its baseline error is averaged.
pub const BASELINE_STEPS: usize = 200;

/// Learning steps over which the error after a geometry event must be back near the baseline.
pub const RECOVERY_WINDOW: usize = 100;

/// How near: the mean over the window at most this factor times the baseline (within 10%).
pub const RECOVERY_FACTOR: f64 = 1.1;

/// A geometry event and how long the network took to re-adapt (docs/measurement.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventRecovery {
    /// The trial before which the event happened.
    pub trial: usize,
    pub event: String,
    /// Moving average of the fine-move-1 error just before the event (mm).
    pub before_mm: Option<f64>,
    /// Its peak after the event (mm).
    pub peak_mm: Option<f64>,
    /// The baseline: the mean fine-move-1 error over the [`BASELINE_STEPS`] learning steps
    /// before the event (mm); None with fewer steps before it.
    #[serde(default)]
    pub baseline_mm: Option<f64>,
    /// Learning steps after the event until the mean fine-move-1 error over the next
    /// [`RECOVERY_WINDOW`] learning steps is within 10% of the baseline (0: it never left);
    /// None: not within the run (or no baseline).
    #[serde(default)]
    pub recovery_steps: Option<usize>,
    /// The same baseline for the last fine move (mm).
    #[serde(default)]
    pub baseline_last_mm: Option<f64>,
    /// The same recovery for the last fine move (learning steps).
    #[serde(default)]
    pub recovery_steps_last: Option<usize>,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// [`super::SUMMARY_SCHEMA_VERSION`]; 1 for files written before the field existed.
    #[serde(default = "version_one")]
    pub schema_version: u32,
    pub scenario: String,
    pub seed: u64,
    pub rig: String,
    pub trials_planned: usize,
    pub trials_done: usize,
    pub interrupted: bool,
    /// Moving averages at the last trial: `coarse`, `fine1`, ... (mm; keys by [`move_key`],
    /// read with [`RunSummary::final_mm`]).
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

impl RunSummary {
    /// The moving average of move `m`'s error at the last trial (`final_error_mm` at
    /// [`move_key`]`(m)`: 0 the coarse move, k fine move k), mm; `None` if the run has no such
    /// move or no value for it.
    pub fn final_mm(&self, m: usize) -> Option<f64> {
        self.final_error_mm.get(&move_key(m)).copied().flatten()
    }
}

/// The errors of the learning steps of a run, in order: `(trial, fine move 1, last fine move)`
/// (mm; the last one None when a later fine move failed).
pub type StepErrors = [(usize, f64, Option<f64>)];

/// The robust recovery after the event before `trial` (1-based): the baseline is the mean error
/// over the [`BASELINE_STEPS`] learning steps before the event; recovered at the first learning
/// step after it from which the mean over the next [`RECOVERY_WINDOW`] learning steps is at most
/// [`RECOVERY_FACTOR`] times the baseline. `which` picks the error (fine move 1 or the last).
pub fn robust_recovery(
    errors: &StepErrors,
    trial: usize,
    which: impl Fn(&(usize, f64, Option<f64>)) -> Option<f64>,
) -> (Option<f64>, Option<usize>) {
    let split = errors.partition_point(|e| e.0 < trial);
    let before: Vec<f64> = errors[..split].iter().filter_map(&which).collect();
    let after: Vec<f64> = errors[split..].iter().filter_map(&which).collect();
    if before.len() < BASELINE_STEPS {
        return (None, None);
    }
    let tail = &before[before.len() - BASELINE_STEPS..];
    let baseline = tail.iter().sum::<f64>() / BASELINE_STEPS as f64;
    let recovered = after
        .windows(RECOVERY_WINDOW)
        .position(|w| w.iter().sum::<f64>() / RECOVERY_WINDOW as f64 <= RECOVERY_FACTOR * baseline);
    (Some(baseline), recovered)
}

/// The recovery record of the event `what` before `trial`: the moving average before it and its
/// peak after (`history`: the fine-move-1 moving average after each trial), and the robust
/// recovery of fine move 1 and of the last fine move from the learning steps' `errors`.
pub fn recovery(
    history: &[Option<f64>],
    errors: &StepErrors,
    trial: usize,
    what: &str,
) -> EventRecovery {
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
    let (baseline_mm, recovery_steps) = robust_recovery(errors, trial, |e| Some(e.1));
    let (baseline_last_mm, recovery_steps_last) = robust_recovery(errors, trial, |e| e.2);
    EventRecovery {
        trial,
        event: what.to_string(),
        before_mm: before,
        peak_mm: peak,
        baseline_mm,
        recovery_steps,
        baseline_last_mm,
        recovery_steps_last,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovery_is_counted_in_learning_steps_from_a_baseline_mean() {
        // 300 learning steps at 2 mm (noisy), the event before trial 301, then 50 steps at 10
        // mm and 2.1 mm after: recovered once a 100-step window averages <= 2.2 mm.
        let mut e: Vec<(usize, f64, Option<f64>)> = (1..=300)
            .map(|t| (t, if t % 2 == 0 { 1.5 } else { 2.5 }, Some(1.0)))
            .collect();
        e.extend((301..=350).map(|t| (t, 10.0, Some(1.0))));
        e.extend((351..=600).map(|t| (t, 2.1, None)));
        let (b, r) = robust_recovery(&e, 301, |x| Some(x.1));
        assert_eq!(b, Some(2.0));
        // Window start k: mean = (10 (50 - k) + 2.1 (50 + k)) / 100 <= 2.2 from k = 49 on.
        assert_eq!(r, Some(49));
        // The last fine move: baseline 1.0 mm, and it has no values after the event at all
        // past trial 350, so no window of 100 is complete: not recovered within the run.
        assert_eq!(robust_recovery(&e, 301, |x| x.2), (Some(1.0), None));
        // Fewer than 200 steps before: no baseline, no recovery.
        assert_eq!(robust_recovery(&e, 150, |x| Some(x.1)), (None, None));
    }
}
