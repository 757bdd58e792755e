//! Results written as the run goes: `trials.csv` (one complete row per trial, flushed at once),
//! `summary.json` (rewritten atomically every 100 trials and at the end), `scenario.toml` (the
//! scenario as run, defaults filled in), `learner_state.json` (at the end) and the network
//! snapshots for Fig. 6 (`network/t<trial>.csv`). An interrupted run leaves valid files for the
//! trials done.
//!
//! - `record.rs`: one trial's outcome ([`TrialRecord`], [`MovePose`], [`Stage`]);
//! - `averages.rs`: the moving averages of the errors and the failure counts ([`Averages`]);
//! - `summary.rs`: `summary.json` ([`RunSummary`]) and the recovery after geometry events;
//! - `writer.rs`: the files of one run ([`ResultsWriter`], [`write_atomic`]).

mod averages;
mod record;
mod summary;
mod writer;

pub use averages::{ALPHA, Averages};
pub use record::{Executed, MovePose, Stage, TrialRecord};
pub use summary::{
    BASELINE_STEPS, EventRecovery, RECOVERY_FACTOR, RECOVERY_WINDOW, RunSummary, StepErrors,
    recovery, robust_recovery,
};
pub use writer::{ResultsWriter, write_atomic};
