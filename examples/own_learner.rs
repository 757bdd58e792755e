//! A learner of one's own, run through the same split-brain loop (section III-C) as the neural
//! gas, and compared with it.
//!
//! ```text
//! cargo run --release --example own_learner -- [SCENARIO] [--trials N] [--out DIR]
//! ```
//!
//! `SCENARIO` defaults to `scenarios/fig7-neural-gas.toml`; the rig is forced to `kinematic`
//! (exact forward kinematics, instantaneous moves), `--trials` overrides the scenario's trial
//! count (its events stay where they are), `--out` is the folder of the two runs (default
//! `out/own_learner`, with `nearest_table/` and `neural_gas/`, or `extended_som/` for a scenario
//! of the SOM; each holds the usual `trials.csv`, `summary.json`, `learner_state.json`). A sweep
//! in the scenario is ignored.
//!
//! The learner is the built-in nearest-neighbour table of local linear maps
//! ([`learn::NearestTable`], `algorithm = "nearest_table"`; it was this example's own learner,
//! written against the public API, and gives the same trials): `N` units `(w, θ, A)` as in (1),
//! placed at the first `N` targets it learns from and fixed there; the nearest unit (11) alone
//! answers and learns (9), (5), (10), (4) at the rate `ε'` of the scenario's learner. It is
//! handed to the run as a learner of one's own would be, through `LearnerPolicy`; a learner
//! written from scratch implements [`learn::Learner`] (its documentation says how) the same way.
//!
//! Then the scenario's own learner (the neural gas) runs on the same scenario (the same seeds of
//! the target draws and the camera noise), and a table compares the final moving averages of the
//! coarse and fine errors (mm, from the two `summary.json`) and the failed trials. Without
//! cooperation each unit learns only from the targets that fall into its own cell: the
//! difference is what the "winner takes most" scheme of section II-A and the averaged output of
//! section II-B add.
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use visuomotor::experiment::{self, LearnerPolicy, Run, RunSummary, Stream};
use visuomotor::learn::{self, LearnerConfig, LearnerState, NearestTable, NearestTableConfig};
use visuomotor::scenario::{RigKind, Scenario};

struct Args {
    scenario: PathBuf,
    trials: Option<usize>,
    out: PathBuf,
}

fn args() -> Result<Args> {
    let mut a = Args {
        scenario: PathBuf::from("scenarios/fig7-neural-gas.toml"),
        trials: None,
        out: PathBuf::from("out/own_learner"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(s) = it.next() {
        let mut value = |name: &str| it.next().with_context(|| format!("{name} needs a value"));
        match s.as_str() {
            "--trials" => a.trials = Some(value("--trials")?.parse().context("--trials")?),
            "--out" => a.out = PathBuf::from(value("--out")?),
            flag if flag.starts_with("--") => bail!("unknown option {flag}"),
            path => a.scenario = PathBuf::from(path),
        }
    }
    Ok(a)
}

fn read_summary(dir: &Path) -> Result<RunSummary> {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    serde_json::from_str(&text).with_context(|| path.display().to_string())
}

/// The comparison table: one row per run, the final moving averages (mm) and the failures.
fn print_table(rows: &[(&str, RunSummary)], fine_moves: usize) {
    let mut head = format!(
        "{:<14} {:>7} {:>6} {:>7} {:>10}",
        "learner", "trials", "ok", "failed", "coarse_mm"
    );
    for n in 1..=fine_moves {
        head += &format!(" {:>9}", format!("fine{n}_mm"));
    }
    println!("{head}");
    for (name, s) in rows {
        let mm = |key: &str| match s.final_error_mm.get(key).copied().flatten() {
            Some(v) => format!("{v:.2}"),
            None => "-".into(),
        };
        let failed: usize = s.failed.values().sum();
        let mut row = format!(
            "{name:<14} {:>7} {:>6} {failed:>7} {:>10}",
            s.trials_done,
            s.ok_trials,
            mm("coarse")
        );
        for n in 1..=fine_moves {
            row += &format!(" {:>9}", mm(&format!("fine{n}")));
        }
        println!("{row}");
    }
    for (name, s) in rows {
        for (reason, count) in &s.failed {
            println!("  {name}: {count} x {reason}");
        }
    }
}

fn main() -> Result<()> {
    let a = args()?;
    let mut scn = Scenario::load(&a.scenario)?;
    scn.rig = RigKind::Kinematic;
    scn.sweep = None;
    if let Some(trials) = a.trials {
        scn.trials = trials;
    }
    // The defaults that derive from the scenario (the initial boxes from the cameras and the
    // sampler), as a run fills them in for the built-in learners.
    let scn = scn.resolve();
    let seed = experiment::stream_seed(scn.seed, Stream::Learner);

    // The learner of one's own, through the same loop as the built-in ones.
    let table_dir = a.out.join("nearest_table");
    let table = NearestTable::new(NearestTableConfig::of_learner(&scn.learner.config), seed)?;
    let mut policy = LearnerPolicy::named(Box::new(table), "nearest_table");
    eprintln!(
        "nearest table: {} trials into {}",
        scn.trials,
        table_dir.display()
    );
    Run::new(&scn)
        .out(&table_dir)
        .policy(&mut policy)
        .oracle(false)
        .start()?;
    // Its learner_state.json restores it, and it saves the same state again.
    let path = table_dir.join("learner_state.json");
    let text = std::fs::read_to_string(&path).with_context(|| path.display().to_string())?;
    let state = LearnerState::from_json(&text)?;
    if learn::from_state(state.clone())?.save_state() != state {
        bail!(
            "{}: the restored table saves a different state",
            path.display()
        );
    }

    // The scenario's own learner (the neural gas of Fig. 7 by default), same scenario and seed.
    let (name, folder) = match scn.learner.config {
        LearnerConfig::NeuralGas(_) => ("neural gas", "neural_gas"),
        LearnerConfig::ExtendedSom(_) => ("extended SOM", "extended_som"),
        LearnerConfig::NearestTable(_) => ("nearest table (the scenario's)", "scenario_table"),
    };
    let ng_dir = a.out.join(folder);
    eprintln!("{name}: {} trials into {}", scn.trials, ng_dir.display());
    Run::new(&scn).out(&ng_dir).oracle(false).start()?;

    println!(
        "{} on the kinematic rig, {} trials, seed {}:",
        scn.name, scn.trials, scn.seed
    );
    let rows = [
        ("nearest table", read_summary(&table_dir)?),
        (name, read_summary(&ng_dir)?),
    ];
    print_table(&rows, scn.fine_moves);
    Ok(())
}
