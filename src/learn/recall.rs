//! The network's answer to one target, made once per trial and reused by the moves and the
//! learning step of that trial.

#[cfg(doc)]
use super::Learner;
use super::StepParams;
use nalgebra::{Matrix3x4, Vector3, Vector4};

/// The network's answer to one target: the neighbourhood ranking and the averaged output.
///
/// Made by [`Learner::recall`] / [`Learner::recall_into`] once per trial and reused by
/// [`Learner::coarse`], [`Learner::fine`] and [`Learner::learn`] of the same trial. It is a
/// snapshot of the network at recall time: the ranking (2) / winner (11), `θ0_out` of (16) and
/// the averaged Jacobian `Ā = s⁻¹ Σ g_mix A` that (18) applies. Reuse one `Recall` across
/// trials with `recall_into` to avoid allocation.
#[derive(Debug, Clone, Default)]
pub struct Recall {
    pub(super) steps: u64,
    pub(super) units: usize,
    pub(super) u_target: Vector4<f64>,
    pub(super) winner: usize,
    /// Units in rank order (neural gas: as far as needed; SOM: the winner).
    pub(super) order: Vec<u32>,
    /// Neural gas: scratch of the ranking.
    pub(super) keys: Vec<u64>,
    pub(super) params: StepParams,
    pub(super) theta0: Vector3<f64>,
    pub(super) a_mix: Matrix3x4<f64>,
    pub(super) mix_sum: f64,
}

impl Recall {
    /// An empty recall, to be filled by [`Learner::recall_into`].
    pub fn new() -> Self {
        Self::default()
    }

    /// The target `u_target` this recall answers.
    pub fn u_target(&self) -> &Vector4<f64> {
        &self.u_target
    }

    /// The winner `μ0` (2) / `s` (11): the unit whose `w` is closest to the target (ties go to
    /// the lower index).
    pub fn winner(&self) -> usize {
        self.winner
    }

    /// Neural gas: the units in order of closeness rank `k = 0, 1, ...` (2), as far as any of
    /// `g`, `g'`, `g_mix` is above the cutoff. SOM: the winner only.
    pub fn ranking(&self) -> impl ExactSizeIterator<Item = usize> + '_ {
        self.order.iter().map(|&i| i as usize)
    }

    /// `θ0_out` of (16), the coarse move.
    pub fn coarse_output(&self) -> &Vector3<f64> {
        &self.theta0
    }

    /// `Ā = s⁻¹ Σ_k g_mix(k) A_μk`, the averaged Jacobian of (18).
    pub fn averaged_jacobian(&self) -> &Matrix3x4<f64> {
        &self.a_mix
    }

    /// `s` of (17), the sum of the mixing weights.
    pub fn mix_weight_sum(&self) -> f64 {
        self.mix_sum
    }

    /// The schedule values at the recall's step; [`Learner::learn`] uses them.
    pub fn params(&self) -> &StepParams {
        &self.params
    }

    /// The learner's `steps()` when the recall was made.
    pub fn steps(&self) -> u64 {
        self.steps
    }
}
