//! The arm model: the geometry the analytic forward kinematics needs (joint origins, axes and
//! limits, the rigid wrist, the collision primitives), as read from the URDF, and its geometry
//! changes at run time (a segment lengthened or shortened).

use super::{GeometryChange, LinkShape, Primitive, RobotError, Segment};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// The arm's geometry: what the analytic forward kinematics needs, read from the URDF.
#[derive(Debug, Clone)]
pub struct ArmModel {
    pub(super) source: PathBuf,
    /// Joint origins in the parent link's frame, indexed as [`JOINT_NAMES`](super::JOINT_NAMES).
    pub(super) origins: [Isometry3<f64>; 8],
    /// Rotation axes (unit, in the joint frame) of the six revolute joints.
    pub(super) axes: [Unit<Vector3<f64>>; 6],
    /// Joint position limits (rad) of the six revolute joints, from the URDF.
    pub(super) limits: [(f64, f64); 6],
    /// Effort limits (N m) and velocity limits (rad/s) from the URDF.
    pub(super) efforts: [f64; 6],
    pub(super) velocities: [f64; 6],
    /// Angles at which the wrist joints 4-6 are held rigid (rad).
    pub(super) wrist: [f64; 3],
    pub(super) shapes: Vec<LinkShape>,
    pub(super) changes: Vec<GeometryChange>,
}

impl ArmModel {
    /// The URDF file this model was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Limits (rad) of the three commanded joints.
    pub fn joint_limits(&self) -> [(f64, f64); 3] {
        [self.limits[0], self.limits[1], self.limits[2]]
    }

    /// Limits (rad) of all six joints.
    pub fn all_joint_limits(&self) -> [(f64, f64); 6] {
        self.limits
    }

    /// Effort limits (N m) of the six joints, as in the URDF.
    pub fn efforts(&self) -> [f64; 6] {
        self.efforts
    }

    /// Velocity limits (rad/s) of the six joints, as in the URDF.
    pub fn velocity_limits(&self) -> [f64; 6] {
        self.velocities
    }

    /// Angles (rad) at which wrist joints 4-6 are held.
    pub fn wrist(&self) -> [f64; 3] {
        self.wrist
    }

    /// Hold the wrist at other angles (rad); they must lie within the joint limits.
    pub fn set_wrist(&mut self, wrist: [f64; 3]) -> Result<(), RobotError> {
        for (k, &a) in wrist.iter().enumerate() {
            let (lo, hi) = self.limits[3 + k];
            if !(a.is_finite() && a >= lo && a <= hi) {
                return Err(RobotError::Geometry(format!(
                    "wrist joint {} angle {a} rad outside [{lo}, {hi}]",
                    k + 4
                )));
            }
        }
        self.wrist = wrist;
        Ok(())
    }

    /// Joint origins in the parent link frames, indexed as [`JOINT_NAMES`](super::JOINT_NAMES).
    pub fn joint_origins(&self) -> &[Isometry3<f64>; 8] {
        &self.origins
    }

    /// Rotation axes of the six revolute joints in their joint frames.
    pub fn joint_axes(&self) -> &[Unit<Vector3<f64>>; 6] {
        &self.axes
    }

    /// The collision primitives of all links (including geometry added by elongations).
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }
}

impl ArmModel {
    /// The geometry changes applied so far, in order.
    pub fn changes(&self) -> &[GeometryChange] {
        &self.changes
    }

    /// Current length of a segment (m): the distance from the moving joint's parent joint to it.
    pub fn segment_length(&self, segment: Segment) -> f64 {
        let (j, _) = segment.joint_and_radius();
        self.origins[j].translation.vector.norm()
    }

    /// Lengthen (delta > 0) or shorten a segment by moving the joint at its end along the
    /// segment, and add a collision piece covering the extension. Returns the change so that a
    /// simulator can apply the same one.
    pub fn change_segment(
        &mut self,
        segment: Segment,
        delta: f64,
    ) -> Result<GeometryChange, RobotError> {
        if !delta.is_finite() {
            return Err(RobotError::Geometry(format!(
                "segment change {delta} m is not finite"
            )));
        }
        let (j, radius) = segment.joint_and_radius();
        let old = self.origins[j].translation.vector;
        let len = old.norm();
        if len + delta < 0.02 {
            return Err(RobotError::Geometry(format!(
                "{segment:?} would be {:.1} mm long (minimum 20 mm)",
                (len + delta) * 1e3
            )));
        }
        let dir = old / len;
        let new = old + dir * delta;
        let mut new_origin = self.origins[j];
        new_origin.translation = Translation3::from(new);
        // The extension piece stops short of the lamp bulb (radius 10 mm) so that it never
        // hides the lamp it carries.
        let clearance = if segment == Segment::Tool { 0.015 } else { 0.0 };
        let piece_end = new - dir * clearance;
        let piece = (piece_end - old).dot(&dir);
        let added_shape = (delta > 0.0 && piece > 1e-3).then(|| {
            // A cylinder along the segment from the old end to the new one, on the parent link.
            let mid = (old + piece_end) / 2.0;
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &dir).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            LinkShape {
                link: j,
                name: format!("{segment:?}_extension_{}", self.changes.len()).to_lowercase(),
                local: Isometry3::from_parts(Translation3::from(mid), rot),
                primitive: Primitive::Cylinder {
                    radius,
                    half_length: delta / 2.0,
                },
            }
        });
        self.origins[j] = new_origin;
        if let Some(s) = &added_shape {
            self.shapes.push(s.clone());
        }
        let change = GeometryChange {
            segment,
            delta,
            joint: j,
            new_origin,
            added_shape,
        };
        self.changes.push(change.clone());
        Ok(change)
    }
}
