//! What `visuomotor run --resume` reads of a run folder before going on: the scenario its
//! checkpoint was made of, the checkpoints of the run (`OUT/checkpoint.json`) and of its
//! oracle pass (`OUT/oracle/checkpoint.json`), each checked against the scenario to resume,
//! and the summaries of parts that had finished.

use super::checkpoint::Checkpoint;
use crate::experiment::error::ExperimentError;
use crate::experiment::output::RunSummary;
use crate::scenario::{ResolvedScenario, Scenario};
use std::path::Path;

/// The scenario a run folder's checkpoint was made of (the text of its `scenario.toml`,
/// every default filled in), to resume it with.
pub fn scenario_of(dir: &Path) -> Result<ResolvedScenario, ExperimentError> {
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
    let resolved = scn.resolve();
    if *resolved.scenario() != scn {
        return Err(bad(
            "its scenario is not one as run (a default is missing from it)".into(),
        ));
    }
    Ok(resolved)
}

/// The error for a folder without a checkpoint.
pub(super) fn missing(dir: &Path) -> ExperimentError {
    ExperimentError::Checkpoint {
        path: Checkpoint::path(dir),
        problem: "no checkpoint to resume from (not a run folder, a run written before \
                  checkpoints existed, or one killed before its first checkpoint)"
            .into(),
    }
}

/// Whether the checkpoint `cp` is of the scenario `scn`: the scenario it holds, read back
/// and resolved, has the same values (not the same text: a file written by another version
/// may spell a value differently).
fn same_scenario(cp: &Checkpoint, scn: &ResolvedScenario) -> bool {
    toml::from_str::<Scenario>(&cp.scenario).is_ok_and(|s| s.resolve() == *scn)
}

/// The trials done at the checkpoint of `scn` in the folder `dir`, and whether its run had
/// finished; None if it holds none, or one of another scenario.
pub fn checkpoint_trial(
    dir: &Path,
    scn: &ResolvedScenario,
) -> Result<Option<(usize, bool)>, ExperimentError> {
    Ok(Checkpoint::read(dir)?
        .filter(|cp| same_scenario(cp, scn))
        .map(|cp| (cp.trial, cp.finished)))
}

/// The summary.json of a finished part.
pub(super) fn summary_of(dir: &Path) -> Result<RunSummary, ExperimentError> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|source| ExperimentError::Io {
        path: path.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| ExperimentError::Json { path, source })
}

/// The checkpoint of `scn` in `dir`: refused when it is of another scenario.
pub(super) fn checkpoint_of(
    dir: &Path,
    scn: &ResolvedScenario,
) -> Result<Option<Checkpoint>, ExperimentError> {
    let Some(cp) = Checkpoint::read(dir)? else {
        return Ok(None);
    };
    if !same_scenario(&cp, scn) {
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
