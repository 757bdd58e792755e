//! Which arm runs the experiment.

use serde::{Deserialize, Serialize};

/// Which arm runs the experiment (the scenario's `rig` key, and the CLI's `--rig` /
/// `--dynamics` values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum RigKind {
    /// Exact forward kinematics, instantaneous moves.
    Kinematic,
    /// The rapier3d multibody with joint servos.
    #[default]
    Rapier,
    /// A real controller (or its emulator) over the wire protocol of `docs/protocol.md`.
    Hardware,
}
