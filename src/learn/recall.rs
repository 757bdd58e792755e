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
    pub(super) keys: super::rank::RankScratch,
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

    /// The learner's `unit_count()` when the recall was made.
    pub fn units(&self) -> usize {
        self.units
    }

    /// For a learner of one's own, in its [`Learner::recall_into`] (the built-in learners fill
    /// their recalls themselves): starts the answer to `u_target` of a learner that has made
    /// `steps` learning steps ([`Learner::steps`]) with `units` units ([`Learner::unit_count`]),
    /// at the schedule values `params` of that step. `steps` and `units` are the stamp that
    /// [`super::check_recall`] compares, so that a recall used after a learning step is rejected
    /// as [`super::LearnError::StaleRecall`]. Clears the ranking and the output; then
    /// [`Recall::push_ranked`] the units in rank order (the winner first) and
    /// [`Recall::set_output`] the averaged output.
    pub fn begin(&mut self, steps: u64, units: usize, u_target: &Vector4<f64>, params: StepParams) {
        self.steps = steps;
        self.units = units;
        self.u_target = *u_target;
        self.winner = 0;
        self.order.clear();
        self.params = params;
        self.theta0 = Vector3::zeros();
        self.a_mix = Matrix3x4::zeros();
        self.mix_sum = 0.0;
    }

    /// Appends unit `index` to the ranking (2); the first unit pushed after [`Recall::begin`] is
    /// the winner `μ0` / `s`.
    ///
    /// # Panics
    ///
    /// If `index > u32::MAX` (the built-in configurations allow at most `u32::MAX` units).
    pub fn push_ranked(&mut self, index: usize) {
        let i = u32::try_from(index).expect("a unit index fits in u32");
        if self.order.is_empty() {
            self.winner = index;
        }
        self.order.push(i);
    }

    /// Sets the averaged output: `θ0_out` of (16), which the default [`Learner::coarse`]
    /// returns; `Ā`, the averaged Jacobian that the default [`Learner::fine`] applies in (18);
    /// and `s` of (17), the sum of the mixing weights (1 when the winner alone answers). All
    /// must be finite.
    pub fn set_output(&mut self, theta0: Vector3<f64>, a_mix: Matrix3x4<f64>, mix_sum: f64) {
        self.theta0 = theta0;
        self.a_mix = a_mix;
        self.mix_sum = mix_sum;
    }
}
