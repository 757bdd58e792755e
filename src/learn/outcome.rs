//! What one learning step did.

use super::StepParams;

/// Whether the Jacobians were updated by (9) in a learning step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JacobianUpdate {
    /// `‖Δv_01‖ >= min_dv_px`: (9) and (5) / (14) were applied.
    Applied,
    /// `‖Δv_01‖ < min_dv_px`: the fine move changed nothing the camera resolves, so no `A` was
    /// changed; (3) and (10) were still applied.
    SkippedSmallDv,
}

/// What one learning step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LearnOutcome {
    /// The step count `t` whose parameters were used (`steps()` before the step).
    pub step: u64,
    /// The parameter values used.
    pub params: StepParams,
    /// Index of the winner `μ0` / `s`.
    pub winner: usize,
    /// `‖Δv_01‖ = ‖v1 - v0‖` (pixels).
    pub dv_norm: f64,
    /// Whether (9) was applied.
    pub jacobian: JacobianUpdate,
    /// Number of units whose `w` was updated (weight above the cutoff).
    pub input_updates: usize,
    /// Number of units whose `θ` (and `A`) was updated.
    pub output_updates: usize,
}
