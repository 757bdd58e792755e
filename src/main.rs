//! The `visuomotor` command: a thin shell over the library.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use visuomotor::experiment::{self, RunControl};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::{ArmModel, Joints, MotionLimits, rest_pose};
use visuomotor::safety::{SafetyChecker, SafetyConfig};
use visuomotor::scenario::{Scenario, ScenarioError};
use visuomotor::sim::{KinematicArm, RapierArm, ServoConfig};

#[derive(Parser)]
#[command(
    name = "visuomotor",
    version,
    about = "Self-organising visuo-motor control of a PUMA 562 (Walter & Schulten 1993)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum Dynamics {
    Rapier,
    Kinematic,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (the split-brain experiment) and write results as it goes.
    Run {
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
        /// Log the run to Rerun (docs/rerun.md): `spawn` (start a viewer), `connect[=ADDR]` (a
        /// viewer already running, default 127.0.0.1:9876) or `save[=PATH]` (an .rrd file,
        /// default OUT/rerun.rrd).
        #[arg(long, value_name = "MODE")]
        rerun: Option<visuomotor::viz::RerunTarget>,
        /// With --rerun: log both camera images every N trials (0: never).
        #[arg(long, value_name = "N", default_value_t = visuomotor::viz::VizConfig::default().image_every)]
        rerun_images: usize,
        /// With --rerun: log the whole network every K trials (and at the snapshot trials).
        #[arg(long, value_name = "K", default_value_t = visuomotor::viz::VizConfig::default().network_every)]
        rerun_network: usize,
    },
    /// Run the figure scenarios and write the paper's figures (PNG, SVG) and report.md.
    Figures {
        /// Output folder.
        #[arg(long, default_value = "out/figures")]
        out: PathBuf,
        /// Folder with the figure scenarios.
        #[arg(long, default_value = "scenarios")]
        scenarios: PathBuf,
        /// Run every scenario on this rig instead of the one it names.
        #[arg(long, value_enum)]
        rig: Option<Dynamics>,
        /// Override the number of trials (a quick look; the claims need 4000).
        #[arg(long)]
        trials: Option<usize>,
        /// Reuse finished runs found in OUT/runs/.
        #[arg(long)]
        reuse: bool,
    },
    /// Validate a scenario file and print it with every default filled in.
    Check { scenario: PathBuf },
    /// Move the arm from its rest pose to joint angles (degrees) and print the result as JSON.
    Pose {
        /// Joint angles J1,J2,J3 in degrees.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        joints: Vec<f64>,
        #[arg(long, value_enum, default_value = "rapier")]
        dynamics: Dynamics,
        /// URDF to load instead of the bundled assets/puma562.urdf.
        #[arg(long)]
        urdf: Option<std::path::PathBuf>,
    },
    /// Render what both cameras see with the arm at joint angles (degrees): camera0.png and
    /// camera1.png in DIR, and print the lamp's exact and detected image coordinates as JSON.
    Snapshot {
        /// Joint angles J1,J2,J3 in degrees.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        joints: Vec<f64>,
        /// Output directory (created if needed).
        #[arg(long)]
        out: std::path::PathBuf,
        /// Camera configuration (TOML, a `camera::StereoConfig`) instead of the defaults.
        #[arg(long)]
        cameras: Option<std::path::PathBuf>,
        /// Seed of the sensor noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Emulate the arm's controller: serve the hardware protocol (docs/protocol.md) from the
    /// rapier arm. Prints `listening IP:PORT` on the first line, a JSON report when it ends.
    EmulateController(EmulateArgs),
}

#[derive(clap::Args)]
struct EmulateArgs {
    /// Address to listen on (port 0 picks a free one). Loopback unless --allow-remote.
    #[arg(long)]
    listen: Option<String>,
    /// Allow listening on a non-loopback address.
    #[arg(long)]
    allow_remote: bool,
    /// TOML file with the emulator's configuration (keys of `EmulatorConfig`, `[faults]`).
    #[arg(long)]
    config: Option<std::path::PathBuf>,
    /// Tick period in ms (20 = real time).
    #[arg(long)]
    tick_ms: Option<f64>,
    /// End after this many seconds.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// End when the first session ends.
    #[arg(long)]
    once: bool,
    /// Seed of the fault-injection RNG.
    #[arg(long)]
    seed: Option<u64>,
    /// Fraction of datagrams to drop.
    #[arg(long)]
    drop_rate: Option<f64>,
    /// Delay (ms) of delayed datagrams.
    #[arg(long)]
    delay_ms: Option<f64>,
    /// Fraction of datagrams to delay.
    #[arg(long)]
    delay_rate: Option<f64>,
    /// Fraction of datagrams to deliver after the next one.
    #[arg(long)]
    reorder_rate: Option<f64>,
    /// Fraction of datagrams with flipped bits.
    #[arg(long)]
    corrupt_rate: Option<f64>,
    /// Freeze the feedback this many seconds after the hello.
    #[arg(long)]
    freeze_feedback_at: Option<f64>,
    /// Press the e-stop this many seconds after the hello.
    #[arg(long)]
    estop_at: Option<f64>,
}

fn emulate(a: EmulateArgs) -> Result<()> {
    use std::io::Write;
    use visuomotor::hardware::{Emulator, EmulatorConfig};
    let mut cfg = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            toml::from_str::<EmulatorConfig>(&text)
                .with_context(|| format!("{} is not a valid emulator configuration", p.display()))?
        }
        None => EmulatorConfig::default(),
    };
    if let Some(l) = a.listen {
        cfg.listen = l;
    }
    cfg.allow_remote |= a.allow_remote;
    cfg.once |= a.once;
    if let Some(t) = a.tick_ms {
        cfg.tick_period = t / 1e3;
    }
    if let Some(s) = a.max_seconds {
        cfg.max_seconds = s;
    }
    let f = &mut cfg.faults;
    f.seed = a.seed.unwrap_or(f.seed);
    f.drop_rate = a.drop_rate.unwrap_or(f.drop_rate);
    f.delay = a.delay_ms.map_or(f.delay, |d| d / 1e3);
    f.delay_rate = a.delay_rate.unwrap_or(f.delay_rate);
    f.reorder_rate = a.reorder_rate.unwrap_or(f.reorder_rate);
    f.corrupt_rate = a.corrupt_rate.unwrap_or(f.corrupt_rate);
    f.freeze_feedback_at = a.freeze_feedback_at.or(f.freeze_feedback_at);
    f.estop_at = a.estop_at.or(f.estop_at);
    let emu = Emulator::new(cfg)?;
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let s2 = stop.clone();
    // Ctrl-C ends the loop at the next tick; the report still prints.
    let _ = ctrlc::set_handler(move || s2.store(true, std::sync::atomic::Ordering::SeqCst));
    let mut out = std::io::stdout().lock();
    writeln!(out, "listening {}", emu.addr())?;
    out.flush()?;
    drop(out);
    let report = emu.run(&stop);
    // The listener may be gone by now (a broken pipe is no error of ours).
    let _ = writeln!(std::io::stdout(), "{}", serde_json::to_string(&report)?);
    Ok(())
}

static STOP: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(se) = e.downcast_ref::<ScenarioError>() {
                eprintln!("error: {se}");
            } else {
                eprintln!("error: {e:#}");
            }
            ExitCode::from(2)
        }
    }
}

/// A one-line progress bar on stderr (only when stderr is a terminal; else a line per 10%).
struct Progress {
    total: usize,
    label: String,
    tty: bool,
    quiet: bool,
    last: std::time::Instant,
}

impl Progress {
    fn new(total: usize, label: &str, quiet: bool) -> Self {
        use std::io::IsTerminal;
        Progress {
            total,
            label: label.to_string(),
            tty: std::io::stderr().is_terminal(),
            quiet,
            last: std::time::Instant::now(),
        }
    }
    fn update(&mut self, rec: &experiment::TrialRecord, avg: &experiment::output::Averages) {
        if self.quiet {
            return;
        }
        let t = rec.trial;
        let fmt = |x: Option<f64>| {
            x.map(|v| format!("{v:7.2}"))
                .unwrap_or_else(|| "      -".into())
        };
        let line = format!(
            "{} {:>5}/{} coarse {} mm  fine1 {} mm  failed {}",
            self.label,
            t,
            self.total,
            fmt(avg.coarse),
            fmt(avg.fine.first().copied().flatten()),
            avg.failed.values().sum::<usize>()
        );
        if self.tty {
            if self.last.elapsed().as_millis() > 100 || t == self.total {
                let width = 24;
                let done = width * t / self.total.max(1);
                eprint!(
                    "\r[{}{}] {line}",
                    "#".repeat(done),
                    " ".repeat(width - done)
                );
                self.last = std::time::Instant::now();
            }
            if t == self.total {
                eprintln!();
            }
        } else if t.is_multiple_of((self.total / 10).max(1)) || t == self.total {
            eprintln!("{line}");
        }
    }
}

fn load_scenario(
    path: &std::path::Path,
    seed: Option<u64>,
    trials: Option<usize>,
) -> Result<Scenario> {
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

/// Open the Rerun recording of one run; without a viewer (or if it cannot be reached) the run
/// goes on without one, but a file that cannot be written is an error.
fn open_viz(
    rerun: Option<&(visuomotor::viz::RerunTarget, visuomotor::viz::VizConfig)>,
    dir: &std::path::Path,
    name: &str,
    label: &str,
) -> Result<Option<visuomotor::viz::Viz>> {
    use visuomotor::viz::{self, RerunTarget, VizError};
    let Some((target, config)) = rerun else {
        return Ok(None);
    };
    match viz::open(target, dir, name, label, *config) {
        Ok(v) => {
            if let Some(f) = v.file() {
                eprintln!("rerun: saving to {}", f.display());
            }
            Ok(Some(v))
        }
        Err(e @ VizError::NoViewer) => {
            eprintln!("{e}");
            Ok(None)
        }
        Err(e) if matches!(target, RerunTarget::Save(_)) => Err(e.into()),
        Err(e) => {
            eprintln!("{e}; the run goes on without Rerun");
            Ok(None)
        }
    }
}

fn run_scenario(
    path: &std::path::Path,
    out: Option<PathBuf>,
    seed: Option<u64>,
    trials: Option<usize>,
    quiet: bool,
    rerun: Option<(visuomotor::viz::RerunTarget, visuomotor::viz::VizConfig)>,
) -> Result<()> {
    let scn = load_scenario(path, seed, trials)?;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scn.name));
    ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: finishing the current trial and writing the files (Ctrl-C again to quit at once)");
    })
    .ok();
    let runs = scn.expand(path)?;
    let single = runs.len() == 1;
    eprintln!(
        "running {} ({} run{}) into {}",
        scn.name,
        runs.len(),
        if single { "" } else { "s" },
        out.display()
    );
    let results: Vec<
        Result<(
            String,
            experiment::RunSummary,
            Option<experiment::RunSummary>,
        )>,
    > = {
        use rayon::prelude::*;
        runs.par_iter()
            .map(|(label, run)| {
                let dir = if single { out.clone() } else { out.join(label) };
                let mut progress = Progress::new(
                    run.trials,
                    if single { &run.name } else { label },
                    quiet || !single,
                );
                let mut viz = open_viz(rerun.as_ref(), &dir, &run.name, label)?;
                let mut p2 = Progress::new(run.trials, "oracle", quiet || !single);
                let mut show = experiment::OnTrial(|r: &experiment::TrialRecord, a: &_| {
                    progress.update(r, a)
                });
                let mut control = RunControl::new(&STOP).observe(&mut show);
                if let Some(v) = viz.as_mut() {
                    control = control.observe(v);
                }
                let mut show_oracle =
                    experiment::OnTrial(|r: &experiment::TrialRecord, a: &_| p2.update(r, a));
                let (summary, oracle) =
                    experiment::run_with_oracle(run, &dir, control, vec![&mut show_oracle])
                .with_context(|| {
                    format!(
                        "run {}",
                        if single {
                            run.name.as_str()
                        } else {
                            label.as_str()
                        }
                    )
                })?;
                Ok((label.clone(), summary, oracle))
            })
            .collect()
    };
    let mut outcomes = Vec::new();
    let mut first_err = None;
    for r in results {
        match r {
            Ok(o) => outcomes.push(o),
            Err(e) => {
                // In a sweep, say every failed run; the first one is also the command's error.
                if !single && first_err.is_some() {
                    eprintln!("error: {e:#}");
                }
                first_err.get_or_insert(e);
            }
        }
    }
    let table = experiment::results_table(&outcomes, scn.fine_moves);
    if !single {
        experiment::output::write_atomic(&out.join("sweep.csv"), table.as_bytes())?;
    }
    if table.lines().count() > 1 {
        print!("{table}");
    }
    match first_err {
        Some(e) => Err(e),
        None if STOP.load(Ordering::SeqCst) => bail!(
            "interrupted; the results of the trials done are in {}",
            out.display()
        ),
        None => Ok(()),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            out,
            seed,
            trials,
            quiet,
            rerun,
            rerun_images,
            rerun_network,
        } => run_scenario(
            &scenario,
            out,
            seed,
            trials,
            quiet,
            rerun.map(|t| {
                (
                    t,
                    visuomotor::viz::VizConfig {
                        image_every: rerun_images,
                        network_every: rerun_network,
                    },
                )
            }),
        ),
        Command::Figures {
            out,
            scenarios,
            rig,
            trials,
            reuse,
        } => {
            let opts = visuomotor::study::FigureOptions {
                out: out.clone(),
                scenarios,
                rig: rig.map(|r| match r {
                    Dynamics::Rapier => visuomotor::scenario::RigKind::Rapier,
                    Dynamics::Kinematic => visuomotor::scenario::RigKind::Kinematic,
                }),
                trials,
                reuse,
            };
            let t0 = std::time::Instant::now();
            let claims =
                visuomotor::study::figures(&opts, &STOP, &mut |m| eprintln!("{m}"))?;
            println!("| claim | paper | measured |\n|---|---|---|");
            for (a, b, m) in claims.rows {
                println!("| {a} | {b} | {m} |");
            }
            eprintln!(
                "figures and report.md in {} ({:.0} s)",
                out.display(),
                t0.elapsed().as_secs_f64()
            );
            Ok(())
        }
        Command::Check { scenario } => {
            let scn = load_scenario(&scenario, None, None)?;
            let runs = scn.expand(&scenario)?;
            println!("{}", scn.to_toml());
            eprintln!(
                "{}: ok ({} run{})",
                scenario.display(),
                runs.len(),
                if runs.len() == 1 { "" } else { "s" }
            );
            Ok(())
        }
        Command::Pose {
            joints,
            dynamics,
            urdf,
        } => {
            if joints.len() != 3 {
                bail!("--joints needs three angles J1,J2,J3 in degrees");
            }
            let model = match urdf {
                Some(p) => ArmModel::load(&p)?,
                None => ArmModel::puma562()?,
            };
            let target = Joints::new(
                joints[0].to_radians(),
                joints[1].to_radians(),
                joints[2].to_radians(),
            );
            let safety = SafetyChecker::new(SafetyConfig::default());
            let limits = MotionLimits::default();
            let mut rig: Box<dyn Rig> = match dynamics {
                Dynamics::Rapier => Box::new(RapierArm::new(
                    model,
                    safety,
                    limits,
                    ServoConfig::default(),
                    rest_pose(),
                )?),
                Dynamics::Kinematic => {
                    Box::new(KinematicArm::new(model, safety, limits, rest_pose())?)
                }
            };
            let report = move_to(rig.as_mut(), &target).context("the move failed")?;
            let lamp = rig.lamp_truth()?;
            let out = serde_json::json!({
                "dynamics": rig.name(),
                "joints_rad": [report.joints[0], report.joints[1], report.joints[2]],
                "lamp_m": [lamp.x, lamp.y, lamp.z],
                "move_time_s": report.duration,
                "control_cycles": report.cycles,
            });
            println!("{}", serde_json::to_string_pretty(&out)?);
            Ok(())
        }
        Command::Snapshot {
            joints,
            out,
            cameras,
            seed,
        } => snapshot(&joints, &out, cameras.as_deref(), seed),
        Command::EmulateController(args) => emulate(args),
    }
}

/// The `snapshot` command: the arm posed kinematically (no dynamics needed for a still).
fn snapshot(
    joints: &[f64],
    out: &std::path::Path,
    cameras: Option<&std::path::Path>,
    seed: u64,
) -> Result<()> {
    use rand::SeedableRng;
    use visuomotor::camera::{StereoCameras, StereoConfig};
    if joints.len() != 3 {
        bail!("--joints needs three angles J1,J2,J3 in degrees");
    }
    let config: StereoConfig = match cameras {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read camera config {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("camera config {}", p.display()))?
        }
        None => StereoConfig::default(),
    };
    let cams = StereoCameras::new(config).map_err(anyhow::Error::msg)?;
    let model = ArmModel::puma562()?;
    let q = Joints::new(
        joints[0].to_radians(),
        joints[1].to_radians(),
        joints[2].to_radians(),
    );
    model.check_limits(&q).map_err(anyhow::Error::msg)?;
    let lamp = model.lamp_position(&q);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let snap = cams
        .snapshot(&model, &q, &lamp, out, &mut rng)
        .with_context(|| format!("cannot write snapshot to {}", out.display()))?;
    println!("{}", serde_json::to_string_pretty(&snap)?);
    Ok(())
}
