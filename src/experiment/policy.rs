//! What turns what the cameras see into joint commands in retrieve mode: the [`Policy`] trait,
//! the one extension point of the split-brain loop. Every way of moving the arm is a policy:
//! the learners (through [`super::LearnerPolicy`]), the oracle ([`super::oracle::Oracle`]),
//! uncalibrated visual servoing ([`super::Broyden`]), a baseline or a learner of one's own, written in Rust outside this crate or in Python.

use super::error::PolicyError;
use crate::camera::StereoCameras;
use crate::learn::{Learner, TrialData};
use crate::rig::Rig;
use crate::robot::Joints;
use nalgebra::Vector4;

/// What the loop hands a policy beside the camera data: the rig and the cameras themselves.
///
/// A policy honest to the paper's split brain uses nothing but the camera data it is given
/// (`u_target`, where the lamp was seen after each move, its own commands). These are here
/// for the baselines that are not and say so (the oracle knows the true geometry).
#[non_exhaustive]
pub struct Truth<'a> {
    /// The rig (its model is the true geometry, its state the simulator's truth).
    pub rig: &'a dyn Rig,
    /// The cameras with the trial's disturbances (their true calibration).
    pub cams: &'a StereoCameras,
}

impl<'a> Truth<'a> {
    /// The truth of `rig` and `cams` (the loop makes it; public for tests of a policy).
    pub fn new(rig: &'a dyn Rig, cams: &'a StereoCameras) -> Self {
        Truth { rig, cams }
    }
}

/// Where the lamp was seen before the first move of a trial: the look a policy asks for with
/// [`Policy::wants_first_look`]. Made by the loop where the arm is when retrieve mode begins
/// (the rest pose with `return_to_rest = true`), not a move of the policy's own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstLook {
    /// The joint angles there, in the units of the policy's commands (encoder units: a
    /// command of these angles would leave the arm where it is).
    pub joints: Joints,
    /// Where the cameras saw the lamp there (pixels); `None` if they did not see it.
    pub v: Option<Vector4<f64>>,
}

/// A policy's answer for the next fine move: a command, or the end of the trial's moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Move to these joint angles (rad, encoder units).
    Move(Joints),
    /// No more moves in this trial, for this reason (e.g. "within 0.5 px"): the remaining
    /// fine-move columns of `trials.csv` stay empty, its `notes` column says `stopped_early`
    /// and its `detail` column the reason. Before fine move 1 (the first fine move), the trial
    /// has no data for a learning step: `learn` is not called.
    Stop(String),
}

/// What a learning step reports for `trials.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Learned {
    /// `||v1 - v0||` (pixels): the `dv_px` column; `None` leaves it empty.
    pub dv_px: Option<f64>,
    /// Whether the Jacobian update was skipped (for a too small `dv`).
    pub jacobian_skipped: bool,
}

/// What drives the arm in retrieve mode: it turns what the cameras see into joint commands.
///
/// The loop calls, in each trial whose target was seen, in this order:
/// 1. [`Policy::coarse`] once, with the target as the cameras saw it, `u_target` (the coarse
///    move (16)), and the [`FirstLook`] if the policy asked for one;
/// 2. [`Policy::fine`] once per fine move `n = 1..=fine_moves` with the previous command and
///    where the lamp was seen after it (18), until it answers [`Next::Stop`]; after the last
///    fine move, [`Policy::last_look`] with where the lamp was seen after it;
/// 3. [`Policy::learn`] with the trial's data (`u_target`, θ0, v0, θ1, v1: eq. 8) once fine
///    move 1 has been made and seen.
///
/// A trial that fails before its learning step ends with [`Policy::abandon`] instead. A failed
/// move or learning step fails the trial (`coarse_output_invalid`, `fine_output_invalid`,
/// `learn_failed`, with the error's text as the `detail`) and the run goes on.
///
/// Every move a policy commands goes through the safety check, the same rig and the same
/// cameras (a refused command follows `[learner] on_rejected`); every policy of a run sees
/// the same targets (their stream is seeded apart from everything else).
///
/// The step clock (the `at_step` / `from_step` events, the evaluation's `every`): a policy
/// that [`learns`](Policy::learns) advances it with each learning step; one that does not,
/// run alone, with each completed trial (status `ok`). The oracle pass beside a learner borrows
/// the learner's clock, so that both see the same disturbances on the same targets.
///
/// Hand a policy to [`super::Run::policy`]; it then gets the same files as a built-in learner:
/// `trials.csv`, `summary.json`, `eval.csv` with `[evaluation]` (from [`Policy::frozen`]),
/// checkpoints and `--resume` (from [`Policy::save_state`] / [`Policy::restore_state`]).
pub trait Policy {
    /// A short name for messages, tables and the saved state (`neural_gas`, `oracle`, ...).
    fn name(&self) -> &str;

    /// Whether its learning steps drive the step clock (see the trait's doc). A policy that
    /// does not learn has each completed trial as one step.
    fn learns(&self) -> bool;

    /// Whether the loop should look at the lamp before the coarse move and give the policy a
    /// [`FirstLook`]. Default: no (the look draws from the camera-noise stream, so the runs
    /// of policies that do not ask keep their noise draws).
    fn wants_first_look(&self) -> bool {
        false
    }

    /// The coarse move for a seen target (16). `look` is `Some` only for a policy that asked.
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        look: Option<&FirstLook>,
        truth: &Truth,
    ) -> Result<Joints, PolicyError>;

    /// Fine move `n` (from 1) from the previous command `theta_prev`, after which the cameras
    /// saw the lamp at `v_prev` (18); or the end of the trial's moves.
    fn fine(
        &mut self,
        n: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        truth: &Truth,
    ) -> Result<Next, PolicyError>;

    /// Where the cameras saw the lamp after the trial's last move, `v` after the command
    /// `theta`, when the trial made all its `fine_moves` (a policy that ended them with
    /// [`Next::Stop`] saw its last look in that call). Called before [`Policy::learn`]; the
    /// loop looks after every move anyway, so this draws nothing. Default: nothing (a policy
    /// that updates after every move, such as Broyden's servo, uses it).
    fn last_look(&mut self, theta: &Joints, v: &Vector4<f64>) {
        let _ = (theta, v);
    }

    /// The learning step with the trial's data (eq. 8); `None` for a policy that does not
    /// learn (or did not, this trial).
    fn learn(&mut self, trial: &TrialData) -> Result<Option<Learned>, PolicyError>;

    /// Called for a trial that failed before its learning step (drops per-trial state).
    fn abandon(&mut self) {}

    /// A copy that does not change, for the held-out evaluation (`[evaluation]`): its moves are
    /// this policy's as it is now; whatever it changes within a test target is discarded.
    /// `None`: the policy cannot be evaluated (a run with `[evaluation]` then fails with a
    /// clear error before its first trial).
    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        None
    }

    /// Its state between trials, as JSON, for checkpoints (`--resume`) and the saved state of
    /// a run (`learner_state.json` for a learner, `policy_state.json` otherwise). `None`: it
    /// keeps nothing between trials.
    fn save_state(&self) -> Result<Option<serde_json::Value>, PolicyError> {
        Ok(None)
    }

    /// Put back a state [`save_state`](Policy::save_state) gave (a resumed run).
    fn restore_state(&mut self, state: &serde_json::Value) -> Result<(), PolicyError> {
        let _ = state;
        Err(PolicyError::NoState)
    }

    /// The learner behind this policy, if it is one of this crate's (for the network
    /// snapshots, `learner_state.json` in its own format and the visualisation).
    fn learner(&self) -> Option<&dyn Learner> {
        None
    }
}
