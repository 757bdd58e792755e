//! A whole run of a scenario: the trials in order, the scenario's events applied at their
//! trials, the results written as the run goes, the observers told; its checkpoints
//! (`checkpoint.rs`) and the resumption from one (`resume.rs`).

mod checkpoint;
mod resume;

pub use checkpoint::{CHECKPOINT_FILE, CHECKPOINT_SCHEMA_VERSION, Checkpoint};
pub use resume::{Resumed, checkpoint_trial, resume_with_oracle, scenario_of};

use super::disturbance::Disturbances;
use super::error::ExperimentError;
use super::evaluation::{EvalConditions, Evaluator};
use super::learner_policy::LearnerPolicy;
use super::observer::TrialObserver;
use super::oracle;
use super::output::{Averages, ResultsWriter, RunSummary, TrialRecord};
use super::policy::Policy;
use super::rig_factory::build_rig;
use super::stream::{Stream, stream_seed};
use super::trial::TrialContext;
use crate::camera::StereoCameras;
use crate::learn;
use crate::rig::Rig;
use crate::robot::{Joints, Segment, rest_pose};
use crate::safety::TargetSampler;
use crate::scenario::{Event, Now, Scenario};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// What a run is told from outside.
pub struct RunControl<'a> {
    /// Set (e.g. by Ctrl-C) to stop after the current trial; the files stay valid.
    pub stop: &'a AtomicBool,
    /// Watch the run (the progress display, the Rerun visualisation), in this order; they only
    /// read the state they are shown.
    pub observers: Vec<&'a mut dyn TrialObserver>,
}

impl<'a> RunControl<'a> {
    /// A run that stops when `stop` is set, watched by nobody.
    pub fn new(stop: &'a AtomicBool) -> Self {
        RunControl {
            stop,
            observers: Vec::new(),
        }
    }

    /// One more observer.
    pub fn observe(mut self, observer: &'a mut dyn TrialObserver) -> Self {
        self.observers.push(observer);
        self
    }
}

/// Run one scenario (no sweep) with the learner, writing results into `out`. The defaults that
/// derive from the scenario are filled in first ([`Scenario::resolved`]).
pub fn run(scn: &Scenario, out: &Path, control: RunControl) -> Result<RunSummary, ExperimentError> {
    run_learner(scn, out, control, None).map(|(summary, _)| summary)
}

/// [`run`], also giving the learning steps completed before each trial (the step clock).
/// From its checkpoint `resume` if given.
fn run_learner(
    scn: &Scenario,
    out: &Path,
    control: RunControl,
    resume: Option<&Checkpoint>,
) -> Result<(RunSummary, Vec<usize>), ExperimentError> {
    let scn = &scn.resolved();
    scn.check_memory(1, crate::scenario::physical_memory())
        .map_err(ExperimentError::TooLarge)?;
    let net = match (resume, &scn.learner.from) {
        (Some(cp), _) => checkpoint::learner_of(cp, scn, out)?,
        (None, None) => learn::build(&scn.learner.config, stream_seed(scn.seed, Stream::Learner))?,
        (None, Some(path)) => super::start_from::start_from(path, &scn.learner)?,
    };
    let mut policy = LearnerPolicy::new(net);
    run_clocked(scn, out, &mut policy, control, None, resume)
}

/// The outcome of one run of a scenario: its sweep label (empty for a single run), the
/// learner's summary and, when the scenario asks for it, the oracle's on the same targets.
pub type RunOutcome = (String, RunSummary, Option<RunSummary>);

/// Run one scenario (no sweep) with the learner into `dir`, then, if `scn.oracle`, the oracle
/// baseline on the same targets into `dir/oracle`. `oracle_observers` watch the oracle's run.
pub fn run_with_oracle<'a: 'b, 'b>(
    scn: &Scenario,
    dir: &Path,
    control: RunControl<'a>,
    oracle_observers: Vec<&'b mut dyn TrialObserver>,
) -> Result<(RunSummary, Option<RunSummary>), ExperimentError> {
    let stop = control.stop;
    let (summary, steps) = run_learner(scn, dir, control, None)?;
    let oracle = if scn.oracle {
        let mut policy = oracle::Oracle::new();
        let control = RunControl {
            stop,
            observers: oracle_observers,
        };
        // The oracle does not learn: events on the step clock happen at the trials at which
        // they happened to the learner, so both see the same disturbances on the same targets.
        let dir = dir.join("oracle");
        Some(run_clocked(scn, &dir, &mut policy, control, Some(&steps), None)?.0)
    } else {
        None
    };
    Ok((summary, oracle))
}

/// Run one scenario with any policy. Events on the step clock follow the policy's own learning
/// steps (a policy that does not learn stays at step 0).
pub fn run_with(
    scn: &Scenario,
    out: &Path,
    policy: &mut dyn Policy,
    control: RunControl,
) -> Result<RunSummary, ExperimentError> {
    run_clocked(scn, out, policy, control, None, None).map(|(summary, _)| summary)
}

/// Run one scenario with any policy; the step clock from the policy's own learning steps, or
/// from `borrowed_steps` (the learning steps before each trial of another run). From the
/// checkpoint `resume` if given (the policy's state restored by the caller). Returns the
/// summary and the step clock of each trial run.
fn run_clocked(
    scn: &Scenario,
    out: &Path,
    policy: &mut dyn Policy,
    mut control: RunControl,
    borrowed_steps: Option<&[usize]>,
    resume: Option<&Checkpoint>,
) -> Result<(RunSummary, Vec<usize>), ExperimentError> {
    let scn = &scn.resolved();
    scn.check_memory(1, crate::scenario::physical_memory())
        .map_err(ExperimentError::TooLarge)?;
    let (mut run, mut steps) = match resume {
        Some(cp) => (RunState::resume(scn, out, cp)?, cp.steps.clone()),
        None => (RunState::start(scn, out)?, Vec::with_capacity(scn.trials)),
    };
    for obs in control.observers.iter_mut() {
        obs.on_start(scn, run.rig.as_ref(), &run.cams, policy.learner());
    }
    if let Some(net) = policy.learner()
        && scn.snapshots.contains(&0)
        && resume.is_none()
    {
        // Snapshot 0: the network as initialised, before the first trial.
        run.writer.snapshot(0, net)?;
    }
    // The held-out evaluation (`[evaluation]`), of a learner only: at step 0 before the first
    // trial, after each trial that completes a multiple of `every` learning steps, at the end.
    let mut eval = match (policy.learner(), resume) {
        (Some(_), None) => Evaluator::create(out, scn)?,
        (Some(_), Some(cp)) => Evaluator::resume(out, scn, cp.eval_last)?,
        (None, _) => None,
    };
    if let Some(cp) = resume.filter(|cp| cp.trial > 0) {
        // An evaluation due after the checkpoint's trial that the interruption cut short, in
        // the conditions of that trial.
        let now = Now {
            trial: cp.trial,
            step: cp.steps[cp.trial - 1],
        };
        let offset = run.disturb(now)?;
        let after = run.averages.learning_steps;
        run.evaluate(
            &mut eval,
            after,
            cp.trial,
            policy,
            &offset,
            control.stop,
            false,
        )?;
    }
    for t in steps.len() + 1..=scn.trials {
        if control.stop.load(Ordering::Relaxed) {
            run.writer.interrupted = true;
            break;
        }
        let step = match borrowed_steps {
            Some(s) => s.get(t - 1).or(s.last()).copied().unwrap_or(0),
            None => run.averages.learning_steps,
        };
        let now = Now { trial: t, step };
        steps.push(step);
        run.segment_events(now, &mut control.observers)?;
        let offset = run.disturb(now)?;
        if t == 1 {
            run.evaluate(&mut eval, step, 0, policy, &offset, control.stop, false)?;
        }
        let mut rec = run.trial(t, &offset, policy);
        rec.learning_step = step;
        run.record(t, &rec, policy, &mut control.observers)?;
        let after = run.averages.learning_steps;
        run.evaluate(&mut eval, after, t, policy, &offset, control.stop, false)?;
        let every = scn.checkpoint_every;
        if every > 0 && t.is_multiple_of(every) && t < scn.trials {
            run.save_checkpoint(t, false, policy, &steps, eval.as_ref())?;
        }
    }
    if !run.writer.interrupted {
        let (after, done) = (run.averages.learning_steps, run.writer.trials_done());
        let offset = run.applied.as_ref().map(|d| d.encoder_offset);
        run.evaluate(
            &mut eval,
            after,
            done,
            policy,
            &offset.unwrap_or_default(),
            control.stop,
            true,
        )?;
    }
    Ok((
        run.finish(policy, &mut control.observers, &steps, eval.as_ref())?,
        steps,
    ))
}

/// The state of a run between its trials.
struct RunState<'a> {
    scn: &'a Scenario,
    /// The wall clock since the start of the run.
    wall: Instant,
    writer: ResultsWriter,
    rig: Box<dyn Rig>,
    cams: StereoCameras,
    nominal_sigma: f64,
    /// The disturbances in the cameras now.
    applied: Option<Disturbances>,
    sampler: TargetSampler,
    cam_rng: ChaCha8Rng,
    rest: Joints,
    averages: Averages,
    /// Which of the scenario's events have fired (segment changes happen once).
    fired: Vec<bool>,
    /// The segment changes made so far (for the evaluation's own rig).
    segments: Vec<(Segment, f64)>,
}

impl<'a> RunState<'a> {
    /// The results folder started, the rig at rest, the cameras, the random streams.
    fn start(scn: &'a Scenario, out: &Path) -> Result<Self, ExperimentError> {
        let wall = Instant::now();
        let writer = ResultsWriter::create(out, scn)?;
        checkpoint::remove_stale(out)?;
        let rig = build_rig(scn)?;
        let cams = StereoCameras::new(scn.cameras.clone()).map_err(ExperimentError::Cameras)?;
        Ok(RunState {
            scn,
            wall,
            writer,
            rig,
            cams,
            nominal_sigma: scn.cameras.noise.sigma,
            applied: None,
            sampler: TargetSampler::new(scn.sampler, stream_seed(scn.seed, Stream::Targets)),
            cam_rng: ChaCha8Rng::seed_from_u64(stream_seed(scn.seed, Stream::Cameras)),
            rest: rest_pose(),
            averages: Averages::new(scn.fine_moves),
            fired: vec![false; scn.events.len()],
            segments: Vec::new(),
        })
    }

    /// The geometry events due before the trial at `now` (segment changes), each once: on the
    /// step clock a step count lasts over failed trials.
    fn segment_events(
        &mut self,
        now: Now,
        observers: &mut [&mut dyn TrialObserver],
    ) -> Result<(), ExperimentError> {
        let scn = self.scn;
        let t = now.trial;
        for (i, ev) in scn.events.iter().enumerate() {
            if let Event::Segment {
                segment, delta_mm, ..
            } = ev
                && !self.fired[i]
                && ev.when().is_ok_and(|w| w.reached(now))
            {
                self.fired[i] = true;
                self.rig.change_segment(*segment, delta_mm * 1e-3)?;
                self.segments.push((*segment, delta_mm * 1e-3));
                self.writer
                    .event(t, &format!("segment {segment:?} {delta_mm:+} mm"), true);
                for obs in observers.iter_mut() {
                    obs.on_event(t, &format!("segment {segment:?} {delta_mm:+} mm"));
                }
            }
        }
        Ok(())
    }

    /// Put the disturbances at `now` into the cameras; the trial's encoder offset.
    fn disturb(&mut self, now: Now) -> Result<Vector3<f64>, ExperimentError> {
        let t = now.trial;
        let dist = Disturbances::at(&self.scn.events, now);
        // The cameras change only when the disturbances do (most trials have none).
        if self.applied.as_ref() != Some(&dist) {
            dist.apply(&mut self.cams, self.nominal_sigma)
                .map_err(|source| ExperimentError::Disturbance { trial: t, source })?;
        }
        let offset = dist.encoder_offset;
        self.applied = Some(dist);
        Ok(offset)
    }

    /// Measure the network after `step` learning steps (`trial` trials done) on the held-out
    /// targets if it is due (`last`: at the end, due if not measured yet), under the segment
    /// changes and the disturbances in force.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        eval: &mut Option<Evaluator>,
        step: usize,
        trial: usize,
        policy: &dyn Policy,
        offset: &Vector3<f64>,
        stop: &AtomicBool,
        last: bool,
    ) -> Result<(), ExperimentError> {
        let (Some(ev), Some(net)) = (eval.as_mut(), policy.learner()) else {
            return Ok(());
        };
        if ev.due(step) || (last && !ev.done(step)) {
            let cond = EvalConditions {
                segments: &self.segments,
                cams: &self.cams,
                offset,
            };
            ev.measure(self.scn, step, trial, net, &cond, stop)?;
        }
        Ok(())
    }

    /// Trial `t`, failed or not.
    fn trial(&mut self, t: usize, offset: &Vector3<f64>, policy: &mut dyn Policy) -> TrialRecord {
        let mut rec = TrialRecord::new(t, self.scn.fine_moves);
        let result = TrialContext {
            rig: self.rig.as_mut(),
            cams: &self.cams,
            sampler: &mut self.sampler,
            cam_rng: &mut self.cam_rng,
            policy: &mut *policy,
            scn: self.scn,
            rest: &self.rest,
            offset,
            fixed_target: None,
        }
        .run(&mut rec);
        if let Err(failed) = result {
            policy.abandon();
            rec.status = failed.0;
        }
        rec
    }

    /// The trial into the averages, `trials.csv`, the snapshots and the observers; the summary
    /// every 100 trials.
    fn record(
        &mut self,
        t: usize,
        rec: &TrialRecord,
        policy: &dyn Policy,
        observers: &mut [&mut dyn TrialObserver],
    ) -> Result<(), ExperimentError> {
        self.averages.push(rec);
        self.writer.trial(rec, &self.averages)?;
        if let Some(net) = policy.learner()
            && self.scn.snapshots.contains(&t)
        {
            self.writer.snapshot(t, net)?;
        }
        for obs in observers.iter_mut() {
            obs.on_trial(
                rec,
                &self.averages,
                self.rig.as_ref(),
                &self.cams,
                policy.learner(),
            );
        }
        if t.is_multiple_of(100) {
            self.writer.summary(
                &self.averages,
                self.rig.elapsed(),
                self.wall.elapsed().as_secs_f64(),
            )?;
        }
        Ok(())
    }

    /// The checkpoint after trial `t` into the run's folder.
    fn save_checkpoint(
        &self,
        t: usize,
        finished: bool,
        policy: &dyn Policy,
        steps: &[usize],
        eval: Option<&Evaluator>,
    ) -> Result<(), ExperimentError> {
        let learner = policy.learner().map(|net| net.save_state());
        self.checkpoint(t, finished, learner, steps, eval)
            .write(self.writer.dir())
    }

    /// After the last trial (or the interruption): the learner's state, the observers told, the
    /// final summary, the checkpoint (`steps`: the step clock of the trials done).
    fn finish(
        mut self,
        policy: &dyn Policy,
        observers: &mut [&mut dyn TrialObserver],
        steps: &[usize],
        eval: Option<&Evaluator>,
    ) -> Result<RunSummary, ExperimentError> {
        if let Some(net) = policy.learner() {
            self.writer.learner_state(net)?;
        }
        for obs in observers.iter_mut() {
            obs.on_finish(&self.averages);
        }
        self.writer.finish_provenance()?;
        let summary = self.writer.summary(
            &self.averages,
            self.rig.elapsed(),
            self.wall.elapsed().as_secs_f64(),
        )?;
        let done = steps.len();
        self.save_checkpoint(done, done == self.scn.trials, policy, steps, eval)?;
        Ok(summary)
    }
}
