//! The watchdog's test of one pose, run every control cycle during a move (paper section
//! IV-A-4): the zones themselves, without the clearance of the motion check.

use super::geometry::{ParryPrimitive, to_pose};
use super::{SafetyChecker, Violation, ViolationKind};
use crate::robot::{ArmModel, Joints, LINK_NAMES};

impl SafetyChecker {
    /// The watchdog's test of one pose during a move: a link inside a zone (no clearance), a
    /// joint beyond its limits by more than `watchdog_joint_tolerance`, or an invalid reading.
    // A Violation is returned at most once per stopped move; boxing it would only add an
    // allocation to the API.
    #[allow(clippy::result_large_err)]
    pub fn watch(&self, model: &ArmModel, q: &Joints) -> Result<(), Violation> {
        let fault = |kind, reason: String| Violation {
            kind,
            reason,
            link: None,
            shape: None,
            zone: None,
            joints: *q,
        };
        if let Some(k) = (0..3).find(|&k| !q[k].is_finite()) {
            return Err(fault(
                ViolationKind::InvalidReading,
                format!("joint {} reads {}", k + 1, q[k]),
            ));
        }
        let tol = self.config.watchdog_joint_tolerance;
        for (k, (lo, hi)) in model.joint_limits().into_iter().enumerate() {
            if q[k] < lo - tol || q[k] > hi + tol {
                return Err(fault(
                    ViolationKind::JointLimit,
                    format!(
                        "joint {} at {:.2} deg is beyond its limits [{:.1}, {:.1}] deg",
                        k + 1,
                        q[k].to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                ));
            }
        }
        let poses = model.link_poses(q);
        for s in model.shapes() {
            if self.exempt[s.link] {
                continue;
            }
            let local = s.parry_local_pose();
            let world = poses[s.link] * local;
            let radius = s.primitive.bounding_radius();
            for z in &self.zones {
                if z.point_distance(&world.translation.vector) > radius {
                    continue;
                }
                let parry = ParryPrimitive::new(&s.primitive);
                let hit = parry3d::query::intersection_test(
                    &to_pose(&world),
                    parry.shape(),
                    &z.pose,
                    &z.cuboid,
                )
                .map(|r| r.intersecting)
                .unwrap_or(true);
                if hit {
                    let link = LINK_NAMES[s.link];
                    return Err(Violation {
                        kind: ViolationKind::Zone,
                        reason: format!(
                            "link `{link}` (shape `{}`) entered zone `{}` at {}",
                            s.name,
                            z.name,
                            deg(q)
                        ),
                        link: Some(link.to_string()),
                        shape: Some(s.name.clone()),
                        zone: Some(z.name.clone()),
                        joints: *q,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Joint angles for a message, in degrees.
fn deg(q: &Joints) -> String {
    format!(
        "({:.1}, {:.1}, {:.1}) deg",
        q[0].to_degrees(),
        q[1].to_degrees(),
        q[2].to_degrees()
    )
}
