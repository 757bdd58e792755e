//! The learner (neural gas, extended SOM, or any [`Learner`]) as the policy of a run.

use super::error::PolicyError;
use super::policy::Policy;
use crate::camera::StereoCameras;
use crate::learn::{self, Learner, TrialData};
use crate::rig::Rig;
use crate::robot::Joints;
use nalgebra::Vector4;

/// The recall of the trial under way (eqs. (16)-(18) reuse it from the coarse move to the
/// learning step): the coarse and fine moves of [`LearnerPolicy`] and [`FrozenPolicy`].
#[derive(Default)]
struct TrialRecall(Option<learn::Recall>);

impl TrialRecall {
    /// The coarse move (16) to `u_target`; keeps the recall for the fine moves.
    fn coarse(
        &mut self,
        net: &dyn Learner,
        u_target: &Vector4<f64>,
    ) -> Result<Joints, PolicyError> {
        let recall = net.recall(u_target)?;
        let theta0 = net.coarse(&recall);
        self.0 = Some(recall);
        Ok(theta0)
    }

    /// A fine move (18) from `theta_prev`, where the cameras saw `v_prev`.
    fn fine(
        &self,
        net: &dyn Learner,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
    ) -> Result<Joints, PolicyError> {
        let recall = self.0.as_ref().ok_or(PolicyError::FineWithoutCoarse)?;
        Ok(net.fine(recall, theta_prev, v_prev)?)
    }
}

/// The learner as a policy.
pub struct LearnerPolicy {
    pub net: Box<dyn Learner>,
    recall: TrialRecall,
}

impl LearnerPolicy {
    pub fn new(net: Box<dyn Learner>) -> Self {
        LearnerPolicy {
            net,
            recall: TrialRecall::default(),
        }
    }
}

impl Policy for LearnerPolicy {
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        self.recall.coarse(self.net.as_ref(), u_target)
    }
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        self.recall.fine(self.net.as_ref(), theta_prev, v_prev)
    }
    fn learn(&mut self, trial: &TrialData) -> Result<Option<learn::LearnOutcome>, PolicyError> {
        let recall = self
            .recall
            .0
            .take()
            .ok_or(PolicyError::LearnWithoutCoarse)?;
        Ok(self.net.learn(&recall, trial).map(Some)?)
    }
    fn abandon(&mut self) {
        self.recall.0 = None;
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.net.as_ref())
    }
}

/// The learner frozen, for the held-out evaluation: the coarse and fine moves of
/// [`LearnerPolicy`] from a shared borrow of the network, which it cannot change; `learn` does
/// nothing (so the evaluation's trials are not learning steps).
pub struct FrozenPolicy<'a> {
    net: &'a dyn Learner,
    recall: TrialRecall,
}

impl<'a> FrozenPolicy<'a> {
    pub fn new(net: &'a dyn Learner) -> Self {
        FrozenPolicy {
            net,
            recall: TrialRecall::default(),
        }
    }
}

impl Policy for FrozenPolicy<'_> {
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        self.recall.coarse(self.net, u_target)
    }
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        self.recall.fine(self.net, theta_prev, v_prev)
    }
    /// No learning: the trial's data are dropped.
    fn learn(&mut self, _: &TrialData) -> Result<Option<learn::LearnOutcome>, PolicyError> {
        self.recall.0 = None;
        Ok(None)
    }
    fn abandon(&mut self) {
        self.recall.0 = None;
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.net)
    }
}
