//! What turns what the cameras see into joint commands in retrieve mode: the [`Policy`] trait,
//! the place where a baseline of one's own plugs into the split-brain loop.

use super::error::PolicyError;
use crate::camera::StereoCameras;
use crate::learn::{LearnOutcome, Learner, TrialData};
use crate::rig::Rig;
use crate::robot::Joints;
use nalgebra::Vector4;

/// What drives the arm in retrieve mode: it turns what the cameras see into joint commands.
///
/// The experiment calls, in each trial whose target was seen: [`Policy::coarse`] once with the
/// target as the cameras saw it, `u_target` (the coarse move (16)); [`Policy::fine`] once per
/// fine move with the previous command and where the lamp was seen after it (18); and, when the
/// first fine move succeeded, [`Policy::learn`] with the trial's data (`u_target`, θ0, v0, θ1,
/// v1). A trial that fails before its learning step ends with [`Policy::abandon`].
///
/// This is where a baseline of one's own plugs in: implement the trait and hand it to
/// [`super::run_with`], which runs it through the same loop, on the same targets (the target
/// stream is seeded apart from everything else) and writes the same results files as the
/// learner ([`super::LearnerPolicy`]) and the oracle ([`super::oracle::Oracle`]). A policy that
/// is honest to the paper's split brain uses nothing but the camera data it is given; the rig
/// and the cameras are passed in for baselines that are not (the oracle knows the true
/// geometry). A policy's own failures go into [`PolicyError::Other`]; a failed move or learning
/// step fails the trial (`coarse_output_invalid`, `fine_output_invalid`, `learn_failed`, with
/// the error's text as the `detail`) and the run goes on.
pub trait Policy {
    /// The coarse move for a seen target.
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        rig: &dyn Rig,
        cams: &StereoCameras,
    ) -> Result<Joints, PolicyError>;
    /// The next fine move from the previous command and where the lamp was seen after it.
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        rig: &dyn Rig,
        cams: &StereoCameras,
    ) -> Result<Joints, PolicyError>;
    /// The learning step with the trial's data (the oracle does not learn).
    fn learn(&mut self, trial: &TrialData) -> Result<Option<LearnOutcome>, PolicyError>;
    /// Called for a trial that failed before learning (drops per-trial state).
    fn abandon(&mut self) {}
    /// The learner behind this policy, if it is one (for snapshots and the saved state).
    fn learner(&self) -> Option<&dyn Learner> {
        None
    }
}
