//! The learner trait: the interface the experiment loop uses.

#[cfg(doc)]
use super::from_state;
use super::{
    LearnError, LearnOutcome, LearnerConfig, LearnerState, Recall, StepParams, TrialData, Unit,
    check_finite, check_recall,
};
use nalgebra::{Vector3, Vector4};

/// The interface the experiment loop uses for both algorithms and all variants.
///
/// `Send + Sync`: a learner can move to a worker thread, and recalls (which take `&self`) can
/// run in parallel, e.g. to evaluate a test set.
pub trait Learner: Send + Sync + std::fmt::Debug {
    /// Ranks the units for `u_target` ((2) neural gas, (11) SOM) and computes the averaged
    /// output (16)-(17), into `recall` (reusing its buffers; no allocation once warm).
    fn recall_into(&self, u_target: &Vector4<f64>, recall: &mut Recall) -> Result<(), LearnError>;

    /// Like [`Learner::recall_into`] with a new [`Recall`].
    fn recall(&self, u_target: &Vector4<f64>) -> Result<Recall, LearnError> {
        let mut recall = Recall::new();
        self.recall_into(u_target, &mut recall)?;
        Ok(recall)
    }

    /// The coarse move `θ0_out`, (16)-(17) (SOM: with `h_mix`), as computed at recall time.
    fn coarse(&self, recall: &Recall) -> Vector3<f64> {
        recall.theta0
    }

    /// The `n`-th fine move, (18): `θn = θ(n-1) + s⁻¹ Σ_k g_mix(k) A_μk (u_target - v_n)`
    /// with the ranking and weights of the recall; `v_n` is where the camera saw the end
    /// effector after the move `theta_prev = θ(n-1)`.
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
    fn learn(&mut self, recall: &Recall, trial: &TrialData) -> Result<LearnOutcome, LearnError>;

    /// `t`, the number of learning steps performed.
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

    /// The configuration the learner runs with.
    fn config(&self) -> LearnerConfig;

    /// The whole state: configuration, seed, step count and every unit. [`from_state`] restores
    /// a learner that continues bit-identically.
    fn save_state(&self) -> LearnerState;

    /// A copy behind a new box.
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
