//! Results written as the run goes: `trials.csv` (one complete row per trial, flushed at once),
//! `summary.json` (rewritten atomically every 100 trials and at the end), `checkpoint.json`
//! (written by the run, see `experiment::run`'s `checkpoint.rs`), `scenario.toml` (the
//! scenario as run, defaults filled in), `provenance.json` (what made the run), `learner_state.json` (at the end) and the network
//! snapshots for Fig. 6 (`network/t<trial>.csv`). An interrupted run leaves valid files for the
//! trials done.
//!
//! - `record.rs`: one trial's outcome ([`TrialRecord`], [`TrialStatus`], [`MovePose`], [`Stage`])
//!   and the keys of its moves in every file ([`move_key`], [`move_keys`]: `coarse`, `fine1`, ...);
//! - `averages.rs`: the moving averages of the errors and the failure counts ([`Averages`]);
//! - `summary.rs`: `summary.json` ([`RunSummary`]) and the recovery after geometry events;
//! - `provenance.rs`: `provenance.json` ([`Provenance`]: build, command, host, times) and the
//!   schema versions of the files;
//! - `writer.rs`: the files of one run ([`ResultsWriter`], [`write_atomic`]).

mod averages;
mod provenance;
mod record;
mod summary;
mod writer;

pub use averages::{ALPHA, Averages};
pub use provenance::{
    CHECKPOINT_SCHEMA_VERSION, PROVENANCE_SCHEMA_VERSION, Provenance, Resumption,
    SUMMARY_SCHEMA_VERSION, TRIALS_SCHEMA_VERSION, utc_now,
};
pub use record::{Executed, MovePose, Stage, TrialRecord, TrialStatus, move_key, move_keys};
pub use summary::{
    BASELINE_STEPS, EventRecovery, RECOVERY_FACTOR, RECOVERY_WINDOW, RunSummary, StepErrors,
    recovery, robust_recovery,
};
pub use writer::{ResultsWriter, write_atomic};
