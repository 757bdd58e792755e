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
//! The learner is [`NearestTable`], a plain nearest-neighbour table of local linear maps: `N`
//! units `(w, θ, A)` as in (1), placed at the first `N` targets it learns from and fixed there.
//! The unit whose `w` is nearest to the target (11) alone answers, `θ0_out = θ + A (u - w)` for
//! the coarse move and `θn = θ(n-1) + A (u - vn)` for the fine moves (16)-(18) with the winner's
//! weight 1, and alone learns: Widrow-Hoff on `A` (9) with (5), then `θ` by (10) with (4), at
//! the rate `ε'` of the scenario's learner. No neighbourhood cooperation, no `w` learning. It
//! implements [`learn::Learner`] with the public API only (`Recall::begin`, `push_ranked`,
//! `set_output`, `check_finite`, `check_recall`, `check_trial`), keeps the trait's invariants
//! (typed errors before any change, finite outputs, `steps()`, stale recalls, seeded draws) and
//! describes itself in `learner_state.json` as the neural gas it equals (to rounding) once all
//! units are placed (`ε = 0`, `λ = λ' = λ_mix = 0`); [`NearestTable::from_state`] restores it.
//!
//! Then the scenario's own learner (the neural gas) runs on the same scenario (the same seeds of
//! the target draws and the camera noise), and a table compares the final moving averages of the
//! coarse and fine errors (mm, from the two `summary.json`) and the failed trials. Without
//! cooperation each unit learns only from the targets that fall into its own cell: the
//! difference is what the "winner takes most" scheme of section II-A and the averaged output of
//! section II-B add.
use anyhow::{Context, Result, bail};
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use visuomotor::experiment::{self, LearnerPolicy, Run, RunSummary, Stream};
use visuomotor::learn::{
    self, JacobianUpdate, LearnError, LearnOutcome, Learner, LearnerConfig, LearnerState,
    NeuralGasConfig, Recall, STATE_FORMAT_OLDEST, STATE_FORMAT_VERSION, Schedule, StepParams,
    TrialData, Unit, UnitRecord,
};
use visuomotor::scenario::{RigKind, Scenario};

/// A nearest-neighbour table of `N` local linear maps (see the file's documentation).
#[derive(Debug, Clone)]
pub struct NearestTable {
    /// `N`, `t_max`, `ε'`, `min_dv_px` and the initial ranges; `ε` and the widths are 0 (the
    /// neural gas this table equals once every unit is placed).
    config: NeuralGasConfig,
    seed: u64,
    /// `t`, learning steps performed; units `0..min(t, N)` are placed.
    steps: u64,
    units: Vec<Unit>,
}

impl NearestTable {
    /// A table with the size, `t_max`, `ε'` schedule, `min_dv_px` and initial ranges of the
    /// scenario's learner. Every unit is drawn at once from a `ChaCha8Rng` seeded with `seed`
    /// (uniform in `init`, unit by unit: `w`, `θ`, `A` row-major, as the built-in learners), so
    /// that nothing random happens later and the state is complete. Unit 0's `θ` and `A` give the
    /// first answer; the other units' draws are overwritten when they are placed.
    pub fn new(learner: &LearnerConfig, seed: u64) -> Result<Self, LearnError> {
        let (eps_prime, min_dv_px) = match learner {
            LearnerConfig::NeuralGas(c) => (c.eps_prime, c.min_dv_px),
            LearnerConfig::ExtendedSom(c) => (c.eps_prime, c.min_dv_px),
        };
        let config = NeuralGasConfig {
            units: learner.units(),
            t_max: learner.t_max(),
            eps: Schedule::constant(0.0),
            eps_prime,
            lambda: Schedule::constant(0.0),
            lambda_prime: Schedule::constant(0.0),
            lambda_mix: Schedule::constant(0.0),
            init: learner.init().clone(),
            min_dv_px,
            ..NeuralGasConfig::default()
        };
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let units = (0..config.units)
            .map(|_| Unit::random(&config.init, &mut rng))
            .collect();
        Ok(NearestTable {
            config,
            seed,
            steps: 0,
            units,
        })
    }

    /// The table saved by [`Learner::save_state`]: it continues bit-identically.
    pub fn from_state(state: &LearnerState) -> Result<Self, LearnError> {
        if !(STATE_FORMAT_OLDEST..=STATE_FORMAT_VERSION).contains(&state.format_version) {
            return Err(LearnError::FormatVersion {
                found: state.format_version,
                expected: STATE_FORMAT_VERSION,
            });
        }
        let LearnerConfig::NeuralGas(config) = &state.config else {
            return Err(LearnError::InvalidState {
                field: "config".into(),
                reason: "a nearest table is saved as a neural gas".into(),
            });
        };
        config.validate()?;
        if state.units.len() != config.units {
            return Err(LearnError::InvalidState {
                field: "units".into(),
                reason: format!(
                    "{} units, the configuration has {}",
                    state.units.len(),
                    config.units
                ),
            });
        }
        let units = state.units.iter().map(Unit::from).collect::<Vec<_>>();
        for (i, u) in units.iter().enumerate() {
            let all = u.w.iter().chain(u.theta.iter()).chain(u.a.iter());
            if let Some(v) = all.copied().find(|v| !v.is_finite()) {
                return Err(LearnError::InvalidState {
                    field: format!("units[{i}]"),
                    reason: format!("non-finite value {v}"),
                });
            }
        }
        Ok(NearestTable {
            config: config.clone(),
            seed: state.seed,
            steps: state.steps,
            units,
        })
    }

    /// Number of units placed at a target so far: one per learning step until all `N` are.
    fn placed(&self) -> usize {
        usize::try_from(self.steps).map_or(self.units.len(), |t| t.min(self.units.len()))
    }

    /// Eq. (11) over the placed units: the one whose `w` is nearest to `u` (ties: lower index).
    fn nearest(&self, u: &Vector4<f64>) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, unit) in self.units[..self.placed()].iter().enumerate() {
            let d2 = (unit.w - u).norm_squared();
            if d2 < best.1 {
                best = (i, d2);
            }
        }
        best.0
    }
}

impl Learner for NearestTable {
    /// The nearest placed unit answers alone: `θ0_out = θ + A (u - w)` (1), `Ā = A`, `s = 1`.
    /// Before any unit is placed, unit 0 answers as if it sat at the target: `θ0_out = θ_0`.
    fn recall_into(&self, u_target: &Vector4<f64>, recall: &mut Recall) -> Result<(), LearnError> {
        learn::check_finite("u_target", u_target.as_slice())?;
        recall.begin(self.steps, self.units.len(), u_target, self.params());
        if self.placed() == 0 {
            let unit = &self.units[0];
            recall.push_ranked(0);
            recall.set_output(unit.theta, unit.a, 1.0);
        } else {
            let winner = self.nearest(u_target);
            let unit = &self.units[winner];
            recall.push_ranked(winner);
            recall.set_output(unit.output(u_target), unit.a, 1.0);
        }
        Ok(())
    }

    // `coarse` and `fine` are the trait's defaults: the recall's `θ0_out`, and (18) with `Ā = A`.

    /// While fewer than `N` units are placed, the next one is placed at the target with the map
    /// that answered (`θ = θ0_out`, `A = Ā`) and learns; afterwards the winner learns. The
    /// learning unit: (9) `ΔA = ‖Δv‖⁻² (Δθ - A Δv) Δvᵀ` and (5) `A += ε' ΔA` when
    /// `‖Δv‖ >= min_dv_px`; then (10) `Δθ = θ0_out - θ - A (v0 - w)` with the updated `A` and
    /// (4) `θ += ε' Δθ`.
    fn learn(&mut self, recall: &Recall, trial: &TrialData) -> Result<LearnOutcome, LearnError> {
        learn::check_recall(recall, self.steps, self.units.len())?;
        learn::check_trial(trial)?;
        let params = *recall.params();
        let placed = self.placed();
        let (index, input_updates) = if placed < self.units.len() {
            self.units[placed] = Unit {
                w: *recall.u_target(),
                theta: *recall.coarse_output(),
                a: *recall.averaged_jacobian(),
            };
            (placed, 1)
        } else {
            (recall.winner(), 0)
        };
        // (8)
        let dv = trial.v1 - trial.v0;
        let dtheta = trial.theta1 - trial.theta0;
        let dv_norm = dv.norm();
        let update_a = dv_norm >= self.config.min_dv_px;
        let eps_prime = params.eps_prime;
        let unit = &mut self.units[index];
        if update_a {
            let delta_a = (dtheta - unit.a * dv) * dv.transpose() / dv.norm_squared();
            unit.a += delta_a * eps_prime;
        }
        let delta_theta = trial.theta0 - unit.theta - unit.a * (trial.v0 - unit.w);
        unit.theta += delta_theta * eps_prime;
        let outcome = LearnOutcome {
            step: self.steps,
            params,
            winner: recall.winner(),
            dv_norm,
            jacobian: if update_a {
                JacobianUpdate::Applied
            } else {
                JacobianUpdate::SkippedSmallDv
            },
            input_updates,
            output_updates: 1,
        };
        self.steps += 1;
        Ok(outcome)
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn unit_count(&self) -> usize {
        self.units.len()
    }

    fn unit(&self, index: usize) -> Option<Unit> {
        self.units.get(index).copied()
    }

    /// Every unit's `w`, placed or not (the unplaced ones are still their initial draws).
    fn reference_vectors(&self) -> Vec<Vector4<f64>> {
        self.units.iter().map(|u| u.w).collect()
    }

    fn lattice_edges(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    fn params(&self) -> StepParams {
        self.config.params_at(self.steps)
    }

    fn config(&self) -> LearnerConfig {
        LearnerConfig::NeuralGas(self.config.clone())
    }

    fn save_state(&self) -> LearnerState {
        LearnerState {
            format_version: STATE_FORMAT_VERSION,
            config: self.config(),
            seed: self.seed,
            steps: self.steps,
            units: self.units.iter().map(UnitRecord::from).collect(),
        }
    }

    fn clone_box(&self) -> Box<dyn Learner> {
        Box::new(self.clone())
    }
}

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
    let table = NearestTable::new(&scn.learner.config, seed)?;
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
    if NearestTable::from_state(&state)?.save_state() != state {
        bail!(
            "{}: the restored table saves a different state",
            path.display()
        );
    }

    // The scenario's own learner (the neural gas of Fig. 7 by default), same scenario and seed.
    let (name, folder) = match scn.learner.config {
        LearnerConfig::NeuralGas(_) => ("neural gas", "neural_gas"),
        LearnerConfig::ExtendedSom(_) => ("extended SOM", "extended_som"),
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
