//! The `--joints J1,J2,J3` argument of `pose` and `snapshot`: degrees on the command line,
//! radians inside.

use anyhow::{Result, bail};
use visuomotor::robot::Joints;

/// The three joint angles given in degrees, in radians.
pub fn from_degrees(joints: &[f64]) -> Result<Joints> {
    if joints.len() != 3 {
        bail!("--joints needs three angles J1,J2,J3 in degrees");
    }
    Ok(Joints::new(
        joints[0].to_radians(),
        joints[1].to_radians(),
        joints[2].to_radians(),
    ))
}
