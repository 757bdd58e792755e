//! The oracle baseline (beyond the paper): a policy that knows the true geometry of the arm
//! and the true calibration of the cameras, and uses the same cameras and fine-move loop. Its
//! errors are what the cameras allow; every report can say how far the learner is from that.
//!
//! Coarse move: the joint angles whose lamp projects onto `u_target`, by Gauss-Newton on the
//! four image coordinates (damped least squares, numeric Jacobian of projection ∘ kinematics),
//! started from the rest pose, so it stays in the elbow-up posture the targets come from. Fine
//! move: `θn = θ(n-1) + J⁺ (u_target - v(n-1))` with the true image Jacobian `J` at `θ(n-1)`.

use super::error::PolicyError;
use super::policy::{FirstLook, Learned, Next, Policy, Truth};
use crate::camera::StereoCameras;
use crate::learn::TrialData;
use crate::robot::rest_pose;
use crate::robot::{ArmModel, Joints};
use nalgebra::{Matrix3, Matrix4x3, Vector4};

/// Why the oracle found no move (the `detail` of the failed trial).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OracleError {
    /// Gauss-Newton found no joint angles whose lamp the cameras see at `u_target`.
    #[error("oracle: no inverse kinematics solution in view")]
    NoInverse,
    /// The lamp left the view at the previous command (no image Jacobian there).
    #[error("oracle: lamp out of view")]
    OutOfView,
    /// The image Jacobian at the previous command is singular.
    #[error("oracle: singular image Jacobian")]
    SingularJacobian,
}

/// The oracle policy.
#[derive(Debug, Default)]
pub struct Oracle {
    u_target: Option<Vector4<f64>>,
}

fn image(model: &ArmModel, cams: &StereoCameras, q: &Joints) -> Option<Vector4<f64>> {
    cams.project_stereo(&model.lamp_position(q))
}

/// The true image Jacobian `du/dq` (pixels/rad) of the lamp at `q`, by central differences;
/// `None` when the lamp leaves the view. Public for the diagnostics in `examples/`.
pub fn jacobian(model: &ArmModel, cams: &StereoCameras, q: &Joints) -> Option<Matrix4x3<f64>> {
    let h = 1e-5;
    let mut j = Matrix4x3::zeros();
    for k in 0..3 {
        let mut a = *q;
        let mut b = *q;
        a[k] += h;
        b[k] -= h;
        let d = (image(model, cams, &a)? - image(model, cams, &b)?) / (2.0 * h);
        j.set_column(k, &d);
    }
    Some(j)
}

/// Damped least-squares step `(JᵀJ + μ I)⁻¹ Jᵀ r`.
fn dls(j: &Matrix4x3<f64>, r: &Vector4<f64>, mu: f64) -> Option<Joints> {
    let jt = j.transpose();
    (jt * j + Matrix3::identity() * mu)
        .try_inverse()
        .map(|m| m * jt * r)
}

impl Oracle {
    pub fn new() -> Self {
        Oracle::default()
    }

    /// Joint angles whose lamp the true cameras see at `u` (pixels).
    pub fn inverse(model: &ArmModel, cams: &StereoCameras, u: &Vector4<f64>) -> Option<Joints> {
        let mut q = rest_pose();
        for _ in 0..50 {
            let r = u - image(model, cams, &q)?;
            if r.norm() < 1e-6 {
                break;
            }
            let step = dls(&jacobian(model, cams, &q)?, &r, 1e-6)?;
            // Limit each step to 0.3 rad so that Gauss-Newton stays on this branch.
            let m = step.amax();
            q += if m > 0.3 { step * (0.3 / m) } else { step };
        }
        Some(q)
    }
}

impl Policy for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }
    /// It does not learn: run alone, each completed trial is one step of the clock.
    fn learns(&self) -> bool {
        false
    }
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        _: Option<&FirstLook>,
        truth: &Truth,
    ) -> Result<Joints, PolicyError> {
        self.u_target = Some(*u_target);
        Oracle::inverse(truth.rig.model(), truth.cams, u_target)
            .ok_or_else(|| PolicyError::other(OracleError::NoInverse))
    }
    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        truth: &Truth,
    ) -> Result<Next, PolicyError> {
        let u = self.u_target.ok_or(PolicyError::FineWithoutCoarse)?;
        let j = jacobian(truth.rig.model(), truth.cams, theta_prev)
            .ok_or_else(|| PolicyError::other(OracleError::OutOfView))?;
        let step = dls(&j, &(u - v_prev), 1e-9)
            .ok_or_else(|| PolicyError::other(OracleError::SingularJacobian))?;
        Ok(Next::Move(theta_prev + step))
    }
    fn learn(&mut self, _: &TrialData) -> Result<Option<Learned>, PolicyError> {
        Ok(None)
    }
    /// The oracle does not change: its frozen copy is a new oracle.
    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        Some(Box::new(Oracle::new()))
    }
}
