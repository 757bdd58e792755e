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
//! | `learner` | the learner's whole state (`learner_state.json`'s format), null for the oracle |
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
//! back exactly. The policies keep no state between trials but the learner's (a trial's
//! recall, the oracle's target, live only within the trial). The cameras' disturbances are a
//! function of the trial and the step clock, put in again at the first resumed trial.

use super::RunState;
use crate::camera::StereoCameras;
use crate::experiment::error::ExperimentError;
use crate::experiment::evaluation::Evaluator;
use crate::experiment::output::{Averages, ResultsWriter};
use crate::experiment::rig_factory::build_rig_with_model;
use crate::learn::LearnerState;
use crate::rig::RigState;
use crate::robot::{ArmModel, Segment, rest_pose};
use crate::safety::{SamplerStream, TargetSampler};
use crate::scenario::Scenario;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The schema version of `checkpoint.json` this build writes and reads.
pub const CHECKPOINT_SCHEMA_VERSION: u32 = 1;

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

impl RunState<'_> {
    /// The run's state after trial `trial` (`steps`: the step clock of the trials done).
    pub(super) fn checkpoint(
        &self,
        trial: usize,
        finished: bool,
        learner: Option<LearnerState>,
        steps: &[usize],
        eval: Option<&Evaluator>,
    ) -> Checkpoint {
        let mut files = self.writer.as_you_go();
        if let Some(ev) = eval {
            files.insert("eval.csv".into(), ev.len());
        }
        Checkpoint {
            schema_version: CHECKPOINT_SCHEMA_VERSION,
            scenario: self.scn.to_toml(),
            trial,
            finished,
            files,
            eval_last: eval.and_then(Evaluator::last),
            learner,
            sampler: self.sampler.stream(),
            camera_rng: self.cam_rng.clone(),
            rig: self.rig.save_state(),
            geometry: self
                .rig
                .model()
                .changes()
                .iter()
                .map(|c| (c.segment, c.delta.to_bits()))
                .collect(),
            averages: AveragesState::from(&self.averages),
            fired: self.fired.clone(),
            events: self.writer.events().to_vec(),
            steps: steps.to_vec(),
            wall_time_s: self.wall.elapsed().as_secs_f64(),
        }
    }
}

impl<'a> RunState<'a> {
    /// The state of a run of `scn` in `out` as its checkpoint `cp` saved it: the rig rebuilt
    /// with the geometry changes, then its state put back; the files cut back to the
    /// checkpoint's trial.
    pub(super) fn resume(
        scn: &'a Scenario,
        out: &Path,
        cp: &Checkpoint,
    ) -> Result<Self, ExperimentError> {
        let bad = |problem: String| ExperimentError::Checkpoint {
            path: Checkpoint::path(out),
            problem,
        };
        if cp.fired.len() != scn.events.len() {
            return Err(bad(format!(
                "{} events fired or not, the scenario has {}",
                cp.fired.len(),
                scn.events.len()
            )));
        }
        let mut model = ArmModel::puma562()?;
        for (segment, delta) in cp.geometry() {
            model.change_segment(segment, delta)?;
        }
        let mut rig = build_rig_with_model(scn, model)?;
        match &cp.rig {
            Some(state) => rig
                .restore_state(state)
                .map_err(|e| bad(format!("its rig state: {e}")))?,
            None if rig.save_state().is_some() => {
                return Err(bad(format!("holds no state of the {} rig", rig.name())));
            }
            // The real arm: it is where it is.
            None => {}
        }
        let writer = ResultsWriter::resume(out, scn, &cp.files, cp.events.clone(), cp.trial)?;
        let cams = StereoCameras::new(scn.cameras.clone()).map_err(ExperimentError::Cameras)?;
        let wall = Instant::now()
            .checked_sub(Duration::from_secs_f64(cp.wall_time_s.max(0.0)))
            .unwrap_or_else(Instant::now);
        Ok(RunState {
            scn,
            wall,
            writer,
            rig,
            cams,
            nominal_sigma: scn.cameras.noise.sigma,
            // The disturbances go into the cameras again before the first resumed trial.
            applied: None,
            sampler: TargetSampler::resume(scn.sampler, cp.sampler.clone()),
            cam_rng: cp.camera_rng.clone(),
            rest: rest_pose(),
            averages: Averages::from(&cp.averages),
            fired: cp.fired.clone(),
            segments: cp.geometry(),
        })
    }
}

/// The learner saved in the learner run's checkpoint `cp` (in `out`), with the scenario's
/// learner parameters (the same ones: the checkpoint is of this scenario).
pub(super) fn learner_of(
    cp: &Checkpoint,
    scn: &Scenario,
    out: &Path,
) -> Result<Box<dyn crate::learn::Learner>, ExperimentError> {
    let bad = |problem: String| ExperimentError::Checkpoint {
        path: Checkpoint::path(out),
        problem,
    };
    let mut state = cp
        .learner
        .clone()
        .ok_or_else(|| bad("holds no learner state (is it the oracle's?)".into()))?;
    state.config = scn.learner.config.clone();
    crate::learn::from_state(state).map_err(|e| bad(format!("its learner state: {e}")))
}
