//! The arm model: the geometry the analytic forward kinematics needs (joint origins, axes and
//! limits, the rigid wrist, the collision primitives), as read from the URDF.

use super::{GeometryChange, LinkShape, RobotError};
use nalgebra::{Isometry3, Unit, Vector3};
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
