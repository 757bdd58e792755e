//! Side by side on the kinematic PUMA, through the experiment loop: a [`Policy`] of our own
//! drives the arm with the library learner's moves and hands the reference the same data.

use super::compare::{Pair, library_config};
use super::model::{Kind, Params, Sched, Scheme};
use crate::common;
use nalgebra::Vector4;
use visuomotor::experiment::{
    self, FirstLook, Learned, Next, Policy, PolicyError, Run, RunSummary, Stream, Truth,
};
use visuomotor::learn::{JacobianUpdate, Learner, LearnerConfig, TrialData};
use visuomotor::robot::Joints;
use visuomotor::scenario::Scenario;

/// The library learner and the reference as one policy: the arm follows the library's moves;
/// every move is compared with the reference's, and every unit after every learning step.
struct SideBySide(Pair);

impl Policy for SideBySide {
    fn name(&self) -> &str {
        "side_by_side"
    }
    fn learns(&self) -> bool {
        true
    }
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: Option<&FirstLook>,
        _: &Truth,
    ) -> Result<Joints, PolicyError> {
        Ok(self.0.coarse(u_target)?)
    }
    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &Truth,
    ) -> Result<Next, PolicyError> {
        Ok(Next::Move(self.0.fine(theta_prev, v_prev)?))
    }
    fn learn(&mut self, trial: &TrialData) -> Result<Option<Learned>, PolicyError> {
        let o = self.0.learn(trial)?;
        Ok(Some(Learned {
            dv_px: Some(o.dv_norm),
            jacobian_skipped: matches!(o.jacobian, JacobianUpdate::SkippedSmallDv),
        }))
    }
    fn abandon(&mut self) {
        self.0.abandon();
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.0.lib.as_ref())
    }
}

/// The sampler's default joint ranges (rad), the box the outputs start in.
fn joint_box() -> ([f64; 3], [f64; 3]) {
    let r = |d: f64| d.to_radians();
    (
        [r(-50.0), r(-40.0), r(-225.0)],
        [r(50.0), r(100.0), r(-95.0)],
    )
}

/// PUMA versions of the cases: the schedules' shapes of the synthetic ones (all distinct),
/// `t_max` 1500, the cameras' 560 × 480 images and the sampler's joint box for the start, the
/// `min_dv_px` raised to 1.5 pixel so that (9) is skipped in some trials (with the paper's 0.5
/// pixel it never was in these runs).
pub fn puma(kind: Kind, scheme: Scheme) -> Params {
    let input_box = ([0.0; 4], [560.0, 480.0, 560.0, 480.0]);
    let mut p = match kind {
        Kind::NeuralGas { .. } => {
            super::synthetic::neural_gas(scheme, Sched::until(25.0, 1.2, 1000), input_box)
        }
        Kind::Som { .. } => super::synthetic::som(scheme, Sched::until(2.0, 0.5, 1000), input_box),
    };
    p.kind = kind;
    p.output_box = joint_box();
    p.jacobian = 2.7 * std::f64::consts::PI / 10_800.0;
    p.min_dv_px = 1.5;
    p
}

fn toml_sched(name: &str, s: &Sched) -> String {
    match s.until {
        Some(t) => format!(
            "{name} = {{ initial = {:?}, final = {:?}, until = {t} }}\n",
            s.initial, s.fin
        ),
        None => format!(
            "{name} = {{ initial = {:?}, final = {:?} }}\n",
            s.initial, s.fin
        ),
    }
}

/// The scenario text: the kinematic rig, `fine_moves` fine moves, the learner of `p` (its
/// `cutoff` and Fig. 9's scaling), and a +100 mm elongation of the tool segment before trial `elongate_at`.
fn scenario_text(
    p: &Params,
    seed: u64,
    trials: usize,
    fine_moves: usize,
    elongate_at: usize,
) -> String {
    let (widths, algorithm) = match p.kind {
        Kind::NeuralGas { units } => (
            ["lambda", "lambda_prime", "lambda_mix"],
            format!("algorithm = \"neural_gas\"\nunits = {units}\n"),
        ),
        Kind::Som { lattice } => (
            ["sigma", "sigma_prime", "sigma_mix"],
            format!("algorithm = \"extended_som\"\nlattice = {lattice:?}\n"),
        ),
    };
    let scheme = match p.scheme {
        Scheme::Collective => "collective",
        Scheme::Tight => "tight_cooperation",
    };
    let mut s = format!(
        "seed = {seed}\ntrials = {trials}\nfine_moves = {fine_moves}\nrig = \"kinematic\"\n\
         oracle = false\n\n[learner]\n{algorithm}output_learning = \"{scheme}\"\n\
         t_max = {}\nmin_dv_px = {:?}\ncutoff = {:?}\n",
        p.t_max, p.min_dv_px, p.cutoff
    );
    if p.scale_lambda_with_n {
        s += &format!(
            "scale_lambda_with_n = true\nscale_lambda_final = {}\n",
            p.scale_final
        );
    }
    s += &toml_sched("eps", &p.eps);
    s += &toml_sched("eps_prime", &p.eps_prime);
    s += &toml_sched(widths[0], &p.width);
    s += &toml_sched(widths[1], &p.width_prime);
    s += &toml_sched(widths[2], &p.width_mix);
    s += &format!(
        "init = {{ input_min = {:?}, input_max = {:?}, output_min = {:?}, output_max = {:?}, \
         jacobian = {:?} }}\n",
        p.input_box.0, p.input_box.1, p.output_box.0, p.output_box.1, p.jacobian
    );
    s += &format!(
        "\n[[events]]\nkind = \"segment\"\nat_trial = {elongate_at}\nsegment = \"tool\"\n\
         delta_mm = 100.0\n"
    );
    s
}

/// Runs the scenario of `p` through `experiment::Run` with the side-by-side policy; the
/// library learner is built as `experiment::Run` builds its default learner (the scenario's resolved
/// configuration, the learner stream's seed), and its configuration must be the one the
/// reference was given.
pub fn run(
    name: &str,
    p: Params,
    seed: u64,
    trials: usize,
    fine_moves: usize,
) -> (Pair, RunSummary) {
    let text = scenario_text(&p, seed, trials, fine_moves, trials / 2 + 1);
    let scn = Scenario::from_str_at(&text, std::path::Path::new("reference.toml"))
        .unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
    let scn = scn.resolve();
    let config: LearnerConfig = scn.learner.config.clone();
    assert_eq!(config, library_config(&p), "{name}: the scenario's learner");
    let learner_seed = experiment::stream_seed(seed, Stream::Learner);
    let mut policy = SideBySide(Pair::new(name, p, &config, learner_seed));
    let out = common::fresh_path("visuomotor-reference", name);
    let summary = Run::new(&scn)
        .out(&out)
        .policy(&mut policy)
        .oracle(false)
        .start()
        .unwrap()
        .summary;
    let _ = std::fs::remove_dir_all(&out);
    let pair = policy.0;
    eprintln!(
        "{name}: {} trials, {} learning steps ({} skipped (9)), largest relative deviations: {}",
        summary.trials_done, pair.learned, pair.skipped, pair.dev
    );
    (pair, summary)
}

/// A run that must agree, learn in most of its trials, compare as many steps as it learned, take
/// both branches of the `min_dv_px` test of (9) and go through the elongation.
pub fn agrees(name: &str, p: Params, seed: u64, trials: usize, fine_moves: usize) {
    let (pair, summary) = run(name, p, seed, trials, fine_moves);
    assert_eq!(summary.trials_done, trials);
    assert_eq!(summary.events.len(), 1, "{name}: the elongation");
    assert!(
        pair.skipped > 0 && pair.skipped < pair.learned,
        "{name}: (9) skipped in {} of {} steps: both branches must be exercised",
        pair.skipped,
        pair.learned
    );
    assert_eq!(
        pair.learned, summary.learning_steps,
        "{name}: steps compared"
    );
    assert!(
        pair.learned * 10 >= trials * 8,
        "{name}: only {} of {trials} trials learned",
        pair.learned
    );
}
