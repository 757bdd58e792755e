//! `visuomotor run`: run a scenario (one run, or the points of a sweep in parallel), each with
//! its progress display, its Rerun recording if asked for, and its oracle pass if the scenario
//! asks for one; then print (and for a sweep write) the table of results.

use crate::interrupt::{self, STOP};
use crate::progress::{Display, TrialProgress};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use visuomotor::experiment::{self, RunControl, RunOutcome};
use visuomotor::scenario::{self, Scenario, ScenarioError};
use visuomotor::viz::{RerunTarget, VizConfig};

#[derive(clap::Args)]
pub struct RunArgs {
    /// The scenario file (TOML), e.g. scenarios/fig7-neural-gas.toml.
    scenario: PathBuf,
    /// Output folder (default: out/<scenario name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override the number of trials.
    #[arg(long)]
    trials: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// For rig = "hardware": connect, check the rest pose and every planned set-target pose
    /// against the safety zones and the controller's limits, and move nothing.
    #[arg(long)]
    dry_run: bool,
    /// Log the run to Rerun (docs/rerun.md): `spawn` (start a viewer), `connect[=ADDR]` (a
    /// viewer already running, default 127.0.0.1:9876) or `save[=PATH]` (an .rrd file,
    /// default OUT/rerun.rrd).
    #[arg(long, value_name = "MODE")]
    rerun: Option<RerunTarget>,
    /// With --rerun: log both camera images every N trials (0: never).
    #[arg(long, value_name = "N", default_value_t = VizConfig::default().image_every)]
    rerun_images: usize,
    /// With --rerun: log the whole network every K trials (and at the snapshot trials).
    #[arg(long, value_name = "K", default_value_t = VizConfig::default().network_every)]
    rerun_network: usize,
}

/// What every run of the scenario shares.
struct Shared<'a> {
    /// The scenario is one run (no sweep): it goes straight into `out`.
    single: bool,
    out: &'a Path,
    rerun: Option<(RerunTarget, VizConfig)>,
    display: Display,
}

pub fn run(args: RunArgs) -> Result<()> {
    let scn = load_scenario(&args.scenario, args.seed, args.trials)?;
    if args.dry_run {
        return crate::dry_run::run(&scn, &args.scenario);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scn.name));
    let display = Display::new(args.quiet);
    interrupt::install(&display);
    let runs = scn.expand(&args.scenario)?;
    check_fits(&args.scenario, &runs)?;
    let single = runs.len() == 1;
    eprintln!(
        "running {} ({} run{}) into {}",
        scn.name,
        runs.len(),
        if single { "" } else { "s" },
        out.display()
    );
    let shared = Shared {
        single,
        out: &out,
        rerun: args.rerun.map(|t| {
            (
                t,
                VizConfig {
                    image_every: args.rerun_images,
                    network_every: args.rerun_network,
                },
            )
        }),
        display: if single { display } else { display.for_sweep() },
    };
    let results = run_all(&runs, &shared);
    finish(results, &scn, &shared)
}

/// The scenario file with the command line's overrides.
fn load_scenario(path: &Path, seed: Option<u64>, trials: Option<usize>) -> Result<Scenario> {
    let mut scn = Scenario::load(path)?;
    if let Some(s) = seed {
        scn.seed = s;
    }
    if let Some(t) = trials {
        if t == 0 {
            bail!("--trials must be at least 1");
        }
        scn.trials = t;
    }
    Ok(scn)
}

/// Refuse, before anything is written, a plan of runs that this machine cannot hold: the runs
/// of a sweep go in parallel (one per core), so each must fit that many times.
fn check_fits(path: &Path, runs: &[(String, Scenario)]) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let at_once = cores.min(runs.len());
    let physical = scenario::physical_memory();
    for (_, run) in runs {
        if let Err(e) = run.resolved().check_memory(at_once, physical) {
            let text = std::fs::read_to_string(path).unwrap_or_default();
            return Err(ScenarioError::at_key(path, &text, e).into());
        }
    }
    Ok(())
}

/// The label of a run's bar or lines, and of its oracle pass's.
fn labels(label: &str, run: &Scenario, single: bool) -> (String, String) {
    if single {
        (run.name.clone(), "oracle".into())
    } else {
        (label.to_string(), format!("{label} oracle"))
    }
}

/// Every run of the scenario, in parallel, each with its progress (the bars made here, in the
/// sweep's order); the outcomes in that order.
fn run_all(runs: &[(String, Scenario)], shared: &Shared) -> Vec<Result<RunOutcome>> {
    let width = runs
        .iter()
        .map(|(label, run)| {
            let (own, oracle) = labels(label, run, shared.single);
            if run.oracle {
                own.len().max(oracle.len())
            } else {
                own.len()
            }
        })
        .max()
        .unwrap_or(0);
    let progress: Vec<TrialProgress> = runs
        .iter()
        .map(|(label, run)| {
            let own = labels(label, run, shared.single).0;
            shared.display.bar(&own, width, run.trials)
        })
        .collect();
    runs.par_iter()
        .zip(progress)
        .map(|((label, run), mut progress)| run_one(label, run, shared, &mut progress))
        .collect()
}

/// One run (a point of a sweep, or the whole scenario) and its oracle pass, observed by its
/// progress display and, with `--rerun`, its recording.
fn run_one(
    label: &str,
    run: &Scenario,
    shared: &Shared,
    progress: &mut TrialProgress,
) -> Result<RunOutcome> {
    let dir = if shared.single {
        shared.out.to_path_buf()
    } else {
        shared.out.join(label)
    };
    let mut viz = crate::recording::open(
        shared.rerun.as_ref(),
        &dir,
        &run.name,
        label,
        &shared.display,
    )?;
    let mut oracle_progress = progress.then(&labels(label, run, shared.single).1);
    let mut control = RunControl::new(&STOP).observe(progress);
    if let Some(v) = viz.as_mut() {
        control = control.observe(v);
    }
    let name = if shared.single {
        run.name.as_str()
    } else {
        label
    };
    let (summary, oracle) =
        experiment::run_with_oracle(run, &dir, control, vec![&mut oracle_progress])
            .with_context(|| format!("run {name}"))?;
    Ok((label.to_string(), summary, oracle))
}

/// Say every failed run, write `sweep.csv` for a sweep, print the table of results; the first
/// failure (or the interruption) is the command's error.
fn finish(results: Vec<Result<RunOutcome>>, scn: &Scenario, shared: &Shared) -> Result<()> {
    let mut outcomes = Vec::new();
    let mut first_err = None;
    for r in results {
        match r {
            Ok(o) => outcomes.push(o),
            Err(e) => {
                // In a sweep, say every failed run; the first one is also the command's error.
                if !shared.single && first_err.is_some() {
                    eprintln!("error: {e:#}");
                }
                first_err.get_or_insert(e);
            }
        }
    }
    let table = experiment::results_table(&outcomes, scn.fine_moves);
    if !shared.single {
        experiment::output::write_atomic(&shared.out.join("sweep.csv"), table.as_bytes())?;
    }
    if table.lines().count() > 1 {
        print!("{table}");
    }
    match first_err {
        Some(e) => Err(e),
        None if STOP.load(Ordering::SeqCst) => bail!(
            "interrupted; the results of the trials done are in {}",
            shared.out.display()
        ),
        None => Ok(()),
    }
}
