//! The learner (neural gas, extended SOM, or any [`Learner`]) as the policy of a run.

use super::error::PolicyError;
use super::policy::Policy;
use crate::camera::StereoCameras;
use crate::learn::{self, Learner, TrialData};
use crate::rig::Rig;
use crate::robot::Joints;
use nalgebra::Vector4;

/// The learner as a policy.
pub struct LearnerPolicy {
    pub net: Box<dyn Learner>,
    recall: Option<learn::Recall>,
}

impl LearnerPolicy {
    pub fn new(net: Box<dyn Learner>) -> Self {
        LearnerPolicy { net, recall: None }
    }
}

impl Policy for LearnerPolicy {
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        let recall = self.net.recall(u_target)?;
        let theta0 = self.net.coarse(&recall);
        self.recall = Some(recall);
        Ok(theta0)
    }
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        let recall = self.recall.as_ref().ok_or(PolicyError::FineWithoutCoarse)?;
        Ok(self.net.fine(recall, theta_prev, v_prev)?)
    }
    fn learn(&mut self, trial: &TrialData) -> Result<Option<learn::LearnOutcome>, PolicyError> {
        let recall = self.recall.take().ok_or(PolicyError::LearnWithoutCoarse)?;
        Ok(self.net.learn(&recall, trial).map(Some)?)
    }
    fn abandon(&mut self) {
        self.recall = None;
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
    recall: Option<learn::Recall>,
}

impl<'a> FrozenPolicy<'a> {
    pub fn new(net: &'a dyn Learner) -> Self {
        FrozenPolicy { net, recall: None }
    }
}

impl Policy for FrozenPolicy<'_> {
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        let recall = self.net.recall(u_target)?;
        let theta0 = self.net.coarse(&recall);
        self.recall = Some(recall);
        Ok(theta0)
    }
    fn fine(
        &mut self,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &dyn Rig,
        _: &StereoCameras,
    ) -> Result<Joints, PolicyError> {
        let recall = self.recall.as_ref().ok_or(PolicyError::FineWithoutCoarse)?;
        Ok(self.net.fine(recall, theta_prev, v_prev)?)
    }
    /// No learning: the trial's data are dropped.
    fn learn(&mut self, _: &TrialData) -> Result<Option<learn::LearnOutcome>, PolicyError> {
        self.recall = None;
        Ok(None)
    }
    fn abandon(&mut self) {
        self.recall = None;
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.net)
    }
}
