//! `visuomotor run --resume OUT`: go on with the run in OUT from its checkpoint (the scenario
//! is the one saved in it). OUT is a run's folder (a single run, or one point of a sweep: then
//! its `point.json` is rewritten) or a sweep's folder (every point that has a checkpoint goes
//! on, in parallel as a local sweep runs; then `sweep.csv`, as `visuomotor collect` writes it).

use crate::collect::{self, PointStatus};
use crate::interrupt::{self, STOP};
use crate::launch::{RerunArgs, Shared, point_status, run_all, run_one};
use crate::progress::Display;
use anyhow::{Context, Result, bail};
use std::path::Path;
use std::sync::atomic::Ordering;
use visuomotor::experiment::{self, CHECKPOINT_FILE, Outcome};
use visuomotor::scenario::{ResolvedScenario, SweepPlan};

/// `--resume DIR` (with `--quiet` and the `--rerun` options of the command line).
pub fn run(dir: &Path, quiet: bool, rerun: &RerunArgs) -> Result<()> {
    let display = Display::new(quiet);
    interrupt::install(&display);
    if dir.join(CHECKPOINT_FILE).exists() {
        return resume_folder(dir, rerun, display);
    }
    if SweepPlan::path_in(dir).exists() {
        return resume_sweep(dir, rerun, display);
    }
    bail!(
        "{}: nothing to resume: neither {CHECKPOINT_FILE} (a run's folder) nor sweep-plan.json \
         (a sweep's folder) is there",
        dir.display()
    )
}

/// The run in `dir` (a single run, or a point of a sweep).
fn resume_folder(dir: &Path, rerun: &RerunArgs, display: Display) -> Result<()> {
    let scn = experiment::scenario_of(dir)?;
    // A point of a sweep: its point.json says which.
    let point: Option<PointStatus> = std::fs::read_to_string(dir.join("point.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let shared = Shared {
        single: true,
        out: dir,
        rerun: rerun.target(),
        display,
        resume: true,
    };
    let mut progress = shared.display.bar(&scn.name, scn.name.len(), scn.trials);
    let result = run_one("", &scn, &shared, &mut progress);
    if let Some(p) = &point {
        point_status(p.index, &p.label, &result).write(dir)?;
    }
    let outcome: Outcome = result?;
    let stopped = crate::launch::interrupted(&outcome.result);
    let table = experiment::results_table(&[outcome], scn.fine_moves);
    print!("{table}");
    if let (Some(_), Some(parent)) = (&point, dir.parent()) {
        eprintln!(
            "a point of a sweep: `visuomotor collect {}` updates its sweep.csv",
            parent.display()
        );
    }
    if stopped.is_some() || STOP.load(Ordering::SeqCst) {
        bail!(
            "interrupted again; the results of the trials done are in {} (resume again)",
            dir.display()
        );
    }
    Ok(())
}

/// Every point of the sweep in `dir` that has a checkpoint, then `sweep.csv`; the points
/// without one are named (they never started: run them with `--point K`).
fn resume_sweep(dir: &Path, rerun: &RerunArgs, display: Display) -> Result<()> {
    let plan = SweepPlan::read(dir)?;
    let mut runs: Vec<(String, ResolvedScenario)> = Vec::new();
    let mut points = Vec::new();
    let mut missing = Vec::new();
    for p in &plan.points {
        let pdir = dir.join(&p.label);
        if pdir.join(CHECKPOINT_FILE).exists() {
            let scn = experiment::scenario_of(&pdir)
                .with_context(|| format!("point {} ({})", p.index, p.label))?;
            runs.push((p.label.clone(), scn));
            points.push(p);
        } else {
            missing.push(p);
        }
    }
    eprintln!(
        "resuming {} of the {} points of {} in {}",
        runs.len(),
        plan.points.len(),
        plan.scenario,
        dir.display()
    );
    let shared = Shared {
        single: false,
        out: dir,
        rerun: rerun.target(),
        display: display.for_sweep(),
        resume: true,
    };
    let results = run_all(&runs, &shared);
    let mut first_err = None;
    for (p, r) in points.iter().zip(&results) {
        point_status(p.index, &p.label, r).write(&dir.join(&p.label))?;
    }
    for r in results {
        if let Err(e) = r {
            if first_err.is_some() {
                eprintln!("error: {e:#}");
            }
            first_err.get_or_insert(e);
        }
    }
    let gathered = collect::gather(dir, &plan);
    collect::write_table(dir, &gathered)?;
    print!("{}", gathered.table);
    for p in &missing {
        eprintln!(
            "point {} ({}): no checkpoint, it never started: run it with \
             `visuomotor run SCENARIO --point {} --out {}`, then `visuomotor collect {}`",
            p.index,
            p.label,
            p.index,
            dir.display(),
            dir.display()
        );
    }
    if let Some(e) = first_err {
        return Err(e);
    }
    if STOP.load(Ordering::SeqCst) {
        bail!(
            "interrupted again; the results of the trials done are in {} (resume again)",
            dir.display()
        );
    }
    if !missing.is_empty() {
        bail!(
            "{} of {} points have no checkpoint and were not run",
            missing.len(),
            plan.points.len()
        );
    }
    Ok(())
}
