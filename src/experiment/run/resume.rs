//! `visuomotor run --resume`: a run folder goes on from its checkpoints, the learner's
//! (`OUT/checkpoint.json`) and, when the scenario has one, the oracle pass's
//! (`OUT/oracle/checkpoint.json`), each from its last complete trial.

use super::checkpoint::Checkpoint;
use super::{RunControl, run_clocked, run_learner};
use crate::experiment::error::ExperimentError;
use crate::experiment::observer::TrialObserver;
use crate::experiment::oracle::Oracle;
use crate::experiment::output::RunSummary;
use crate::scenario::Scenario;
use std::path::Path;

/// What a resumption did.
#[derive(Debug, Clone, PartialEq)]
pub struct Resumed {
    /// The learner's summary, and the oracle's if the scenario has an oracle pass.
    pub summary: RunSummary,
    pub oracle: Option<RunSummary>,
    /// The trials done at the learner's checkpoint, and at the oracle's (None: it had none
    /// and ran from its start).
    pub from: (usize, Option<usize>),
    /// Whether every part had finished already: then nothing was run or written.
    pub already_finished: bool,
}

/// The scenario a run folder's checkpoint was made of (the text of its `scenario.toml`), to
/// resume it with.
pub fn scenario_of(dir: &Path) -> Result<Scenario, ExperimentError> {
    let path = Checkpoint::path(dir);
    let cp = Checkpoint::read(dir)?.ok_or_else(|| missing(dir))?;
    let bad = |problem: String| ExperimentError::Checkpoint {
        path: path.clone(),
        problem,
    };
    let scn: Scenario =
        toml::from_str(&cp.scenario).map_err(|e| bad(format!("its scenario: {e}")))?;
    scn.validate()
        .map_err(|e| bad(format!("its scenario: {e}")))?;
    if scn.to_toml() != cp.scenario {
        return Err(bad(
            "its scenario does not read back as it was written".into()
        ));
    }
    Ok(scn)
}

fn missing(dir: &Path) -> ExperimentError {
    ExperimentError::Checkpoint {
        path: Checkpoint::path(dir),
        problem: "no checkpoint to resume from (not a run folder, a run written before \
                  checkpoints existed, or one killed before its first checkpoint)"
            .into(),
    }
}

/// The trials done at the checkpoint of `scn` (the scenario as it would run) in the folder
/// `dir`, and whether its run had finished; None if it holds none, or one of another scenario.
pub fn checkpoint_trial(
    dir: &Path,
    scn: &Scenario,
) -> Result<Option<(usize, bool)>, ExperimentError> {
    Ok(Checkpoint::read(dir)?
        .filter(|cp| cp.scenario == scn.resolved().to_toml())
        .map(|cp| (cp.trial, cp.finished)))
}

/// The summary.json of a finished part.
fn summary_of(dir: &Path) -> Result<RunSummary, ExperimentError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io {
        path: path.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| ExperimentError::Json { path, source })
}

/// The checkpoint of `scn` in `dir`: refused when it is of another scenario.
fn checkpoint_of(dir: &Path, scn: &Scenario) -> Result<Option<Checkpoint>, ExperimentError> {
    let Some(cp) = Checkpoint::read(dir)? else {
        return Ok(None);
    };
    if cp.scenario != scn.resolved().to_toml() {
        return Err(ExperimentError::Checkpoint {
            path: Checkpoint::path(dir),
            problem: "is the checkpoint of another scenario (its `scenario` differs from the \
                      one to resume); nothing resumed"
                .into(),
        });
    }
    if cp.steps.len() != cp.trial {
        return Err(ExperimentError::Checkpoint {
            path: Checkpoint::path(dir),
            problem: format!(
                "says {} trials done but holds the step clock of {}",
                cp.trial,
                cp.steps.len()
            ),
        });
    }
    Ok(Some(cp))
}

/// Resume the run of `scn` in `dir`: the learner from `dir/checkpoint.json` unless it had
/// finished, then (if `scn.oracle`) the oracle pass from `dir/oracle/checkpoint.json`, or from
/// its start if it has none. A part that had finished is left as it is; if all had, nothing is
/// written. The files written as the run goes are cut back to each checkpoint's trial (at most
/// `checkpoint_every` trials are run again).
pub fn resume_with_oracle<'a: 'b, 'b>(
    scn: &Scenario,
    dir: &Path,
    control: RunControl<'a>,
    oracle_observers: Vec<&'b mut dyn TrialObserver>,
) -> Result<Resumed, ExperimentError> {
    let stop = control.stop;
    let cp = checkpoint_of(dir, scn)?.ok_or_else(|| missing(dir))?;
    let oracle_dir = dir.join("oracle");
    let oracle_cp = if scn.oracle {
        checkpoint_of(&oracle_dir, scn)?
    } else {
        None
    };
    let oracle_done = !scn.oracle || oracle_cp.as_ref().is_some_and(|c| c.finished);
    if cp.finished && oracle_done {
        return Ok(Resumed {
            summary: summary_of(dir)?,
            oracle: scn.oracle.then(|| summary_of(&oracle_dir)).transpose()?,
            from: (cp.trial, oracle_cp.map(|c| c.trial)),
            already_finished: true,
        });
    }
    let (summary, steps) = if cp.finished {
        (summary_of(dir)?, cp.steps.clone())
    } else {
        run_learner(scn, dir, control, Some(&cp))?
    };
    let oracle = if !scn.oracle {
        None
    } else if oracle_done {
        Some(summary_of(&oracle_dir)?)
    } else {
        let control = RunControl {
            stop,
            observers: oracle_observers,
        };
        let mut policy = Oracle::new();
        let scn = &scn.resolved();
        Some(
            run_clocked(
                scn,
                &oracle_dir,
                &mut policy,
                control,
                Some(&steps),
                oracle_cp.as_ref(),
            )?
            .0,
        )
    };
    Ok(Resumed {
        summary,
        oracle,
        from: (cp.trial, oracle_cp.map(|c| c.trial)),
        already_finished: false,
    })
}
