//! The enumerated fields of the frames: the status word, the fault code and the command mode.

/// Status word of a feedback frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Status(pub u16);

impl Status {
    /// Arm power is on.
    pub const POWER: u16 = 1 << 0;
    /// Brakes are engaged (after an e-stop).
    pub const BRAKES: u16 = 1 << 1;
    /// The emergency stop is pressed.
    pub const ESTOP: u16 = 1 << 2;
    /// A fault is latched (see the fault code); motion commands are ignored until reset.
    pub const FAULT: u16 = 1 << 3;
    /// This tick applied no fresh command: the controller held the previous setpoint.
    pub const HOLDING: u16 = 1 << 4;
    /// The lamp is on.
    pub const LAMP: u16 = 1 << 5;
    /// The lamp position field holds the controller's measurement of the lamp.
    pub const LAMP_POSITION: u16 = 1 << 6;
    /// The command watchdog is armed (the host has sent a first command).
    pub const ARMED: u16 = 1 << 7;
    /// All defined bits; the others must be zero.
    pub const DEFINED: u16 = (1 << 8) - 1;

    pub fn has(self, bit: u16) -> bool {
        self.0 & bit != 0
    }
    pub fn set(&mut self, bit: u16, on: bool) {
        if on {
            self.0 |= bit;
        } else {
            self.0 &= !bit;
        }
    }
}

/// Why the controller latched a fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[repr(u8)]
pub enum FaultCode {
    None = 0,
    /// `max_lost` consecutive ticks without a command.
    CommandsLost = 1,
    /// `max_lost` consecutive ticks whose command came too late (echoing an old tick).
    CommandsLate = 2,
    /// The emergency stop was pressed.
    EStop = 3,
    /// A setpoint outside the joint limits was refused (`fault_joint` names the joint).
    JointLimit = 4,
    /// A setpoint further than the per-tick step limit from the last one was refused.
    StepLimit = 5,
    /// The host commanded a stop.
    HostStop = 6,
}

impl FaultCode {
    pub(super) fn from_u8(b: u8) -> Option<FaultCode> {
        Some(match b {
            0 => FaultCode::None,
            1 => FaultCode::CommandsLost,
            2 => FaultCode::CommandsLate,
            3 => FaultCode::EStop,
            4 => FaultCode::JointLimit,
            5 => FaultCode::StepLimit,
            6 => FaultCode::HostStop,
            _ => return None,
        })
    }
}

impl std::fmt::Display for FaultCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FaultCode::None => "no fault",
            FaultCode::CommandsLost => "commands lost (watchdog)",
            FaultCode::CommandsLate => "commands late (watchdog)",
            FaultCode::EStop => "emergency stop",
            FaultCode::JointLimit => "setpoint beyond a joint limit",
            FaultCode::StepLimit => "setpoint beyond the per-tick step limit",
            FaultCode::HostStop => "stopped by the host",
        })
    }
}

/// What a command asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Mode {
    /// Track the setpoint (encoder counts) from the next tick.
    Setpoint = 0,
    /// Keep the previous setpoint (the setpoint field is ignored).
    Hold = 1,
    /// Controlled stop at the measured position; latches [`FaultCode::HostStop`].
    Stop = 2,
    /// Clear a latched fault (not while the e-stop is pressed); hold the measured position.
    Reset = 3,
}

impl Mode {
    pub(super) fn from_u8(b: u8) -> Option<Mode> {
        Some(match b {
            0 => Mode::Setpoint,
            1 => Mode::Hold,
            2 => Mode::Stop,
            3 => Mode::Reset,
            _ => return None,
        })
    }
}
