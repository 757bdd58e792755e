//! Geometry changes at run time: the arm segments whose length an experiment can change (the
//! paper's elongation experiment, Fig. 7) and the change in the form a simulator applies it.

use super::{ArmModel, LinkShape, Primitive, RobotError};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// An arm segment whose length can change at run time (the paper's elongation experiment).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// Shoulder to elbow (a2): moves joint 3 along the upper arm.
    UpperArm,
    /// Elbow to wrist centre (d4): moves joint 5 along the forearm.
    Forearm,
    /// Flange to lamp: moves the lamp along the gripper axis. With the wrist rigid at zero this
    /// axis continues the forearm, so it is "the last arm segment" of the paper's Fig. 7.
    Tool,
}

impl Segment {
    /// Index of the joint (into [`JOINT_NAMES`](super::JOINT_NAMES)) whose origin moves, and
    /// the radius of the extension piece added to the collision geometry when the segment grows.
    fn joint_and_radius(self) -> (usize, f64) {
        match self {
            Segment::UpperArm => (2, 0.05),
            Segment::Forearm => (4, 0.04),
            Segment::Tool => (7, 0.008),
        }
    }
}

/// A geometry change applied to the model, in the form a simulator needs to apply it too.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryChange {
    pub segment: Segment,
    /// Change of length (m), positive = longer.
    pub delta: f64,
    /// Index into [`JOINT_NAMES`](super::JOINT_NAMES) of the joint whose origin moved.
    pub joint: usize,
    /// The joint's new origin in its parent link's frame.
    pub new_origin: Isometry3<f64>,
    /// Collision geometry added to the parent link to cover the extension (none when shortened).
    pub added_shape: Option<LinkShape>,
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
