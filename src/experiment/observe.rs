//! What the cameras see of the lamp where the arm is now, and where the lamp truly is.

use super::error::ObserveError;
use crate::camera::StereoCameras;
use crate::rig::Rig;
use crate::robot::{ArmModel, Joints};
use nalgebra::{Point3, Vector4};
use rand_chacha::ChaCha8Rng;

/// Observe the lamp with both cameras where the arm is now.
pub fn observe(
    rig: &mut dyn Rig,
    cams: &StereoCameras,
    rng: &mut ChaCha8Rng,
) -> Result<Vector4<f64>, ObserveError> {
    let poses = rig.link_poses()?;
    let lamp = rig.lamp_truth()?;
    Ok(cams.observe_posed(rig.model(), &poses, &lamp, rng)?)
}

/// The true lamp position of the target, for tests: forward kinematics of `q`.
pub fn lamp_at(model: &ArmModel, q: &Joints) -> Point3<f64> {
    model.lamp_position(q)
}
