//! The chain's vocabulary: the commanded joint angles, the names and indices of the links and
//! joints read from the URDF, and the arm's rest pose.

use nalgebra::{Isometry3, Vector3};

/// The three commanded joint angles (rad): waist, shoulder, elbow. The wrist is held rigid.
pub type Joints = Vector3<f64>;

/// Rest pose of the arm (rad): upper arm raised 40 deg, elbow bent (elbow-up posture), lamp in
/// front of the robot at about (0.80, -0.15, 0.53) m.
pub fn rest_pose() -> Joints {
    Joints::new(0.0, 40f64.to_radians(), -170f64.to_radians())
}

/// Links of the chain, in order. Index into [`LinkPoses`].
pub const LINK_NAMES: [&str; 9] = [
    "base_link",
    "link1",
    "link2",
    "link3",
    "link4",
    "link5",
    "link6",
    "gripper",
    "lamp",
];
/// Joints of the chain, in order: joint `i` connects link `i` to link `i + 1`.
pub const JOINT_NAMES: [&str; 8] = [
    "joint1",
    "joint2",
    "joint3",
    "joint4",
    "joint5",
    "joint6",
    "flange",
    "lamp_mount",
];
/// Index of the lamp link in [`LINK_NAMES`].
pub const LAMP_LINK: usize = 8;
/// Index of the gripper link in [`LINK_NAMES`].
pub const GRIPPER_LINK: usize = 7;
/// Number of links.
pub const NUM_LINKS: usize = 9;

/// Poses of every link frame in the base frame, indexed as [`LINK_NAMES`].
pub type LinkPoses = [Isometry3<f64>; NUM_LINKS];
