//! The held-out evaluation of `[evaluation]` (docs/measurement.md): every `every` learning
//! steps, at step 0 and at the end of the run, the frozen network is measured on a fixed set
//! of test targets, and one row per evaluation goes into `eval.csv`.
//!
//! Nothing of the training run is touched: the evaluation runs on a rig of its own, built
//! anew for each evaluation with the segment changes that have happened to the training rig;
//! it uses a copy of the training cameras as they are (the disturbances in force) and the
//! trial's encoder offset; its targets and its camera noise come from streams of their own
//! ([`Stream::EvalTargets`], [`Stream::EvalCameras`]) seeded from `[evaluation] seed`, not the
//! run's `seed`, and restarted at each evaluation; the policy is its frozen copy
//! ([`Policy::frozen`]: a learner's network borrowed shared, [`super::FrozenPolicy`]), which
//! does not learn. So each evaluation is a function of the network, the
//! geometry and the disturbances alone (no state from one evaluation to the next), and a run
//! with `[evaluation]` writes the same `trials.csv` as one without.
//!
//! Each test target is one trial as in training (`trial.rs`: set-target mode with the target
//! given, the coarse move, the scenario's fine moves, the same `return_to_rest` and
//! `on_rejected`), without the learning step.

use super::error::ExperimentError;
use super::output::TrialRecord;
use super::output::fault::{self, When};
use super::policy::Policy;
use super::rig_factory::build_rig;
use super::stream::{Stream, stream_seed};
use super::trial::TrialContext;
use crate::camera::StereoCameras;
use crate::rig::Rig;
use crate::robot::{Joints, Segment, rest_pose};
use crate::safety::TargetSampler;
use crate::scenario::{Evaluation, Scenario};
use crate::stats::{Rule, quantile};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The `schema_version` of `eval.csv` (its last column).
pub const EVAL_SCHEMA_VERSION: u32 = 1;

/// Draws of the target sampler allowed per test target before the evaluation gives up (a
/// target must be reachable from the rest pose on a safe straight path).
const MAX_REDRAWS: usize = 1000;

/// The `eval.csv` header for `fine_moves` fine moves.
pub fn eval_header(fine_moves: usize) -> String {
    let mut h = String::from("step,trial");
    for m in super::output::move_keys(fine_moves) {
        h += &format!(",{m}_mean_mm,{m}_median_mm,{m}_p90_mm,{m}_failed");
    }
    h += ",schema_version\n";
    h
}

/// The test targets of an evaluation on `rig` (its geometry as it is now): `targets` draws
/// of the sampler seeded from `[evaluation] seed` ([`Stream::EvalTargets`]), each one kept only
/// if the straight path from the rest pose to it is safe. The same for every run of a study
/// (the run's own `seed` plays no part) and at every evaluation with the same geometry.
pub fn eval_targets(
    scn: &Scenario,
    eval: &Evaluation,
    rig: &dyn Rig,
) -> Result<Vec<Joints>, ExperimentError> {
    let mut sampler = TargetSampler::new(scn.sampler, stream_seed(eval.seed, Stream::EvalTargets));
    let rest = rest_pose();
    let limits = rig.motion_limits();
    let mut out = Vec::with_capacity(eval.targets);
    for _ in 0..eval.targets {
        let mut found = None;
        for _ in 0..MAX_REDRAWS {
            let q = sampler
                .sample(rig.model(), rig.safety())
                .map_err(|e| ExperimentError::Evaluation(format!("target sampler: {e}")))?;
            if rig.safety().check(rig.model(), &rest, &q, &limits).is_ok() {
                found = Some(q);
                break;
            }
        }
        out.push(found.ok_or_else(|| {
            ExperimentError::Evaluation(format!(
                "no test target with a safe path from the rest pose in {MAX_REDRAWS} draws"
            ))
        })?);
    }
    Ok(out)
}

/// What an evaluation is measured under: the training run's state at that moment.
pub struct EvalConditions<'a> {
    /// The segment changes made to the training rig so far (segment, change in m), in order.
    pub segments: &'a [(Segment, f64)],
    /// The training cameras, with the disturbances in force.
    pub cams: &'a StereoCameras,
    /// The encoder offset in force (rad).
    pub offset: &'a Vector3<f64>,
}

/// Measure `policy` (a frozen copy: [`Policy::frozen`]) on the test targets under `cond`: one
/// record per target (trial numbers 1..=targets), or `None` if `stop` was set during it.
pub fn evaluate(
    scn: &Scenario,
    eval: &Evaluation,
    policy: &mut dyn Policy,
    cond: &EvalConditions,
    stop: &AtomicBool,
) -> Result<Option<Vec<TrialRecord>>, ExperimentError> {
    let mut rig = build_rig(scn)?;
    for &(segment, delta) in cond.segments {
        rig.change_segment(segment, delta)?;
    }
    let targets = eval_targets(scn, eval, rig.as_ref())?;
    let cams = cond.cams.clone();
    let mut cam_rng = ChaCha8Rng::seed_from_u64(stream_seed(eval.seed, Stream::EvalCameras));
    // Never drawn from: each trial's target is given.
    let mut sampler = TargetSampler::new(scn.sampler, stream_seed(eval.seed, Stream::EvalTargets));
    let rest = rest_pose();
    let mut records = Vec::with_capacity(targets.len());
    for (i, q) in targets.into_iter().enumerate() {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        let mut rec = TrialRecord::new(i + 1, scn.fine_moves);
        let result = TrialContext {
            rig: rig.as_mut(),
            cams: &cams,
            sampler: &mut sampler,
            cam_rng: &mut cam_rng,
            policy: &mut *policy,
            scn,
            rest: &rest,
            offset: cond.offset,
            fixed_target: Some(q),
        }
        .run(&mut rec);
        if let Err(failed) = result {
            policy.abandon();
            rec.status = failed.0;
        }
        records.push(rec);
    }
    Ok(Some(records))
}

/// One row of `eval.csv` from an evaluation's records: for the coarse move and each fine
/// move the mean, median and 90th percentile (mm, [`Rule::Rounded`] as in the reports) of the
/// errors measured, and the number of targets without one (failed before that move).
pub fn eval_row(step: usize, trial: usize, fine_moves: usize, records: &[TrialRecord]) -> String {
    let mut row = format!("{step},{trial}");
    for m in 0..=fine_moves {
        let mut v: Vec<f64> = records
            .iter()
            .filter_map(|r| {
                if m == 0 {
                    r.coarse_mm
                } else {
                    r.fine_mm.get(m - 1).copied().flatten()
                }
            })
            .collect();
        v.sort_by(f64::total_cmp);
        let failed = records.len() - v.len();
        let f = |x: Option<f64>| x.map(|x| format!("{x:.4}")).unwrap_or_default();
        let mean = (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
        row += &format!(
            ",{},{},{},{failed}",
            f(mean),
            f(quantile(&v, 0.5, Rule::Rounded)),
            f(quantile(&v, 0.9, Rule::Rounded))
        );
    }
    row += &format!(",{EVAL_SCHEMA_VERSION}\n");
    row
}

/// The evaluation of one run: when it is due, and `eval.csv`, appended and flushed a whole
/// row at a time, synced before each checkpoint ([`Evaluator::sync`]).
pub(super) struct Evaluator {
    eval: Evaluation,
    path: PathBuf,
    file: File,
    /// The step of the last evaluation written.
    last: Option<usize>,
    /// Bytes of `eval.csv` written so far (for a checkpoint).
    len: u64,
}

impl Evaluator {
    /// `eval.csv` started in `dir` with its header, if the scenario asks for an evaluation
    /// (`None` otherwise: no file).
    pub(super) fn create(dir: &Path, scn: &Scenario) -> Result<Option<Self>, ExperimentError> {
        let Some(eval) = scn.evaluation.clone() else {
            return Ok(None);
        };
        if scn.rig == crate::scenario::RigKind::Hardware {
            // Checked on reading too; this is for a scenario changed in code (`--rig`).
            return Err(ExperimentError::Evaluation(
                "[evaluation] is not possible on rig = \"hardware\": it needs a rig of its own"
                    .into(),
            ));
        }
        let path = dir.join("eval.csv");
        let io = |source| ExperimentError::Io {
            path: path.clone(),
            source,
        };
        let mut file = File::create(&path).map_err(io)?;
        let header = eval_header(scn.fine_moves);
        file.write_all(header.as_bytes())
            .and_then(|()| file.flush())
            .map_err(io)?;
        Ok(Some(Evaluator {
            eval,
            path,
            file,
            last: None,
            len: header.len() as u64,
        }))
    }

    /// The evaluation of a run resumed from its checkpoint: `eval.csv` (already cut back to
    /// the checkpoint's length by the run) appended to; `last`: the step of the last
    /// evaluation it holds.
    pub(super) fn resume(
        dir: &Path,
        scn: &Scenario,
        last: Option<usize>,
    ) -> Result<Option<Self>, ExperimentError> {
        let Some(eval) = scn.evaluation.clone() else {
            return Ok(None);
        };
        let path = dir.join("eval.csv");
        let io = |source| ExperimentError::Io {
            path: path.clone(),
            source,
        };
        let len = std::fs::metadata(&path).map_err(io)?.len();
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(io)?;
        Ok(Some(Evaluator {
            eval,
            path,
            file,
            last,
            len,
        }))
    }

    /// Bytes of `eval.csv` written so far.
    pub(super) fn len(&self) -> u64 {
        self.len
    }

    /// Sync `eval.csv` (`fdatasync`): the bytes [`Evaluator::len`] counts are on the disk.
    /// Called before each checkpoint, which names that length.
    pub(super) fn sync(&self) -> Result<(), ExperimentError> {
        self.file.sync_data().map_err(|source| ExperimentError::Io {
            path: self.path.clone(),
            source,
        })
    }

    /// The step of the last evaluation written.
    pub(super) fn last(&self) -> Option<usize> {
        self.last
    }

    /// Whether the network after `step` learning steps is still to be measured on the
    /// schedule (`step` a multiple of `every`, not measured yet).
    pub(super) fn due(&self, step: usize) -> bool {
        step.is_multiple_of(self.eval.every) && self.last != Some(step)
    }

    /// Whether the network after `step` learning steps has been measured.
    pub(super) fn done(&self, step: usize) -> bool {
        self.last == Some(step)
    }

    /// Measure the policy's frozen copy after `step` steps of its clock (`trial` training
    /// trials done) and append its row. Nothing is written if `stop` is set during it.
    pub(super) fn measure(
        &mut self,
        scn: &Scenario,
        step: usize,
        trial: usize,
        frozen: &mut dyn Policy,
        cond: &EvalConditions,
        stop: &AtomicBool,
    ) -> Result<(), ExperimentError> {
        let Some(records) = evaluate(scn, &self.eval, frozen, cond, stop)? else {
            return Ok(());
        };
        let row = eval_row(step, trial, scn.fine_moves, &records);
        fault::at(When::BeforeAppend, &self.path)
            .and_then(|()| self.file.write_all(row.as_bytes()))
            .and_then(|()| self.file.flush())
            .and_then(|()| fault::at(When::AfterAppend, &self.path))
            .map_err(|source| ExperimentError::Io {
                path: self.path.clone(),
                source,
            })?;
        self.len += row.len() as u64;
        self.last = Some(step);
        Ok(())
    }
}
