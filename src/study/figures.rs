//! The figure study: run the figure scenarios (each with its oracle, if it asks for one) and
//! the Fig. 5 test move into one folder, then let `report` draw the paper's figures and write
//! the paper-vs-measured report from the results.

use super::{StudyError, figure5};
use crate::experiment::{self, RunControl};
use crate::report::{self, Claims, FIGURE_SCENARIOS, Runs};
use crate::scenario::{RigKind, Scenario};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Options of the figures command.
#[derive(Debug, Clone)]
pub struct FigureOptions {
    /// Output folder: plots, `report.md`, and the runs under `runs/`.
    pub out: PathBuf,
    /// Folder with the figure scenarios.
    pub scenarios: PathBuf,
    /// Run every scenario on this rig instead of the one it names.
    pub rig: Option<RigKind>,
    /// Override the number of trials (for a quick look; the claims need 4000).
    pub trials: Option<usize>,
    /// Reuse runs already in `out/runs/` instead of running them again.
    pub reuse: bool,
}

/// One run of a scenario (a sweep point labelled `label`, or the whole scenario) into `dir`.
fn run_point(
    scenario: &str,
    label: &str,
    run: &Scenario,
    dir: &Path,
    stop: &AtomicBool,
) -> Result<experiment::RunOutcome, StudyError> {
    let control = RunControl::new(stop);
    let (s, o) = experiment::run_with_oracle(run, dir, control, Vec::new()).map_err(|e| {
        StudyError::Run {
            scenario: scenario.to_string(),
            label: label.to_string(),
            source: e.into(),
        }
    })?;
    Ok((label.to_string(), s, o))
}

/// Run one figure scenario (with its oracle, if it asks for one) into `dir`.
fn run_one(
    path: &Path,
    dir: &Path,
    opts: &FigureOptions,
    stop: &AtomicBool,
) -> Result<(), StudyError> {
    let mut scn = Scenario::load(path)?;
    if let Some(r) = opts.rig {
        scn.rig = r;
    }
    if let Some(t) = opts.trials {
        scn.trials = t;
    }
    if opts.reuse && dir.join("done").exists() {
        return Ok(());
    }
    let runs = scn.expand(path)?;
    let single = runs.len() == 1;
    use rayon::prelude::*;
    let outcomes = runs
        .par_iter()
        .map(|(label, run)| {
            let d = if single {
                dir.to_path_buf()
            } else {
                dir.join(label)
            };
            run_point(&scn.name, label, run, &d, stop)
        })
        .collect::<Result<Vec<_>, _>>()?;
    if !single {
        let table = experiment::plan_table(&scn.sweep_plan(path)?.0, &outcomes);
        let path = dir.join("sweep.csv");
        experiment::output::write_atomic(&path, table.as_bytes())
            .map_err(|source| StudyError::Write { path, source })?;
    }
    // Marks a finished scenario for `--reuse`.
    let done = dir.join("done");
    std::fs::write(&done, "").map_err(|source| StudyError::Write { path: done, source })?;
    Ok(())
}

/// Run everything and write the plots and `report.md`. Returns the claims table.
pub fn figures(
    opts: &FigureOptions,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<Claims, StudyError> {
    let runs = opts.out.join("runs");
    std::fs::create_dir_all(&runs).map_err(|source| StudyError::CreateDir {
        path: runs.clone(),
        source,
    })?;
    log("fig. 5: straight test move");
    figure5(&opts.out.join("fig5-test-move"))?;
    for name in FIGURE_SCENARIOS {
        log(&format!("running {name}"));
        run_one(
            &opts.scenarios.join(format!("{name}.toml")),
            &runs.join(name),
            opts,
            stop,
        )?;
    }
    Ok(report::figures::from_runs(&Runs::new(&opts.out))?)
}
