//! What the emulator tells: its counts ([`EmulatorCounts`], fault injection's among them), its
//! state after a tick (built from the counts by the emulator, `controller.rs`), one tick of its
//! log, and the report when it ends.

use crate::hardware::TimingReport;
use crate::hardware::protocol::{FaultCode, Mode, Status};
use crate::robot::Joints;
use serde::Serialize;

/// Counts of what fault injection did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct InjectedFaults {
    pub dropped: u64,
    pub delayed: u64,
    pub reordered: u64,
    pub corrupted: u64,
}

/// What the emulator counts: since it started, except `lost_total`, `late_total` and
/// `consecutive_lost`, which are the session's (as its feedback frames report them). Kept by
/// the emulator as this one value and copied whole into each [`EmulatorStatus`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct EmulatorCounts {
    /// Sessions opened.
    pub sessions: u32,
    pub lost_total: u32,
    pub late_total: u16,
    pub consecutive_lost: u16,
    /// Commands carried out (any mode).
    pub commands_applied: u64,
    /// Setpoint commands tracked: 0 means the host commanded no motion.
    pub setpoints_applied: u64,
    /// Commands in time but refused (ignored while a fault was latched, beyond a limit).
    pub refused_commands: u64,
    /// Largest distance (rad, any joint) of the setpoint from the start pose so far.
    pub max_setpoint_travel: f64,
    /// Frames that failed to decode (bad checksum, length, magic, version, field).
    pub rejected_frames: u64,
    /// Of those, frames with a bad checksum.
    pub rejected_checksum: u64,
    /// Valid frames from another host or session, ignored.
    pub foreign_frames: u64,
    /// Commands that came after their tick, ignored.
    pub late_frames: u64,
    pub injected: InjectedFaults,
    /// Ticks that started more than one period late (the schedule was re-anchored).
    pub overruns: u64,
}

/// The emulator's state after a tick: where the arm is, the status word, the latched fault and
/// the [`EmulatorCounts`] (in JSON, the counts' keys sit beside the others, as one object).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmulatorStatus {
    pub tick: u32,
    /// True joint angles (rad).
    pub joints: [f64; 3],
    /// The setpoint the servos track (rad).
    pub setpoint: [f64; 3],
    pub status: u16,
    pub fault: FaultCode,
    pub fault_joint: u8,
    pub session_active: bool,
    #[serde(flatten)]
    pub counts: EmulatorCounts,
}

impl EmulatorStatus {
    pub fn status_word(&self) -> Status {
        Status(self.status)
    }
}

/// One tick of the emulator's log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    pub tick: u32,
    /// The command applied this tick, if any.
    pub command: Option<Mode>,
    /// Setpoint tracked during this tick (rad).
    pub setpoint: Joints,
    /// True joint angles at the end of the tick (rad).
    pub joints: Joints,
    pub status: Status,
    pub fault: FaultCode,
}

/// What a finished emulator reports.
#[derive(Debug, Clone, Serialize)]
pub struct EmulatorReport {
    pub ticks: u64,
    pub timing: TimingReport,
    pub status: EmulatorStatus,
}
