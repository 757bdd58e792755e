//! What the runs of a scenario need of this machine's memory, as `run` starts them: the points
//! of a sweep go in parallel, one per core. `run` refuses a plan this machine cannot hold before
//! anything is written (`check_fits` in `run.rs`; a Slurm task, `--point K`, checks its point on
//! its node); `check` only tells: the estimate, and a warning when this machine would refuse
//! it (a file's validity does not depend on the machine that reads it).

use std::path::Path;
use visuomotor::scenario::{self, ResolvedScenario, Scenario, ScenarioError, gib};

/// How many of `runs` runs `run` starts at once on this machine: one per core.
pub(crate) fn at_once(runs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(runs).max(1)
}

/// What `check` says about the memory of the scenario at `path` (its runs `runs`): one line with
/// the estimate of the largest run, of the runs at once and this machine's memory, and the
/// refusal `run` would give on this machine, if it would.
pub(crate) struct Report {
    pub line: String,
    pub refusal: Option<ScenarioError>,
}

pub(crate) fn report(path: &Path, runs: &[(String, Scenario)]) -> Report {
    let at_once = at_once(runs.len());
    let physical = scenario::physical_memory();
    let resolved: Vec<(&str, ResolvedScenario)> = runs
        .iter()
        .map(|(label, run)| (label.as_str(), run.resolve()))
        .collect();
    let largest = resolved
        .iter()
        .map(|(label, run)| (*label, run.memory_estimate()))
        .max_by_key(|(_, e)| e.total());
    let mut line = match &largest {
        Some((label, e)) if runs.len() > 1 => {
            format!(
                "memory: the largest run (point {label}) needs {}",
                e.describe()
            )
        }
        Some((_, e)) => format!("memory: a run needs {}", e.describe()),
        None => "memory: no runs".into(),
    };
    if let Some((_, e)) = &largest
        && at_once > 1
    {
        line += &format!(
            "; {at_once} runs at once (one per core of this machine) need up to about {}",
            gib(e.total().saturating_mul(at_once as u64))
        );
    }
    line += &match physical {
        Some(p) => format!("; this machine has {} of physical memory", gib(p)),
        None => "; this machine's memory is unknown, so `run` refuses no size here".into(),
    };
    let refusal = resolved.iter().find_map(|(_, run)| {
        run.check_memory(at_once, physical).err().map(|e| {
            let text = std::fs::read_to_string(path).unwrap_or_default();
            ScenarioError::at_key(path, &text, e)
        })
    });
    Report { line, refusal }
}
