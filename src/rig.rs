//! The rig trait: "command joint angles, wait for the move, read encoders and the lamp's true
//! position". The rapier arm, the kinematic arm and the hardware backend implement it, so the
//! experiment loop never knows which one it drives.
//!
//! The safe path is the only path: [`Rig::execute`] takes a [`CheckedMotion`], which only
//! [`crate::safety::SafetyChecker::check`] can make, and a rig refuses one that was checked from
//! another start pose or against another geometry. [`move_to`] does both steps.
//!
//! - `rig.rs` (this file): the [`Rig`] trait, [`MoveReport`], [`move_to`], [`verify_fresh`].
//! - `rig/error.rs`: [`RigError`], every way a move can fail.
//! - `rig/state.rs`: [`RigState`], a rig's state between trials, for a run's checkpoint.

use crate::robot::{ArmModel, GeometryChange, Joints, LinkPoses, MotionLimits, Segment};
use crate::safety::{CheckedMotion, SafetyChecker};
use nalgebra::Point3;

mod error;
mod state;

pub use error::RigError;
pub use state::RigState;

/// What a finished move reports.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveReport {
    /// Encoder readings after the move (rad).
    pub joints: Joints,
    /// Time the move took, from the first setpoint until settled (s; simulated or real).
    pub duration: f64,
    /// Control cycles (20 ms) the move took.
    pub cycles: usize,
}

/// A robot arm the experiment can drive.
pub trait Rig: Send {
    /// A short name for reports ("kinematic", "rapier", "hardware").
    fn name(&self) -> &'static str;
    /// The arm's geometry as the rig knows it (for the simulators: the true one).
    fn model(&self) -> &ArmModel;
    /// Velocity and acceleration limits of the setpoint generator.
    fn motion_limits(&self) -> MotionLimits;
    /// The checker every motion must pass.
    fn safety(&self) -> &SafetyChecker;
    /// Read the joint encoders (rad): the only truth a real arm gives.
    fn encoders(&mut self) -> Result<Joints, RigError>;
    /// Every link posed by the model's forward kinematics at the encoder readings: the arm as
    /// the cameras see it (what may hide the lamp). Reads the encoders once; a rig that knows
    /// its poses already (the kinematic arm, between moves) gives them without recomputing.
    fn link_poses(&mut self) -> Result<LinkPoses, RigError> {
        let q = self.encoders()?;
        Ok(self.model().link_poses(&q))
    }
    /// Execute a checked motion and wait until the arm has settled.
    fn execute(&mut self, motion: &CheckedMotion) -> Result<MoveReport, RigError>;
    /// The lamp's true position (m, base frame): the simulator's truth, or on hardware the
    /// known geometry evaluated at the encoder readings (paper section III-D).
    fn lamp_truth(&mut self) -> Result<Point3<f64>, RigError>;
    /// Switch the lamp on or off (the detector's on/off test needs both).
    fn set_lamp(&mut self, on: bool) -> Result<(), RigError>;
    /// Whether the lamp is on.
    fn lamp_on(&self) -> bool;
    /// Change a segment's length at run time; the returned change is the true new geometry.
    fn change_segment(&mut self, segment: Segment, delta: f64) -> Result<GeometryChange, RigError>;
    /// Total time spent in moves so far (s).
    fn elapsed(&self) -> f64;
    /// The rig's state between trials, for a run's checkpoint; None when it has none that can
    /// be saved (the real arm: its state is the arm's own). The geometry changes are not in it:
    /// a run rebuilds the rig with its model's changes, then restores the state.
    fn save_state(&self) -> Option<RigState> {
        None
    }
    /// Put the rig (built for the same scenario, its geometry changes applied) into a state
    /// that [`Rig::save_state`] of the same kind of rig gave.
    fn restore_state(&mut self, state: &RigState) -> Result<(), RigError> {
        let _ = state;
        Err(RigError::Unsupported(format!(
            "the {} rig cannot restore a saved state",
            self.name()
        )))
    }
}

/// Check a motion from the current encoder readings to `target` and execute it.
pub fn move_to(rig: &mut dyn Rig, target: &Joints) -> Result<MoveReport, RigError> {
    let from = rig.encoders()?;
    let motion = rig
        .safety()
        .check(rig.model(), &from, target, &rig.motion_limits())?;
    rig.execute(&motion)
}

/// Tolerance (rad) between a motion's checked start and the encoders when it is executed.
pub const START_TOLERANCE: f64 = 2e-3;

/// Verify that `motion` was checked for this start pose and this geometry (used by every rig).
pub fn verify_fresh(
    model: &ArmModel,
    encoders: &Joints,
    motion: &CheckedMotion,
) -> Result<(), RigError> {
    if motion.geometry_revision() != model.changes().len() {
        return Err(RigError::StaleCheck(format!(
            "checked against geometry revision {}, the arm is at revision {}",
            motion.geometry_revision(),
            model.changes().len()
        )));
    }
    let d = (motion.trajectory().from - encoders).amax();
    if d > START_TOLERANCE {
        return Err(RigError::StaleCheck(format!(
            "checked from a pose {:.3} deg away from the encoders",
            d.to_degrees()
        )));
    }
    Ok(())
}
