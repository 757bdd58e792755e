//! Results written as the run goes: `trials.csv` (one complete row per trial, flushed at once,
//! synced before each checkpoint), `summary.json` (rewritten atomically every 100 trials and at
//! the end), `checkpoint.json` (written by the run, see `experiment::run`'s `checkpoint.rs`),
//! `scenario.toml` (the scenario as run, defaults filled in), `provenance.json` (what made the
//! run), `learner_state.json` (at the end) and the network snapshots for Fig. 6
//! (`network/t<trial>.csv`). An interrupted run leaves valid files for the trials done, and so
//! does a killed one or a crashed machine: every file replaced whole is written to a temporary
//! file, synced, renamed and its folder synced ([`write_atomic`]); the as-you-go files are
//! synced before the checkpoint that names their length (docs/durability.md).
//!
//! - `record.rs`: one trial's outcome ([`TrialRecord`], [`TrialStatus`], [`MovePose`], [`Stage`])
//!   and the keys of its moves in every file ([`move_key`], [`move_keys`]: `coarse`, `fine1`, ...);
//! - `averages.rs`: the moving averages of the errors and the failure counts ([`Averages`]);
//! - `summary.rs`: `summary.json` ([`RunSummary`]) and the recovery after geometry events;
//! - `provenance.rs`: `provenance.json` ([`Provenance`]: build, command, host, times) and the
//!   schema versions of the files;
//! - `writer.rs`: the files of one run ([`ResultsWriter`]), the durable atomic write
//!   ([`write_atomic`], [`sync_folder`]);
//! - `fault.rs`: test-only, the hook that kills the process at a chosen write
//!   (`VISUOMOTOR_FAULT`, for tests/experiment/faults.rs).

mod averages;
pub(crate) mod fault;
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
pub use writer::{ResultsWriter, sync_folder, sync_folder_of, write_atomic};
