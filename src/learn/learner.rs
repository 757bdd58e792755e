//! The learner trait: the interface the experiment loop uses, and how to write a learner of
//! one's own.

#[cfg(doc)]
use super::check_trial;
#[cfg(doc)]
use super::from_state;
use super::{
    LearnError, LearnOutcome, LearnerConfig, LearnerState, Recall, StepParams, TrialData, Unit,
    check_finite, check_recall,
};
use nalgebra::{Vector3, Vector4};

/// The interface the experiment loop uses for both algorithms and all variants, and the place a
/// learner of one's own plugs in.
///
/// `Send + Sync`: a learner can move to a worker thread, and recalls (which take `&self`) can
/// run in parallel, e.g. to evaluate a test set.
///
/// # A learner of one's own
///
/// A learner maps 4-D image coordinates `u = (u1, u2, u3, u4)` (pixels: camera 1's x and y, then
/// camera 2's, origin top-left, x right, y down) to the 3 joint angles `θ` (rad) of joints 1-3.
/// It sees nothing but these numbers: no robot geometry, no true positions. The built-in learners
/// are networks of local linear maps `θ(u) = θ_μ + A_μ (u - w_μ)` (1); a learner of one's own may
/// hold anything, as long as it keeps the contract below. `examples/own_learner.rs` is a worked
/// one (a nearest-neighbour table of local linear maps, the winner alone answering and learning
/// by (9)-(10)), run through the same loop as the neural gas and compared with it.
///
/// ## Running one through the experiment
///
/// Box it and hand it to the split-brain loop of section III-C through
/// `experiment::LearnerPolicy`, the policy that drives the arm from a learner (the one a run
/// builds around [`crate::learn::build`] when it is given no policy):
///
/// ```ignore
/// use visuomotor::experiment::{self, LearnerPolicy, Run};
/// use visuomotor::scenario::Scenario;
///
/// let scn = Scenario::load("scenarios/fig7-neural-gas.toml")?.resolve();
/// let seed = experiment::stream_seed(scn.seed, experiment::Stream::Learner);
/// let mut policy = LearnerPolicy::named(Box::new(MyLearner::new(seed)), "mine");
/// let done = Run::new(&scn).out("out/mine").policy(&mut policy).start()?;
/// ```
///
/// (A policy that is not a map from `u` to `θ` at all, a visual servo say, implements
/// `experiment::Policy` itself and needs none of this trait's types.)
///
/// The run writes the same files as for the built-in learners (`trials.csv`, `summary.json`,
/// `learner_state.json`, the `network/` snapshots of [`Learner::reference_vectors`]).
///
/// ## What the loop calls, and when
///
/// In each trial, after set-target mode has produced `u_target` (the learner is not involved in
/// it), the policy calls, in this order:
///
/// 1. [`Learner::recall`] once (the default calls [`Learner::recall_into`]): the answer to
///    `u_target`, a [`Recall`] snapshot of the learner as it is now.
/// 2. [`Learner::coarse`] once with that recall: `θ0_out` (16). The arm moves there; the cameras
///    see the lamp at `v0`.
/// 3. [`Learner::fine`] once per fine move `n = 1, ..., fine_moves` (the scenario's
///    `fine_moves`, at least 1), with the same recall, the previous command `θ(n-1)` and where
///    the lamp was seen after it, `v(n-1)`: `θn` (18). The arm moves there; the cameras see `vn`.
/// 4. [`Learner::learn`] once, after all fine moves, with the same recall and the data of the
///    coarse and the first fine move, [`TrialData`] `{ θ0, v0, θ1, v1 }` (8).
///
/// The next trial starts again at 1 with a new recall. A trial that fails before its learning
/// step is abandoned: the policy drops the recall and calls nothing more for it, so the learner
/// is left as it was after the previous trial. It fails when a move of set-target mode, the
/// coarse move or the first fine move is rejected by the safety check or fails on the rig, when
/// the target, the coarse move or the first fine move is not seen, or when a learner method
/// returns an `Err`: `recall` gives the trial status `coarse_output_invalid`, `fine` (of any
/// move) `fine_output_invalid`, `learn` `learn_failed`, with the error's text as the detail in
/// `trials.csv`; the run goes on with the next trial. A later fine move (`n >= 2`) that is
/// rejected or not seen only ends the fine moves: the trial still learns from `θ1, v1`.
///
/// Outside the trials the experiment only reads: observers (the Rerun visualisation) get the
/// learner before the first trial and after each one ([`Learner::reference_vectors`],
/// [`Learner::lattice_edges`], [`Learner::unit_count`]), the snapshots of the scenario's
/// `snapshots` trials write [`Learner::reference_vectors`] and [`Learner::lattice_edges`], and
/// the end of the run writes [`Learner::save_state`] to `learner_state.json`. The other methods
/// ([`Learner::unit`], [`Learner::params`], [`Learner::config`], [`Learner::clone_box`],
/// [`Learner::output`]) serve tools, tests and the examples.
///
/// ## Invariants
///
/// - **Finite outputs.** For inputs that pass [`check_finite`] (finite, magnitude at most
///   [`crate::learn::INPUT_LIMIT`]), `recall`, `coarse`, `fine` and `learn` produce only finite
///   numbers, and the state stays finite: never a NaN or an infinity, whatever the data (guard
///   divisions as the built-ins guard (9) with `min_dv_px`).
/// - **Typed errors, checked first.** Reject bad inputs before anything changes, with a
///   [`LearnError`]: [`check_finite`] for the target and the moves
///   ([`LearnError::NonFinite`], [`LearnError::OutOfRange`], naming the argument),
///   [`check_trial`] for the trial, [`check_recall`] for the recall
///   ([`LearnError::StaleRecall`]), [`LearnError::InvalidConfig`] (a field path and a reason)
///   for a bad configuration at construction. After an `Err` the learner is unchanged. Never
///   panic on data.
/// - **`steps()` counts learning steps.** It is `t` of the schedules: the number of successful
///   `learn` calls since the learner was created (plus the count it was restored at). Each `Ok`
///   from `learn` adds exactly 1; an `Err`, `recall`, `coarse` and `fine` leave it alone.
///   Parameters that follow a schedule use `t` at recall time, as [`Recall::params`] records.
/// - **A recall is a snapshot.** `recall_into` fills the recall from the learner's state at that
///   moment and stamps it with `steps()` and `unit_count()` ([`Recall::begin`], then
///   [`Recall::push_ranked`], [`Recall::set_output`]); `coarse` and `fine` answer from the
///   recall alone, and `learn` learns from it. After `learn` the recall is stale: `fine` and
///   `learn` reject it with [`check_recall`] (the defaults do).
/// - **Consistent views.** `reference_vectors().len() == unit_count()`, `unit(i)` is `Some`
///   exactly for `i < unit_count()`, in the same unit order, and `lattice_edges` (if any) names
///   units below `unit_count()`.
/// - **Deterministic.** The same construction (seed and parameters) and the same calls give
///   bit-identical results: no `thread_rng`, no clock, no dependence on the iteration order of
///   a `HashMap` or on threads. Every random draw comes from an RNG seeded with the seed given
///   at construction (the built-ins use a `ChaCha8Rng` and draw only there, so that the state
///   holds everything; the experiment derives the seed with
///   `experiment::stream_seed(seed, Stream::Learner)`). `recall_into` takes `&self` and must
///   not change what later calls return.
///
/// ## State and configuration
///
/// [`Learner::save_state`] is required: it must return the whole state in the crate's
/// versioned format, a [`LearnerState`] with `schema_version`
/// [`crate::learn::STATE_FORMAT_VERSION`], the seed, `steps()` and one
/// [`crate::learn::UnitRecord`] (`w`, `θ`, `A`) per unit in unit order, every number finite,
/// `units.len()` equal to `config.units()`. It must not fail, and it
/// must hold everything the learner needs to continue (no hidden RNG state), so that a
/// constructor of one's own can restore it bit-identically. The format has no variant for a
/// learner of one's own: [`Learner::config`] and the state's `config` are the built-in
/// [`LearnerConfig`] that describes the learner best (the worked example is a neural gas with
/// `ε = 0` and `λ = λ' = λ_mix = 0`: fixed reference vectors, the winner alone answering and
/// learning). [`from_state`] restores that built-in learner, not yours; tools that read
/// `learner_state.json` (`examples/jacobian_error.rs`, `examples/network_floor.rs`) then see the
/// same units. A learner that is not made of local-linear-map units has no faithful encoding.
pub trait Learner: Send + Sync + std::fmt::Debug {
    /// Ranks the units for `u_target` ((2) neural gas, (11) SOM) and computes the averaged
    /// output (16)-(17), into `recall` (reusing its buffers; no allocation once warm).
    ///
    /// Own learner: check `u_target` with [`check_finite`] (field `"u_target"`), then fill the
    /// recall with [`Recall::begin`] (stamp: `steps()`, `unit_count()`, the target, `params()`),
    /// [`Recall::push_ranked`] (the winner first) and [`Recall::set_output`] (`θ0_out`, `Ā`, `s`).
    /// Called once per trial, before everything else.
    fn recall_into(&self, u_target: &Vector4<f64>, recall: &mut Recall) -> Result<(), LearnError>;

    /// Like [`Learner::recall_into`] with a new [`Recall`].
    fn recall(&self, u_target: &Vector4<f64>) -> Result<Recall, LearnError> {
        let mut recall = Recall::new();
        self.recall_into(u_target, &mut recall)?;
        Ok(recall)
    }

    /// The coarse move `θ0_out`, (16)-(17) (SOM: with `h_mix`), as computed at recall time.
    ///
    /// The default returns [`Recall::coarse_output`]; an override must answer from the recall
    /// alone, with finite joint angles (rad). Called once per trial, after `recall`.
    fn coarse(&self, recall: &Recall) -> Vector3<f64> {
        recall.theta0
    }

    /// The `n`-th fine move, (18): `θn = θ(n-1) + s⁻¹ Σ_k g_mix(k) A_μk (u_target - v_n)`
    /// with the ranking and weights of the recall; `v_n` is where the camera saw the end
    /// effector after the move `theta_prev = θ(n-1)`.
    ///
    /// The default applies [`Recall::averaged_jacobian`] after [`check_recall`] and
    /// [`check_finite`] (fields `"theta_prev"`, `"v_n"`); an override must keep those checks and
    /// answer from the recall. Called once per fine move, after `coarse`; `n = 1` gets `θ0, v0`.
    fn fine(
        &self,
        recall: &Recall,
        theta_prev: &Vector3<f64>,
        v_n: &Vector4<f64>,
    ) -> Result<Vector3<f64>, LearnError> {
        check_recall(recall, self.steps(), self.unit_count())?;
        check_finite("theta_prev", theta_prev.as_slice())?;
        check_finite("v_n", v_n.as_slice())?;
        Ok(theta_prev + recall.a_mix * (recall.u_target - v_n))
    }

    /// One learning step with the trial's data: (3)-(10) (neural gas) or (12)-(14) (SOM), in the
    /// order documented at the module level, or the tight-cooperation variant (20)-(21).
    /// Increments `steps()`. On error nothing has changed.
    ///
    /// Own learner: [`check_recall`] (stamp `steps()`, `unit_count()`) and [`check_trial`]
    /// first, then update from the recall's target and ranking and the trial's `θ0, v0, θ1, v1`,
    /// add 1 to `steps()` and report what was done in a [`LearnOutcome`] (`step` is `steps()`
    /// before the step, `params` those of the recall, `dv_norm = ‖v1 - v0‖`). Called once per
    /// trial that got through its first fine move, after all fine moves.
    fn learn(&mut self, recall: &Recall, trial: &TrialData) -> Result<LearnOutcome, LearnError>;

    /// `t`, the number of learning steps performed (see the invariants above).
    fn steps(&self) -> u64;

    /// Number of units `N` (SOM: `n_x n_y n_z`).
    fn unit_count(&self) -> usize;

    /// Unit `index` (neural gas: in creation order; SOM: lattice index `i + n_x (j + n_y l)`).
    fn unit(&self, index: usize) -> Option<Unit>;

    /// All reference vectors `w`, in unit order (Fig. 6).
    fn reference_vectors(&self) -> Vec<Vector4<f64>>;

    /// SOM: the lattice edges (pairs of unit indices at lattice distance 1), for plots.
    /// Neural gas: `None`.
    fn lattice_edges(&self) -> Option<Vec<(usize, usize)>>;

    /// The schedule values at the current step.
    fn params(&self) -> StepParams;

    /// The configuration the learner runs with (own learner: the built-in one that describes it
    /// best, the same as in [`Learner::save_state`]; see "State and configuration" above).
    fn config(&self) -> LearnerConfig;

    /// The whole state: configuration, seed, step count and every unit. [`from_state`] restores
    /// a learner that continues bit-identically. The experiment writes it to
    /// `learner_state.json` at the end of a run; see "State and configuration" above for what
    /// a learner of one's own returns.
    fn save_state(&self) -> LearnerState;

    /// A copy behind a new box (for a `Clone` learner: `Box::new(self.clone())`).
    fn clone_box(&self) -> Box<dyn Learner>;

    /// The averaged output (16) for `u_target` without learning: `recall` then `coarse`.
    fn output(&self, u_target: &Vector4<f64>) -> Result<Vector3<f64>, LearnError> {
        let recall = self.recall(u_target)?;
        Ok(self.coarse(&recall))
    }
}

impl Clone for Box<dyn Learner> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}
