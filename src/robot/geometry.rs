//! Geometry changes at run time: the arm segments whose length an experiment can change (the
//! paper's elongation experiment, Fig. 7) and the change in the form a simulator applies it
//! (made by [`super::ArmModel::change_segment`], in `model.rs`, which keeps them).

use super::LinkShape;
use nalgebra::Isometry3;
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
    pub(super) fn joint_and_radius(self) -> (usize, f64) {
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
