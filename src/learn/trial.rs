//! The data of one trial that a learning step needs, eq. (8).

#[cfg(doc)]
use super::Recall;
use nalgebra::{Vector3, Vector4};

/// The data of one trial that the learning step needs, eq. (8): the coarse move `θ0_out` and
/// where the camera saw the end effector after it (`v0`), the first fine move `θ1_out` and `v1`.
/// The target `u_target` is the one of the [`Recall`] passed along.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialData {
    /// `θ0_out`, joint angles of the coarse move (rad).
    pub theta0: Vector3<f64>,
    /// `v0`, image coordinates seen after the coarse move (pixels).
    pub v0: Vector4<f64>,
    /// `θ1_out`, joint angles of the first fine move (rad).
    pub theta1: Vector3<f64>,
    /// `v1`, image coordinates seen after the first fine move (pixels).
    pub v1: Vector4<f64>,
}
