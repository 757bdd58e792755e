//! A whole run of a scenario, started one way: the builder [`Run`]. A run is one pass of its
//! policy over the scenario's trials (`pass.rs`) and, when asked, the oracle's pass on the same
//! targets; it writes its results as it goes, its checkpoints (`checkpoint.rs`) and goes on
//! from them (`resume.rs` reads them).
//!
//! ```no_run
//! use visuomotor::experiment::Run;
//! use visuomotor::scenario::Scenario;
//!
//! let scn = Scenario::load("scenarios/fig7-neural-gas.toml")?.resolve();
//! let done = Run::new(&scn).out("out/fig7").start()?;
//! println!("{:?}", done.summary.final_error_mm);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod checkpoint;
mod pass;
mod resume;

pub use checkpoint::{AveragesState, CHECKPOINT_FILE, CHECKPOINT_SCHEMA_VERSION, Checkpoint};
pub use resume::{checkpoint_trial, scenario_of};

use super::broyden::Broyden;
use super::error::ExperimentError;
use super::learner_policy::LearnerPolicy;
use super::observer::TrialObserver;
use super::oracle::Oracle;
use super::output::RunSummary;
use super::policy::Policy;
use super::stream::{Stream, stream_seed};
use crate::learn;
use crate::scenario::{PolicySection, ResolvedScenario};
use pass::Pass;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// A run that is never stopped from outside.
static NEVER: AtomicBool = AtomicBool::new(false);

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The policy's summary (`summary.json`).
    pub summary: RunSummary,
    /// The oracle pass's, when the run had one.
    pub oracle: Option<RunSummary>,
    /// For a resumed run: the trials done at the policy's checkpoint, and at the oracle's
    /// (`None`: it had none and ran from its start).
    pub resumed_from: Option<(usize, Option<usize>)>,
    /// A resumed run whose every part had finished already: nothing was run or written.
    pub already_finished: bool,
}

/// The one way to start a run of a [`ResolvedScenario`]:
///
/// ```text
/// Run::new(&resolved).out(dir).policy(&mut p).oracle(true).observe(&mut o).resume().start()
/// ```
///
/// Without [`Run::policy`] the run's policy is the scenario's `[learner]` (its network built
/// from the learner stream of the scenario's seed, or from `[learner] from`). Without
/// [`Run::oracle`], the oracle pass runs as the scenario's `oracle` says; it goes into
/// `OUT/oracle/`, borrows the policy's step clock (both see the same disturbances on the same
/// targets) and has no held-out evaluation. The run refuses, before anything is written, a
/// scenario whose memory estimate exceeds this machine's memory.
pub struct Run<'r, 'o> {
    scn: &'r ResolvedScenario,
    out: PathBuf,
    policy: Option<&'r mut dyn Policy>,
    oracle: Option<bool>,
    observers: Vec<&'o mut dyn TrialObserver>,
    oracle_observers: Vec<&'o mut dyn TrialObserver>,
    stop: &'r AtomicBool,
    resume: bool,
}

impl<'r, 'o> Run<'r, 'o> {
    /// A run of `scn` into `out/<scenario name>`, with its learner, watched by nobody.
    pub fn new(scn: &'r ResolvedScenario) -> Self {
        Run {
            scn,
            out: Path::new("out").join(&scn.name),
            policy: None,
            oracle: None,
            observers: Vec::new(),
            oracle_observers: Vec::new(),
            stop: &NEVER,
            resume: false,
        }
    }

    /// The results folder (created if missing).
    pub fn out(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out = dir.into();
        self
    }

    /// The policy that drives the arm (default: the scenario's learner). Its state after the
    /// run stays in it; with [`Run::resume`] it is first put back from the checkpoint.
    pub fn policy(mut self, policy: &'r mut dyn Policy) -> Self {
        self.policy = Some(policy);
        self
    }

    /// Run the oracle pass or not (default: the scenario's `oracle`).
    pub fn oracle(mut self, oracle: bool) -> Self {
        self.oracle = Some(oracle);
        self
    }

    /// One more observer of the policy's pass (the progress display, the Rerun recording), in
    /// this order; they only read the state they are shown.
    pub fn observe(mut self, observer: &'o mut dyn TrialObserver) -> Self {
        self.observers.push(observer);
        self
    }

    /// One more observer of the oracle pass.
    pub fn observe_oracle(mut self, observer: &'o mut dyn TrialObserver) -> Self {
        self.oracle_observers.push(observer);
        self
    }

    /// Stop after the current trial when `stop` is set (e.g. by Ctrl-C): the checkpoint is
    /// written and the files stay valid; the summary says `interrupted`.
    pub fn stop_when(mut self, stop: &'r AtomicBool) -> Self {
        self.stop = stop;
        self
    }

    /// Go on from the checkpoints in the results folder (`checkpoint.json`, and
    /// `oracle/checkpoint.json` for the oracle pass) instead of starting afresh. A part that
    /// had finished is left as it is; if all had, nothing is written. The files written as
    /// the run goes are cut back to each checkpoint's trial. A missing or damaged checkpoint,
    /// or one of another scenario, is an error and nothing changes.
    pub fn resume(mut self) -> Self {
        self.resume = true;
        self
    }

    /// Run it.
    pub fn start(self) -> Result<RunResult, ExperimentError> {
        let Run {
            scn,
            out,
            policy,
            oracle,
            observers,
            oracle_observers,
            stop,
            resume,
        } = self;
        scn.check_memory(1, crate::scenario::physical_memory())
            .map_err(ExperimentError::TooLarge)?;
        let with_oracle = oracle.unwrap_or(scn.oracle);
        let oracle_dir = out.join("oracle");
        let (cp, oracle_cp) = if resume {
            let cp = resume::checkpoint_of(&out, scn)?.ok_or_else(|| resume::missing(&out))?;
            let oracle_cp = if with_oracle {
                resume::checkpoint_of(&oracle_dir, scn)?
            } else {
                None
            };
            (Some(cp), oracle_cp)
        } else {
            (None, None)
        };
        let resumed_from = cp
            .as_ref()
            .map(|c| (c.trial, oracle_cp.as_ref().map(|o| o.trial)));
        let oracle_done = !with_oracle || oracle_cp.as_ref().is_some_and(|c| c.finished);
        if let Some(cp) = cp.as_ref().filter(|cp| cp.finished && oracle_done) {
            return Ok(RunResult {
                summary: resume::summary_of(&out)?,
                oracle: with_oracle
                    .then(|| resume::summary_of(&oracle_dir))
                    .transpose()?,
                resumed_from: Some((cp.trial, oracle_cp.map(|c| c.trial))),
                already_finished: true,
            });
        }
        // The policy's pass, or its summary if it had finished.
        let mut own: Box<dyn Policy>;
        let policy: &mut dyn Policy = match policy {
            Some(p) => p,
            None => {
                own = scenario_policy(scn, cp.as_ref())?;
                own.as_mut()
            }
        };
        if let Some(cp) = &cp {
            restore(policy, cp, &out)?;
        }
        let (summary, steps) = match &cp {
            Some(cp) if cp.finished => (resume::summary_of(&out)?, cp.steps.clone()),
            _ => Pass {
                scn,
                out: &out,
                policy,
                stop,
                observers,
                borrowed_steps: None,
                resume: cp.as_ref(),
                evaluate: true,
            }
            .run()?,
        };
        let oracle = if !with_oracle {
            None
        } else if oracle_done {
            Some(resume::summary_of(&oracle_dir)?)
        } else {
            let mut policy = Oracle::new();
            Some(
                Pass {
                    scn,
                    out: &oracle_dir,
                    policy: &mut policy,
                    stop,
                    observers: oracle_observers,
                    borrowed_steps: Some(&steps),
                    resume: oracle_cp.as_ref(),
                    evaluate: false,
                }
                .run()?
                .0,
            )
        };
        Ok(RunResult {
            summary,
            oracle,
            resumed_from,
            already_finished: false,
        })
    }
}

/// The scenario's `[learner]` as the run's policy: built from the learner stream of the seed,
/// or from `[learner] from`; on resume, from the checkpoint's state (put back by [`restore`]).
/// The scenario's own policy: its `[policy]` if it has one, else its `[learner]`.
fn scenario_policy(
    scn: &ResolvedScenario,
    cp: Option<&Checkpoint>,
) -> Result<Box<dyn Policy>, ExperimentError> {
    Ok(match &scn.policy {
        Some(PolicySection::Broyden(c)) => Box::new(Broyden::new(c.clone())),
        None => Box::new(scenario_learner(scn, cp)?),
    })
}

fn scenario_learner(
    scn: &ResolvedScenario,
    cp: Option<&Checkpoint>,
) -> Result<LearnerPolicy, ExperimentError> {
    let net = match (cp, &scn.learner.from) {
        (None, Some(path)) => super::start_from::start_from(path, &scn.learner)?,
        _ => learn::build(&scn.learner.config, stream_seed(scn.seed, Stream::Learner))?,
    };
    Ok(LearnerPolicy::new(net))
}

/// Put the policy's state saved in the checkpoint `cp` (of the folder `out`) back.
fn restore(policy: &mut dyn Policy, cp: &Checkpoint, out: &Path) -> Result<(), ExperimentError> {
    let bad = |problem: String| ExperimentError::Checkpoint {
        path: Checkpoint::path(out),
        problem,
    };
    let state = match (&cp.learner, &cp.policy) {
        (Some(l), _) => {
            Some(serde_json::to_value(l).map_err(|e| bad(format!("its learner state: {e}")))?)
        }
        (None, Some(v)) => Some(v.clone()),
        (None, None) => None,
    };
    match state {
        Some(v) => policy
            .restore_state(&v)
            .map_err(|e| bad(format!("its state of the policy `{}`: {e}", policy.name()))),
        None if policy.learner().is_some() => {
            Err(bad("holds no learner state (is it the oracle's?)".into()))
        }
        None => Ok(()),
    }
}
