//! The learner (neural gas, extended SOM, or any [`Learner`]) as the policy of a run, and its
//! frozen copy for the held-out evaluation.

use super::error::PolicyError;
use super::policy::{FirstLook, Learned, Next, Policy, Truth};
use crate::learn::{self, Learner, LearnerState, TrialData};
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
    ) -> Result<Next, PolicyError> {
        let recall = self.0.as_ref().ok_or(PolicyError::FineWithoutCoarse)?;
        Ok(Next::Move(net.fine(recall, theta_prev, v_prev)?))
    }
}

/// The name of a learner's algorithm, as `[learner] algorithm` spells it.
fn algorithm(net: &dyn Learner) -> &'static str {
    match net.config() {
        learn::LearnerConfig::NeuralGas(_) => "neural_gas",
        learn::LearnerConfig::ExtendedSom(_) => "extended_som",
        learn::LearnerConfig::NearestTable(_) => "nearest_table",
    }
}

/// The learner as a policy: its learning steps are the step clock; its state is
/// `learner_state.json`'s format.
pub struct LearnerPolicy {
    pub net: Box<dyn Learner>,
    name: String,
    recall: TrialRecall,
}

impl LearnerPolicy {
    /// The learner `net` as a policy, named after its configuration's algorithm
    /// (`neural_gas`, `extended_som`).
    pub fn new(net: Box<dyn Learner>) -> Self {
        LearnerPolicy {
            name: algorithm(net.as_ref()).to_string(),
            net,
            recall: TrialRecall::default(),
        }
    }

    /// The same, named `name` (a learner of one's own).
    pub fn named(net: Box<dyn Learner>, name: impl Into<String>) -> Self {
        LearnerPolicy {
            name: name.into(),
            ..LearnerPolicy::new(net)
        }
    }
}

impl Policy for LearnerPolicy {
    fn name(&self) -> &str {
        &self.name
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
        self.recall.coarse(self.net.as_ref(), u_target)
    }
    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &Truth,
    ) -> Result<Next, PolicyError> {
        self.recall.fine(self.net.as_ref(), theta_prev, v_prev)
    }
    fn learn(&mut self, trial: &TrialData) -> Result<Option<Learned>, PolicyError> {
        let recall = self
            .recall
            .0
            .take()
            .ok_or(PolicyError::LearnWithoutCoarse)?;
        let o = self.net.learn(&recall, trial)?;
        Ok(Some(Learned {
            dv_px: Some(o.dv_norm),
            jacobian_skipped: matches!(o.jacobian, learn::JacobianUpdate::SkippedSmallDv),
        }))
    }
    fn abandon(&mut self) {
        self.recall.0 = None;
    }
    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        Some(Box::new(FrozenPolicy {
            net: self.net.as_ref(),
            name: &self.name,
            recall: TrialRecall::default(),
        }))
    }
    /// The learner's whole state ([`LearnerState`], `learner_state.json`'s format).
    fn save_state(&self) -> Result<Option<serde_json::Value>, PolicyError> {
        serde_json::to_value(self.net.save_state())
            .map(Some)
            .map_err(|e| PolicyError::BadState(e.to_string()))
    }
    /// The learner rebuilt from its saved state (its units, seed and step count), with the
    /// configuration of the learner it replaces: a resumed run's policy is built from the same
    /// scenario, whose `[learner]` is the one the state was saved with.
    fn restore_state(&mut self, state: &serde_json::Value) -> Result<(), PolicyError> {
        let text = state.to_string();
        let mut state =
            LearnerState::from_json(&text).map_err(|e| PolicyError::BadState(e.to_string()))?;
        state.config = self.net.config();
        self.net = learn::from_state(state)?;
        self.recall.0 = None;
        Ok(())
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
    name: &'a str,
    recall: TrialRecall,
}

impl<'a> FrozenPolicy<'a> {
    pub fn new(net: &'a dyn Learner) -> Self {
        FrozenPolicy {
            net,
            name: algorithm(net),
            recall: TrialRecall::default(),
        }
    }
}

impl Policy for FrozenPolicy<'_> {
    fn name(&self) -> &str {
        self.name
    }
    fn learns(&self) -> bool {
        false
    }
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: Option<&FirstLook>,
        _: &Truth,
    ) -> Result<Joints, PolicyError> {
        self.recall.coarse(self.net, u_target)
    }
    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &Truth,
    ) -> Result<Next, PolicyError> {
        self.recall.fine(self.net, theta_prev, v_prev)
    }
    /// No learning: the trial's data are dropped.
    fn learn(&mut self, _: &TrialData) -> Result<Option<Learned>, PolicyError> {
        self.recall.0 = None;
        Ok(None)
    }
    fn abandon(&mut self) {
        self.recall.0 = None;
    }
    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        Some(Box::new(FrozenPolicy {
            net: self.net,
            name: self.name,
            recall: TrialRecall::default(),
        }))
    }
    fn learner(&self) -> Option<&dyn Learner> {
        Some(self.net)
    }
}
