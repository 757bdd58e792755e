//! Simulated arms that implement [`crate::rig::Rig`]: the rapier3d multibody PUMA with joint
//! servos ([`RapierArm`], configured by [`ServoConfig`]) and a fast kinematic arm
//! ([`KinematicArm`]) whose moves are exact and instantaneous in wall time (their simulated
//! duration is the trajectory's). Each saves its state between trials as a
//! [`crate::rig::RigState`], for a run's checkpoint.

mod kinematic_arm;
mod rapier_arm;
mod servo;
mod weld;

pub use kinematic_arm::KinematicArm;
pub use rapier_arm::RapierArm;
pub use servo::ServoConfig;
