//! Misbehaviour on purpose (`emulate-controller --misbehave NAME`): each breaks one rule of
//! `docs/protocol.md` (a receiver drop rule, a row of the fault precedence, or one of the fixed
//! defects), so that the conformance suite (`visuomotor conformance`) is known to catch it.

use serde::{Deserialize, Serialize};

/// One rule the emulator breaks on purpose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Misbehaviour {
    // ---- receiver drop rules: the emulator acts on a frame it must drop ----
    /// Accept frames with a bad CRC.
    IgnoreCrc,
    /// Accept frames with another magic number.
    IgnoreMagic,
    /// Accept frames of another protocol version.
    IgnoreVersion,
    /// Accept a frame longer or shorter than its kind (cut or padded).
    IgnoreLength,
    /// Accept an unknown kind byte of a command-sized frame as a command.
    AcceptUnknownKind,
    /// Accept a non-zero flags byte.
    IgnoreFlags,
    /// Accept non-zero reserved bytes.
    IgnoreReserved,
    /// Accept an undefined command mode (as a hold, its setpoint ignored).
    AcceptBadMode,
    /// Accept a lamp byte other than 0 or 1 (as on).
    AcceptBadLamp,
    /// Accept a hold, stop or reset that carries a non-zero setpoint.
    AcceptHoldSetpoint,
    /// Accept a hello with a non-zero session or tick.
    AcceptBadHello,
    /// Accept a bye with a non-zero tick.
    AcceptBadBye,
    /// Accept commands and byes of another session id.
    AcceptOtherSession,
    /// Accept commands and byes from another address than the session's host.
    AcceptOtherAddress,
    /// Apply a command that echoes an older tick.
    AcceptStaleTick,
    /// Apply a command that echoes a tick not yet sent.
    AcceptFutureTick,
    /// Of two commands for the same tick, apply the last.
    LastCommandWins,
    // ---- fault precedence ----
    /// A later fault replaces the one latched.
    Relatch,
    /// Apply setpoints and holds while a fault is latched.
    ApplyWhileFaulted,
    /// Advance `applied_tick` for commands ignored while a fault is latched (issue 18, point 2).
    AppliedTickWhileFaulted,
    /// Check the step limit before the joint limits.
    StepBeforeJointLimit,
    /// Name the last offending joint instead of the first.
    NameLastJoint,
    /// Never latch a fault when commands stop coming.
    NoLatchOnSilence,
    /// Latch "commands lost" where the last lost tick had a late command.
    LostForLate,
    /// Do not latch a fault on a stop command.
    StopNoLatch,
    // ---- the fixed defects ----
    /// Hold the measured position unclamped on reset and stop (issue 18, point 3).
    ResetNoClamp,
    /// The same session id for every session (issue 18, point 7).
    FixedSession,
}

impl Misbehaviour {
    /// The name on the command line (`ignore-crc`).
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .map(|v| v.get_name().to_string())
            .unwrap_or_default()
    }

    /// Every misbehaviour.
    pub fn all() -> &'static [Misbehaviour] {
        <Misbehaviour as clap::ValueEnum>::value_variants()
    }
}
