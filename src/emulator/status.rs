//! What the emulator tells: its state after a tick, one tick of its log, and the report when it
//! ends.

use super::controller::Emulator;
use super::injection::InjectedFaults;
use crate::hardware::TimingReport;
use crate::hardware::protocol::{FaultCode, Mode, Status};
use crate::robot::Joints;
use serde::Serialize;

/// The emulator's state after a tick.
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

impl Emulator {
    /// The state after the latest tick.
    pub(super) fn status(&self) -> EmulatorStatus {
        let (q, _) = self.arm.state();
        let sp = self.scale.to_rad(&self.setpoint);
        EmulatorStatus {
            tick: self.tick,
            joints: [q[0], q[1], q[2]],
            setpoint: [sp[0], sp[1], sp[2]],
            status: self.last_status.0,
            fault: self.fault,
            fault_joint: self.fault_joint,
            session_active: self.session.is_some(),
            sessions: self.sessions,
            lost_total: self.lost_total,
            late_total: self.late_total,
            consecutive_lost: self.consecutive_lost,
            commands_applied: self.commands_applied,
            setpoints_applied: self.setpoints_applied,
            refused_commands: self.refused,
            max_setpoint_travel: self.max_travel,
            rejected_frames: self.rejected,
            rejected_checksum: self.rejected_checksum,
            foreign_frames: self.foreign,
            late_frames: self.late_frames,
            injected: self.injected,
            overruns: self.overruns,
        }
    }
}
