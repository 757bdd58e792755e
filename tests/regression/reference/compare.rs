//! The library learner and the reference side by side: both get the same calls with the same
//! data; every output and, after every learning step, every unit's `w`, `θ`, `A` are compared.

use super::model::{Kind, Params, RefRecall, RefUnit, Reference, Sched, Scheme};
use nalgebra::{Vector3, Vector4};
use visuomotor::learn::{
    self, ExtendedSomConfig, InitRanges, JacobianUpdate, LearnError, LearnOutcome, Learner,
    LearnerConfig, LearnerState, NeuralGasConfig, OutputLearning, Recall, Schedule, TrialData,
};

/// Agreement required of every compared value: `|a - b| <= TOL · max(floor, |a|, |b|) + B`,
/// where `B` is the truncation bound of the value (0 when the library is built with
/// `cutoff = 0`; see the module docs of `model.rs`, "The truncation bound").
pub const TOL: f64 = 1e-9;

/// The floors of the relative measure. `w` (pixels) and the joint angles `θ` (rad): 1, the
/// issue's `max(1, |a|, |b|)`. `A` (rad/pixel): 1e-3 rad/pixel, the order of the Jacobians'
/// elements (the paper's initial range is ±2.7'/pixel = ±7.9e-4 rad/pixel), so that an `A`
/// is held to 1e-9 of its own size and not to 1e-9 rad/pixel, which would be a millionth.
pub const FLOOR_W: f64 = 1.0;
pub const FLOOR_THETA: f64 = 1.0;
pub const FLOOR_A: f64 = 1e-3;

/// The words every disagreement found by a [`Pair`] carries in its panic message, so that a
/// test expecting a disagreement ([`verdict`]) can tell it from any other panic (a learner that
/// could not be built, an index out of bounds, a misuse of the pair).
pub const DISAGREES: &str = "disagrees with the reference";

/// What driving a pair showed: agreement, a disagreement found by the comparison (its
/// message), or a panic of another kind (its message).
#[derive(Debug)]
pub enum Verdict {
    Agrees,
    Disagrees(String),
    Panicked(String),
}

/// Runs `f` (which drives a [`Pair`]) and tells by the panic's message whether it ended in a
/// disagreement or in another panic.
pub fn verdict(f: impl FnOnce()) -> Verdict {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(()) => Verdict::Agrees,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic without a text message".to_string());
            if msg.contains(DISAGREES) {
                Verdict::Disagrees(msg)
            } else {
                Verdict::Panicked(msg)
            }
        }
    }
}

/// The largest relative deviation seen for each compared quantity.
#[derive(Debug, Clone, Default)]
pub struct Deviations {
    pub coarse: f64,
    pub fine: f64,
    pub w: f64,
    pub theta: f64,
    pub a: f64,
    /// The largest share of its allowance (`TOL · max(floor, |a|, |b|) + B`) any value used.
    pub of_allowance: f64,
}

impl std::fmt::Display for Deviations {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "coarse (16) {:.1e}, fine (18) {:.1e}, w {:.1e}, theta {:.1e}, A {:.1e}; at most \
             {:.1e} of the allowance",
            self.coarse, self.fine, self.w, self.theta, self.a, self.of_allowance
        )
    }
}

/// `|a - b| / max(floor, |a|, |b|)`; NaN counts as infinitely far.
fn rel(a: f64, b: f64, floor: f64) -> f64 {
    let d = (a - b).abs() / floor.max(a.abs()).max(b.abs());
    if d.is_nan() { f64::INFINITY } else { d }
}

/// A library learner and the reference, driven together.
pub struct Pair {
    pub name: String,
    pub lib: Box<dyn Learner>,
    pub reference: Reference,
    lib_recall: Option<Recall>,
    ref_recall: Option<RefRecall>,
    pub dev: Deviations,
    /// Learning steps made, and how many of them skipped (9).
    pub learned: usize,
    pub skipped: usize,
}

fn sched(s: &Sched) -> Schedule {
    match s.until {
        Some(t) => Schedule::until(s.initial, s.fin, t),
        None => Schedule::new(s.initial, s.fin),
    }
}

/// The library configuration of the same parameters (their `cutoff`, 0 for none, and
/// Fig. 9's scaling).
pub fn library_config(p: &Params) -> LearnerConfig {
    let init = InitRanges {
        input_min: Some(p.input_box.0),
        input_max: Some(p.input_box.1),
        output_min: Some(p.output_box.0),
        output_max: Some(p.output_box.1),
        jacobian: p.jacobian,
    };
    let output_learning = match p.scheme {
        Scheme::Collective => OutputLearning::Collective,
        Scheme::Tight => OutputLearning::TightCooperation,
    };
    match p.kind {
        Kind::NeuralGas { units } => LearnerConfig::NeuralGas(NeuralGasConfig {
            units,
            t_max: p.t_max,
            eps: sched(&p.eps),
            eps_prime: sched(&p.eps_prime),
            lambda: sched(&p.width),
            lambda_prime: sched(&p.width_prime),
            lambda_mix: sched(&p.width_mix),
            scale_lambda_with_n: p.scale_lambda_with_n,
            scale_lambda_final: p.scale_final,
            output_learning,
            init,
            min_dv_px: p.min_dv_px,
            cutoff: p.cutoff,
        }),
        Kind::Som { lattice } => LearnerConfig::ExtendedSom(ExtendedSomConfig {
            lattice,
            t_max: p.t_max,
            eps: sched(&p.eps),
            eps_prime: sched(&p.eps_prime),
            sigma: sched(&p.width),
            sigma_prime: sched(&p.width_prime),
            sigma_mix: sched(&p.width_mix),
            output_learning,
            init,
            min_dv_px: p.min_dv_px,
            cutoff: p.cutoff,
        }),
    }
}

fn arr4(v: &Vector4<f64>) -> [f64; 4] {
    [v[0], v[1], v[2], v[3]]
}

fn arr3(v: &Vector3<f64>) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

impl Pair {
    /// The library learner built from `config` (whose parameters must be those of `params`)
    /// with `seed`, and the reference drawn with the same seed; their initial units must be
    /// identical.
    pub fn new(name: &str, params: Params, config: &LearnerConfig, seed: u64) -> Self {
        let lib = learn::build(config, seed).unwrap();
        let reference = Reference::new(params, seed);
        let pair = Pair {
            name: name.to_string(),
            lib,
            reference,
            lib_recall: None,
            ref_recall: None,
            dev: Deviations::default(),
            learned: 0,
            skipped: 0,
        };
        let state = pair.lib.save_state();
        if state.steps != 0 {
            pair.disagree(format_args!("saved steps {} before any step", state.steps));
        }
        for (i, (l, r)) in state.units.iter().zip(&pair.reference.units).enumerate() {
            if !(l.w == r.w && l.theta == r.theta && l.a.as_slice() == r.a.as_flattened()) {
                pair.disagree(format_args!(
                    "initial unit {i} differs from the documented draw: library {l:?}, \
                     reference {r:?}"
                ));
            }
        }
        pair
    }

    /// Fails the comparison: a panic whose message names the pair and carries [`DISAGREES`].
    fn disagree(&self, what: std::fmt::Arguments) -> ! {
        panic!("{}: the library {DISAGREES}: {what}", self.name)
    }

    /// The relative deviation of one value; fails beyond its allowance, [`TOL`] relative plus
    /// `bound` (the truncation bound). `unit`: the unit (`None` for a move's output), `comp`:
    /// the component (`A`: row-major, `4 r + c`).
    #[allow(clippy::too_many_arguments)]
    fn check(
        &mut self,
        what: &str,
        unit: Option<usize>,
        comp: usize,
        lib: f64,
        reference: f64,
        floor: f64,
        bound: f64,
    ) -> f64 {
        let d = rel(lib, reference, floor);
        let allowance = TOL * floor.max(lib.abs()).max(reference.abs()) + bound;
        let used = (lib - reference).abs() / allowance;
        // NaN (a NaN value or allowance) fails too.
        if used.is_nan() || used > 1.0 {
            let at = unit.map_or(String::new(), |i| format!("unit {i}, "));
            self.disagree(format_args!(
                "{what} differs after {} learning steps ({at}component {comp}): library \
                 {lib:e}, reference {reference:e}, relative deviation {d:.3e} > {TOL:e} \
                 beyond the truncation bound {bound:e}",
                self.reference.t,
            ));
        }
        self.dev.of_allowance = self.dev.of_allowance.max(used);
        d
    }

    /// Recall and coarse move (16): returns the library's `θ0_out` after comparing it.
    pub fn coarse(&mut self, u: &Vector4<f64>) -> Result<Vector3<f64>, LearnError> {
        let recall = self.lib.recall(u)?;
        let theta0 = self.lib.coarse(&recall);
        let rc = self.reference.recall(&arr4(u));
        for r in 0..3 {
            let d = self.check(
                "coarse output (16)",
                None,
                r,
                theta0[r],
                rc.theta0[r],
                FLOOR_THETA,
                rc.bound,
            );
            self.dev.coarse = self.dev.coarse.max(d);
        }
        self.lib_recall = Some(recall);
        self.ref_recall = Some(rc);
        Ok(theta0)
    }

    /// A fine move (18): returns the library's `θn` after comparing it.
    pub fn fine(
        &mut self,
        theta_prev: &Vector3<f64>,
        v: &Vector4<f64>,
    ) -> Result<Vector3<f64>, LearnError> {
        let (Some(recall), Some(rc)) = (&self.lib_recall, &self.ref_recall) else {
            panic!("{}: fine move without a coarse one", self.name);
        };
        let theta = self.lib.fine(recall, theta_prev, v)?;
        let (want, bound) = self.reference.fine(rc, &arr3(theta_prev), &arr4(v));
        for r in 0..3 {
            let d = self.check(
                "fine output (18)",
                None,
                r,
                theta[r],
                want[r],
                FLOOR_THETA,
                bound,
            );
            self.dev.fine = self.dev.fine.max(d);
        }
        Ok(theta)
    }

    /// The learning step on both; then every unit compared.
    pub fn learn(&mut self, trial: &TrialData) -> Result<LearnOutcome, LearnError> {
        let recall = self.lib_recall.take().expect("learn after a coarse move");
        let rc = self.ref_recall.take().expect("learn after a coarse move");
        let t = self.reference.t;
        let out = self.lib.learn(&recall, trial)?;
        let want = self.reference.learn(
            &rc,
            &arr3(&trial.theta0),
            &arr4(&trial.v0),
            &arr3(&trial.theta1),
            &arr4(&trial.v1),
        );
        if out.step != t {
            self.disagree(format_args!(
                "the step's parameters: step {} for {t}",
                out.step
            ));
        }
        if self.lib.steps() != t + 1 {
            self.disagree(format_args!("steps() {} after step {t}", self.lib.steps()));
        }
        if out.winner != want.winner {
            self.disagree(format_args!(
                "winner at step {t}: library {}, reference {}",
                out.winner, want.winner
            ));
        }
        let applied = out.jacobian == JacobianUpdate::Applied;
        if applied != want.jacobian_applied {
            self.disagree(format_args!(
                "whether (9) applied at step {t} (|dv| = {}): library {applied}, reference {}",
                out.dv_norm, want.jacobian_applied
            ));
        }
        self.learned += 1;
        self.skipped += usize::from(!applied);
        let state = self.lib.save_state();
        self.compare_units(&state);
        if self.reference.params.cutoff > 0.0 {
            self.reference.resync(
                state
                    .units
                    .iter()
                    .map(|u| RefUnit {
                        w: u.w,
                        theta: u.theta,
                        a: [0, 1, 2].map(|r| [0, 1, 2, 3].map(|c| u.a[4 * r + c])),
                    })
                    .collect(),
            );
        }
        Ok(out)
    }

    /// Drops the trial's recalls (a trial that failed before learning).
    pub fn abandon(&mut self) {
        self.lib_recall = None;
        self.ref_recall = None;
    }

    fn compare_units(&mut self, state: &LearnerState) {
        if state.steps != self.reference.t || state.units.len() != self.reference.units.len() {
            self.disagree(format_args!(
                "saved state of {} steps and {} units, the reference {} and {}",
                state.steps,
                state.units.len(),
                self.reference.t,
                self.reference.units.len()
            ));
        }
        let units = self.reference.units.clone();
        let bounds = self.reference.bound.clone();
        let (mut w, mut theta, mut a) = (self.dev.w, self.dev.theta, self.dev.a);
        for (i, ((l, r), b)) in state.units.iter().zip(&units).zip(&bounds).enumerate() {
            for c in 0..4 {
                w = w.max(self.check("w", Some(i), c, l.w[c], r.w[c], FLOOR_W, b.w));
            }
            for c in 0..3 {
                let d = self.check(
                    "theta",
                    Some(i),
                    c,
                    l.theta[c],
                    r.theta[c],
                    FLOOR_THETA,
                    b.theta,
                );
                theta = theta.max(d);
            }
            for (k, &x) in l.a.iter().enumerate() {
                a = a.max(self.check("A", Some(i), k, x, r.a[k / 4][k % 4], FLOOR_A, b.a));
            }
        }
        (self.dev.w, self.dev.theta, self.dev.a) = (w, theta, a);
    }
}
