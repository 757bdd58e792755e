//! The PUMA 562 model: the URDF in `assets/`, joint limits, and the analytic forward kinematics of
//! every link and of the lamp ("the well-known geometry of the robot", paper section III-D).
//!
//! The chain is read from the URDF (joint origins, axes, limits, collision primitives) and the
//! forward kinematics is the closed-form product of the joint transforms
//! `T_i = Origin_i * Rot(axis_i, q_i)`, which for this URDF equals the standard DH chain of the
//! PUMA 560 (tested against the DH formula in `tests/robot/mod.rs`).
//!
//! SI units throughout: metres, radians.
//!
//! Files: `pose` (joint angles, link and joint names, the rest pose), `model` ([`ArmModel`], and
//! [`ArmModel::change_segment`]), `urdf` (reading it from a URDF), `kinematics` (forward
//! kinematics, its inverse for positions, the DH reference), `limits` ([`MotionLimits`],
//! [`ArmModel::check_limits`]), `shape` (collision primitives), `geometry` (segment elongations:
//! [`Segment`], [`GeometryChange`]), `error` ([`RobotError`]), and the setpoint generator
//! [`trajectory`].

mod error;
mod geometry;
mod kinematics;
mod limits;
mod model;
mod pose;
mod shape;
pub mod trajectory;
mod urdf;

pub use error::RobotError;
pub use geometry::{GeometryChange, Segment};
pub use kinematics::dh_wrist_and_tool;
pub use limits::{LimitError, MotionLimits};
pub use model::ArmModel;
pub use pose::{
    GRIPPER_LINK, JOINT_NAMES, Joints, LAMP_LINK, LINK_NAMES, LinkPoses, NUM_LINKS, rest_pose,
};
pub use shape::{LinkShape, Primitive};
pub use urdf::{default_urdf_path, urdf_pose};
