//! The rig a scenario asks for (`rig = "kinematic" | "rapier" | "hardware"`), at the rest pose.

use super::error::ExperimentError;
use crate::rig::Rig;
use crate::robot::{ArmModel, rest_pose};
use crate::safety::SafetyChecker;
use crate::scenario::{RigKind, Scenario};
use crate::sim::{KinematicArm, RapierArm};

/// Build the rig a scenario asks for, at the rest pose.
pub fn build_rig(scn: &Scenario) -> Result<Box<dyn Rig>, ExperimentError> {
    build_rig_with_model(scn, ArmModel::puma562()?)
}

/// Build the rig a scenario asks for around an arm model of one's own (another URDF), at the
/// rest pose.
pub fn build_rig_with_model(
    scn: &Scenario,
    model: ArmModel,
) -> Result<Box<dyn Rig>, ExperimentError> {
    let safety = SafetyChecker::new(scn.safety.clone());
    Ok(match scn.rig {
        RigKind::Kinematic => Box::new(KinematicArm::new(model, safety, scn.motion, rest_pose())?),
        RigKind::Rapier => Box::new(RapierArm::new(
            model,
            safety,
            scn.motion,
            scn.servo,
            rest_pose(),
        )?),
        RigKind::Hardware => Box::new(
            crate::hardware::HardwareRig::connect(model, safety, scn.motion, &scn.hardware)
                .map_err(|source| ExperimentError::Connect {
                    controller: scn.hardware.controller.clone(),
                    source: Box::new(source),
                })?,
        ),
    })
}
