//! `checkpoint.json`: everything a run needs to go on bit-identically after its last complete
//! trial, written (atomically) every `checkpoint_every` trials, when the run is interrupted
//! (Ctrl-C, SIGTERM) and when it ends; `visuomotor run --resume` goes on from it.
//!
//! Schema version 1, one JSON object:
//!
//! | key | what |
//! |---|---|
//! | `schema_version` | [`CHECKPOINT_SCHEMA_VERSION`]; another is refused by `--resume` |
//! | `scenario` | the scenario as run (the text of `scenario.toml`): a checkpoint resumes only its own run |
//! | `trial` | the trials done; the run goes on with trial `trial + 1` |
//! | `finished` | the run ended with its last trial: nothing to resume |
//! | `files` | the files written as the run goes (`trials.csv`, `eval.csv`) and their lengths in bytes at `trial`: a resumed run cuts them back to these |
//! | `eval_last` | the learning step of the last held-out evaluation written to `eval.csv` (`[evaluation]`), null if none |
//! | `learner` | a learner's whole state (`learner_state.json`'s format), null for any other policy |
//! | `policy` | the state of a policy that is not one of the crate's learners ([`crate::experiment::Policy::save_state`], its own JSON), absent or null if it keeps none |
//! | `sampler` | the target stream (ChaCha8 state) and the sampler's counters |
//! | `camera_rng` | the camera noise stream (ChaCha8 state) |
//! | `rig` | the rig's state ([`crate::rig::RigState`]: kinematic: joint angles, time in moves; rapier: also the servo state and the multibody's coordinates and velocities), null for the real arm |
//! | `geometry` | the segment changes applied so far, in order (segment, metres as `f64` bits) |
//! | `averages` | the moving averages, counts and per-step errors ([`AveragesState`]) |
//! | `fired` | which of the scenario's events have fired (segment changes happen once) |
//! | `events` | the events recorded for `summary.json`: (trial, text, geometry) |
//! | `steps` | the learning steps before each trial done (the step clock the oracle borrows) |
//! | `wall_time_s` | wall time spent so far (s) |
//!
//! Floats outside the learner's state (which has its own exact encoding) are stored as their
//! bit patterns (`f64::to_bits`), since serde_json as built here does not read every decimal
//! back exactly. A policy's state between trials is `learner` or `policy` (a trial's recall, the
//! oracle's target, live only within the trial). The cameras' disturbances are a
//! function of the trial and the step clock, put in again at the first resumed trial.

use crate::experiment::error::ExperimentError;
use crate::experiment::output::Averages;
use crate::learn::LearnerState;
use crate::rig::RigState;
use crate::robot::Segment;
use crate::safety::SamplerStream;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::experiment::output::CHECKPOINT_SCHEMA_VERSION;

/// The checkpoint's file in a run's folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";

/// `checkpoint.json` (see the module's doc).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    pub schema_version: u32,
    pub scenario: String,
    pub trial: usize,
    pub finished: bool,
    pub files: BTreeMap<String, u64>,
    #[serde(default)]
    pub eval_last: Option<usize>,
    pub learner: Option<LearnerState>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy: Option<serde_json::Value>,
    pub sampler: SamplerStream,
    pub camera_rng: ChaCha8Rng,
    pub rig: Option<RigState>,
    pub geometry: Vec<(Segment, u64)>,
    pub averages: AveragesState,
    pub fired: Vec<bool>,
    pub events: Vec<(usize, String, bool)>,
    pub steps: Vec<usize>,
    pub wall_time_s: f64,
}

/// [`Averages`] with every float as its bit pattern.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AveragesState {
    pub coarse: Option<u64>,
    pub fine: Vec<Option<u64>>,
    pub ok: usize,
    pub failed: BTreeMap<String, usize>,
    pub learning_steps: usize,
    pub executed: BTreeMap<String, usize>,
    pub fine1_history: Vec<Option<u64>>,
    pub step_errors: Vec<(usize, u64, Option<u64>)>,
}

fn bits(x: Option<f64>) -> Option<u64> {
    x.map(f64::to_bits)
}

fn float(b: Option<u64>) -> Option<f64> {
    b.map(f64::from_bits)
}

impl From<&Averages> for AveragesState {
    fn from(a: &Averages) -> Self {
        AveragesState {
            coarse: bits(a.coarse),
            fine: a.fine.iter().map(|x| bits(*x)).collect(),
            ok: a.ok,
            failed: a.failed.clone(),
            learning_steps: a.learning_steps,
            executed: a.executed.clone(),
            fine1_history: a.fine1_history.iter().map(|x| bits(*x)).collect(),
            step_errors: a
                .step_errors
                .iter()
                .map(|(t, f1, last)| (*t, f1.to_bits(), bits(*last)))
                .collect(),
        }
    }
}

impl From<&AveragesState> for Averages {
    fn from(a: &AveragesState) -> Self {
        Averages {
            coarse: float(a.coarse),
            fine: a.fine.iter().map(|x| float(*x)).collect(),
            ok: a.ok,
            failed: a.failed.clone(),
            learning_steps: a.learning_steps,
            executed: a.executed.clone(),
            fine1_history: a.fine1_history.iter().map(|x| float(*x)).collect(),
            step_errors: a
                .step_errors
                .iter()
                .map(|(t, f1, last)| (*t, f64::from_bits(*f1), float(*last)))
                .collect(),
        }
    }
}

#[derive(Deserialize)]
struct VersionProbe {
    schema_version: u32,
}

impl Checkpoint {
    /// The checkpoint's path in the run folder `dir`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(CHECKPOINT_FILE)
    }

    /// The checkpoint in `dir`; None if there is none. A file that is not a checkpoint of this
    /// schema version is an error that names it.
    pub fn read(dir: &Path) -> Result<Option<Checkpoint>, ExperimentError> {
        let path = Self::path(dir);
        let bad = |problem: String| ExperimentError::Checkpoint {
            path: path.clone(),
            problem,
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(bad(format!("cannot read it: {e}"))),
        };
        let probe: VersionProbe = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a checkpoint (damaged?): {e}")))?;
        if probe.schema_version != CHECKPOINT_SCHEMA_VERSION {
            return Err(bad(format!(
                "schema_version {}, this build reads version {CHECKPOINT_SCHEMA_VERSION} only",
                probe.schema_version
            )));
        }
        let cp: Checkpoint = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not a checkpoint (damaged?): {e}")))?;
        if let Some(l) = &cp.learner {
            // The learner state's own version, refused with its versions.
            crate::learn::LearnerState::from_json(&serde_json::to_string(l).unwrap_or_default())
                .map_err(|e| bad(format!("its learner state: {e}")))?;
        }
        Ok(Some(cp))
    }

    /// Write it into `dir`, atomically.
    pub fn write(&self, dir: &Path) -> Result<(), ExperimentError> {
        let path = Self::path(dir);
        let json = serde_json::to_vec(self).map_err(|source| ExperimentError::Json {
            path: path.clone(),
            source,
        })?;
        crate::experiment::output::write_atomic(&path, &json)
            .map_err(|source| ExperimentError::Io { path, source })
    }

    /// The geometry changes as (segment, metres).
    pub fn geometry(&self) -> Vec<(Segment, f64)> {
        self.geometry
            .iter()
            .map(|(s, b)| (*s, f64::from_bits(*b)))
            .collect()
    }
}

/// Remove a checkpoint a former run left in `dir` (a run started afresh must not be resumed
/// from another run's state).
pub fn remove_stale(dir: &Path) -> Result<(), ExperimentError> {
    let path = Checkpoint::path(dir);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(ExperimentError::Io { path, source: e })
        }
        _ => Ok(()),
    }
}
