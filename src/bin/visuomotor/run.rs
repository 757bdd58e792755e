//! `visuomotor run`: run a scenario (one run, or the points of a sweep in parallel), each with
//! its progress display, its Rerun recording if asked for, and its oracle pass if the scenario
//! asks for one; then print (and for a sweep write) the table of results. `--point K` runs one
//! point of a sweep (what a Slurm array task does), `--slurm` submits the sweep to Slurm
//! (`slurm.rs`); `collect.rs` builds a sweep's `sweep.csv` from its points' folders.

use crate::collect::{self, PointStatus};
use crate::interrupt::{self, STOP};
use crate::progress::{Display, TrialProgress};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use visuomotor::experiment::{self, RunControl, RunOutcome};
use visuomotor::scenario::{self, Scenario, ScenarioError, SweepPlan};
use visuomotor::viz::{RerunTarget, VizConfig};

#[derive(clap::Args)]
pub struct RunArgs {
    /// The scenario file (TOML), e.g. scenarios/fig7-neural-gas.toml.
    #[arg(required_unless_present = "resume")]
    scenario: Option<PathBuf>,
    /// Go on with the run in OUT from its last checkpoint (OUT/checkpoint.json, which holds
    /// the scenario), and its oracle pass; in a sweep's folder, with every point that has a
    /// checkpoint (then sweep.csv). At most `checkpoint_every` trials are run again; a run
    /// that had finished is left as it is.
    #[arg(
        long,
        value_name = "OUT",
        conflicts_with_all = ["scenario", "out", "seed", "trials", "point", "slurm", "dry_run"]
    )]
    resume: Option<PathBuf>,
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
    pub quiet: bool,
    /// For rig = "hardware": connect, check the rest pose and every planned set-target pose
    /// against the safety zones and the controller's limits, and move nothing. With --slurm:
    /// write the job scripts (OUT/slurm/) and submit nothing.
    #[arg(long)]
    dry_run: bool,
    /// Run only point K of the sweep (0-based, the order of OUT/sweep-plan.json) into its
    /// sub-folder of OUT, as a Slurm array task does (docs/cluster.md).
    #[arg(long, value_name = "K", conflicts_with = "slurm")]
    point: Option<usize>,
    #[command(flatten)]
    slurm: crate::slurm::SlurmArgs,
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
pub(crate) struct Shared<'a> {
    /// The scenario is one run (no sweep): it goes straight into `out`.
    pub single: bool,
    pub out: &'a Path,
    pub rerun: Option<(RerunTarget, VizConfig)>,
    pub display: Display,
    /// A run whose folder holds a checkpoint of its scenario goes on from it (`--resume`,
    /// `--point K`); otherwise every run starts afresh.
    pub resume: bool,
}

pub fn run(args: RunArgs) -> Result<()> {
    if let Some(dir) = &args.resume {
        return crate::resume::run(dir, &args);
    }
    let path = args
        .scenario
        .as_deref()
        .expect("clap requires SCENARIO without --resume");
    let scn = load_scenario(path, args.seed, args.trials)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scn.name));
    if args.slurm.slurm {
        return submit_slurm(&args, &scn, &out);
    }
    if args.dry_run {
        return crate::dry_run::run(&scn, path);
    }
    let display = Display::new(args.quiet);
    interrupt::install(&display);
    let (plan, scenarios) = scn.sweep_plan(path)?;
    let runs: Vec<(String, Scenario)> = plan
        .points
        .iter()
        .map(|p| p.label.clone())
        .zip(scenarios)
        .collect();
    if let Some(k) = args.point {
        return run_point(k, &plan, &runs, &args, &out, display);
    }
    check_fits(path, &runs, None)?;
    // A `[sweep]` of one point is a sweep too (its sub-folder, sweep.csv), as on Slurm.
    let single = !plan.is_sweep();
    if !single {
        plan.write(&out)?;
    }
    eprintln!(
        "running {} ({} run{}) into {}",
        scn.name,
        runs.len(),
        if runs.len() == 1 { "" } else { "s" },
        out.display()
    );
    let shared = Shared {
        single,
        out: &out,
        rerun: rerun_of(&args),
        display: if single { display } else { display.for_sweep() },
        resume: false,
    };
    let results = run_all(&runs, &shared);
    finish(results, &scn, &plan, &shared)
}

/// `--slurm`: the job scripts for the sweep's points, submitted unless `--dry-run`.
fn submit_slurm(args: &RunArgs, scn: &Scenario, out: &Path) -> Result<()> {
    if args.rerun.is_some() {
        bail!("--rerun is not passed on to the Slurm tasks: run a point with --point K --rerun");
    }
    // Each point is checked here (an unknown key, a bad value); whether it fits in memory is
    // checked by its task, on the node that runs it.
    let path = args
        .scenario
        .as_deref()
        .expect("clap requires SCENARIO with --slurm");
    let (plan, _) = scn.sweep_plan(path)?;
    let scenario = path
        .canonicalize()
        .with_context(|| format!("{}", path.display()))?;
    let out = if out.is_absolute() {
        out.to_path_buf()
    } else {
        std::env::current_dir()?.join(out)
    };
    let job = crate::slurm::Job {
        scenario: &scenario,
        out: &out,
        seed: args.seed,
        trials: args.trials,
        plan: &plan,
    };
    crate::slurm::submit(&job, &args.slurm, args.dry_run)
}

/// `--point K`: run point K of the sweep into its sub-folder of `out` (the files a local sweep
/// writes there, `point.json` included), after checking that `OUT/sweep-plan.json`, if there
/// is one, is this sweep's (else writing it).
fn run_point(
    k: usize,
    plan: &SweepPlan,
    runs: &[(String, Scenario)],
    args: &RunArgs,
    out: &Path,
    display: Display,
) -> Result<()> {
    if !plan.is_sweep() {
        bail!("--point runs one point of a [sweep], and this scenario has none");
    }
    let Some(point) = plan.points.get(k) else {
        bail!(
            "--point {k}: the sweep has {} points (0..={})",
            plan.points.len(),
            plan.points.len() - 1
        );
    };
    match SweepPlan::read(out) {
        Ok(written) if written != *plan => bail!(
            "{} is the plan of another sweep (was the scenario changed since it was written?); \
             nothing run",
            SweepPlan::path_in(out).display()
        ),
        Ok(_) => {}
        Err(_) => plan.write(out)?,
    }
    let (label, run) = &runs[k];
    let status = |status: &str, error: Option<String>| PointStatus {
        index: k,
        label: point.label.clone(),
        status: status.into(),
        error,
    };
    let dir = out.join(label);
    // Each task checks that its point fits the memory of the machine that runs it.
    let path = args
        .scenario
        .as_deref()
        .expect("clap requires SCENARIO with --point");
    if let Err(e) = check_fits(path, std::slice::from_ref(&runs[k]), Some(1)) {
        status("failed", Some(format!("{e:#}"))).write(&dir)?;
        return Err(e);
    }
    eprintln!(
        "running point {k} of {} ({label}) into {}",
        plan.points.len(),
        dir.display()
    );
    // A requeued Slurm task (or the same command again) goes on from the point's checkpoint.
    let shared = Shared {
        single: false,
        out,
        rerun: rerun_of(args),
        display,
        resume: true,
    };
    let mut progress = shared.display.bar(label, label.len(), run.trials);
    let result = run_one(label, run, &shared, &mut progress);
    point_status(k, label, &result).write(&dir)?;
    let (_, summary, oracle) = result?;
    let row = visuomotor::experiment::SweepRow {
        label,
        values: &point.values,
        fine_moves: point.fine_moves,
        summary: &summary,
        oracle: oracle.as_ref(),
    };
    print!("{}", experiment::sweep_table(&plan.keys, &[row]));
    if summary.interrupted {
        bail!(
            "interrupted; the results of the trials done are in {}",
            dir.display()
        );
    }
    Ok(())
}

/// How a point's run ended, for its `point.json`.
pub(crate) fn point_status(index: usize, label: &str, r: &Result<RunOutcome>) -> PointStatus {
    let (status, error) = match r {
        Ok((_, s, _)) if s.interrupted => (
            "interrupted",
            Some("interrupted (Ctrl-C or SIGTERM)".into()),
        ),
        Ok(_) => ("done", None),
        Err(e) => ("failed", Some(format!("{e:#}"))),
    };
    PointStatus {
        index,
        label: label.to_string(),
        status: status.into(),
        error,
    }
}

/// The `--rerun` target and settings of the command line.
pub(crate) fn rerun_of(args: &RunArgs) -> Option<(RerunTarget, VizConfig)> {
    args.rerun.clone().map(|t| {
        (
            t,
            VizConfig {
                image_every: args.rerun_images,
                network_every: args.rerun_network,
            },
        )
    })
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
/// of a sweep go in parallel (one per core), so each must fit that many times (or `at_once`).
fn check_fits(path: &Path, runs: &[(String, Scenario)], at_once: Option<usize>) -> Result<()> {
    let at_once = at_once.unwrap_or_else(|| crate::memory::at_once(runs.len()));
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
pub(crate) fn run_all(runs: &[(String, Scenario)], shared: &Shared) -> Vec<Result<RunOutcome>> {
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
pub(crate) fn run_one(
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
    let from = if shared.resume {
        experiment::checkpoint_trial(&dir, run).with_context(|| format!("resume {name}"))?
    } else {
        None
    };
    if shared.resume && from.is_none() && dir.join(experiment::CHECKPOINT_FILE).exists() {
        shared.display.message(&format!(
            "{name}: {} is of another scenario; starting afresh",
            dir.join(experiment::CHECKPOINT_FILE).display()
        ));
    }
    let (summary, oracle) = if let Some((t, finished)) = from {
        if !finished {
            shared.display.message(&format!(
                "{name}: resuming from trial {} (its checkpoint after trial {t})",
                t + 1
            ));
        }
        let r = experiment::resume_with_oracle(run, &dir, control, vec![&mut oracle_progress])
            .with_context(|| format!("resume {name} from {}", dir.display()))?;
        shared.display.message(&resumed_text(name, &r));
        (r.summary, r.oracle)
    } else {
        experiment::run_with_oracle(run, &dir, control, vec![&mut oracle_progress])
            .with_context(|| format!("run {name}"))?
    };
    Ok((label.to_string(), summary, oracle))
}

/// What a resumption did, in a line.
fn resumed_text(name: &str, r: &experiment::Resumed) -> String {
    if r.already_finished {
        return format!(
            "{name}: already finished ({} of {} trials); nothing run, nothing changed",
            r.summary.trials_done, r.summary.trials_planned
        );
    }
    let oracle = match (r.oracle.as_ref(), r.from.1) {
        (None, _) => String::new(),
        (Some(_), Some(t)) => format!("; its oracle pass went on from trial {}", t + 1),
        (Some(_), None) => "; its oracle pass ran from its start".into(),
    };
    format!(
        "{name}: resumed run ended at trial {} of {}{oracle}",
        r.summary.trials_done, r.summary.trials_planned
    )
}

/// Say every failed run, write each point's `point.json` and `sweep.csv` for a sweep (from the
/// points' folders, as `visuomotor collect` does), print the table of results; the first
/// failure (or the interruption) is the command's error.
fn finish(
    results: Vec<Result<RunOutcome>>,
    scn: &Scenario,
    plan: &SweepPlan,
    shared: &Shared,
) -> Result<()> {
    let mut outcomes = Vec::new();
    let mut first_err = None;
    if !shared.single {
        for (p, r) in plan.points.iter().zip(&results) {
            point_status(p.index, &p.label, r).write(&shared.out.join(&p.label))?;
        }
    }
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
    let table = if shared.single {
        experiment::results_table(&outcomes, scn.fine_moves)
    } else {
        let gathered = collect::gather(shared.out, plan);
        collect::write_table(shared.out, &gathered)?;
        gathered.table
    };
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
