//! The way back to the rest pose between set-target and retrieve mode.

use crate::rig::{Rig, RigError, move_to};
use crate::robot::Joints;

/// Back to the rest pose. When the straight path is refused (the arm ended a trial inside the
/// clearance above a zone, and the path to rest first comes closer still), retreat through a
/// via-point first: the current pose with the shoulder or the elbow at its rest angle, or the
/// shoulder raised 10 or 20 degrees.
pub fn go_to_rest(rig: &mut dyn Rig, rest: &Joints) -> Result<(), RigError> {
    let first = match move_to(rig, rest) {
        Ok(_) => return Ok(()),
        Err(e @ RigError::Rejected(_)) => e,
        Err(e) => return Err(e),
    };
    let limits = rig.motion_limits();
    for _ in 0..3 {
        let q = rig.encoders()?;
        let d = 10f64.to_radians();
        let vias = [
            Joints::new(q[0], rest[1], q[2]),
            Joints::new(q[0], q[1], rest[2]),
            Joints::new(q[0], q[1] + d, q[2]),
            Joints::new(q[0], q[1] + 2.0 * d, q[2]),
            Joints::new(q[0], q[1], q[2] + d),
            Joints::new(q[0], q[1], q[2] - d),
        ];
        let Some(via) = vias
            .iter()
            .find(|v| rig.safety().check(rig.model(), &q, v, &limits).is_ok())
        else {
            break;
        };
        move_to(rig, via)?;
        if move_to(rig, rest).is_ok() {
            return Ok(());
        }
    }
    Err(first)
}
