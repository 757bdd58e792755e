//! `visuomotor pose`: move the arm from its rest pose to joint angles and print the result.

use anyhow::{Context, Result};
use std::path::PathBuf;
use visuomotor::experiment::build_rig_with_model;
use visuomotor::rig::move_to;
use visuomotor::robot::ArmModel;
use visuomotor::scenario::{RigKind, Scenario};

#[derive(clap::Args)]
pub struct PoseArgs {
    /// Joint angles J1,J2,J3 in degrees.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    joints: Vec<f64>,
    #[arg(long, value_enum, default_value = "rapier")]
    dynamics: RigKind,
    /// URDF to load instead of the bundled assets/puma562.urdf.
    #[arg(long)]
    urdf: Option<PathBuf>,
}

pub fn run(args: PoseArgs) -> Result<()> {
    let target = crate::joints::from_degrees(&args.joints)?;
    let model = match args.urdf {
        Some(p) => ArmModel::load(&p)?,
        None => ArmModel::puma562()?,
    };
    // The default scenario's safety, motion and servo settings are the defaults of each.
    let scenario = Scenario {
        rig: args.dynamics,
        ..Scenario::default()
    };
    let mut rig = build_rig_with_model(&scenario, model)?;
    let report = move_to(rig.as_mut(), &target).context("the move failed")?;
    let lamp = rig.lamp_truth()?;
    let out = serde_json::json!({
        "dynamics": rig.name(),
        "joints_rad": [report.joints[0], report.joints[1], report.joints[2]],
        "lamp_m": [lamp.x, lamp.y, lamp.z],
        "move_time_s": report.duration,
        "control_cycles": report.cycles,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
