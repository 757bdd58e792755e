//! The frames: the common header's constants, the frame kinds and their fixed sizes, and the
//! five frames with their fields (`docs/protocol.md`, "Frames").

use super::fields::{FaultCode, Mode, Status};

/// First four bytes of every frame.
pub const MAGIC: [u8; 4] = *b"PUMA";
/// Protocol version spoken by this crate.
pub const VERSION: u16 = 1;
/// Bytes of the common header (magic, version, kind, flags, session, tick).
pub const HEADER_LEN: usize = 16;
/// Bytes of the trailing CRC-32.
pub const CRC_LEN: usize = 4;
/// Size of the largest frame (a receive buffer of this size holds any valid frame).
pub const MAX_FRAME: usize = 96;

/// Frame kinds (byte 6 of the header) and their fixed sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Host -> controller: open a session.
    Hello = 1,
    /// Controller -> host: the answer to a hello (limits, encoder scale, timing).
    Config = 2,
    /// Controller -> host, every tick: encoders, status, faults, lamp position.
    Feedback = 3,
    /// Host -> controller, once per feedback: setpoint, hold, stop or reset; the lamp.
    Command = 4,
    /// Host -> controller: close the session.
    Bye = 5,
}

impl Kind {
    /// The kind's frame size in bytes, header and CRC included.
    pub const fn frame_len(self) -> usize {
        match self {
            Kind::Hello => 28,
            Kind::Config => 96,
            Kind::Feedback => 72,
            Kind::Command => 36,
            Kind::Bye => 20,
        }
    }

    pub(super) fn from_u8(b: u8) -> Option<Kind> {
        Some(match b {
            1 => Kind::Hello,
            2 => Kind::Config,
            3 => Kind::Feedback,
            4 => Kind::Command,
            5 => Kind::Bye,
            _ => return None,
        })
    }
}

/// Config capability: feedback frames carry the lamp's position.
pub const CAP_LAMP_POSITION: u16 = 1;

/// Host -> controller: open a session. The nonce comes back in the config.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hello {
    pub nonce: u32,
}

/// Controller -> host: the session's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    pub session: u32,
    /// Wall-clock period of the controller's ticks (us).
    pub tick_period_us: u32,
    /// Control cycle each setpoint stands for (us): 20 000 on the PUMA. Equal to the tick
    /// period on a real controller; an emulator running faster than real time has a shorter
    /// tick period.
    pub cycle_us: u32,
    /// Consecutive lost commands after which the controller stops with a latched fault.
    pub max_lost: u16,
    /// Capability bits ([`CAP_LAMP_POSITION`]).
    pub capabilities: u16,
    /// Encoder counts per radian of joints 1-3.
    pub counts_per_rad: [f64; 3],
    /// Joint limits (counts): `[lo, hi]` of joints 1-3.
    pub limits: [[i32; 2]; 3],
    /// Largest setpoint change per tick (counts) of joints 1-3.
    pub max_step: [i32; 3],
    /// The hello's nonce.
    pub nonce: u32,
}

/// Controller -> host, every tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Feedback {
    pub session: u32,
    pub tick: u32,
    /// Encoder readings of joints 1-3 (counts), sampled at the end of this tick.
    pub encoders: [i32; 3],
    /// The setpoint the servos track (counts).
    pub setpoint: [i32; 3],
    /// The lamp's position (micrometres, base frame) if the status has `LAMP_POSITION`.
    pub lamp_um: [i32; 3],
    pub status: Status,
    pub fault: FaultCode,
    /// Joint (1-3) the fault concerns, 0 if none.
    pub fault_joint: u8,
    /// Tick echoed by the last command the controller applied (0 before the first).
    pub applied_tick: u32,
    /// Ticks without a usable command since the session started.
    pub lost_total: u32,
    /// Ticks without a usable command in a row, up to this one.
    pub consecutive_lost: u16,
    /// Of the lost ticks, those whose command came late (saturates at 65535).
    pub late_total: u16,
}

/// Host -> controller: the answer to the feedback of tick `tick`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Command {
    pub session: u32,
    /// The tick of the feedback this command answers.
    pub tick: u32,
    pub mode: Mode,
    /// Lamp on or off (every command carries it, so a lost command loses no lamp switch).
    pub lamp: bool,
    /// Setpoint (counts), used in [`Mode::Setpoint`] and zero otherwise.
    pub setpoint: [i32; 3],
}

/// Host -> controller: end the session.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bye {
    pub session: u32,
}

/// Any frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    Hello(Hello),
    Config(Config),
    Feedback(Feedback),
    Command(Command),
    Bye(Bye),
}

impl Frame {
    pub fn kind(&self) -> Kind {
        match self {
            Frame::Hello(_) => Kind::Hello,
            Frame::Config(_) => Kind::Config,
            Frame::Feedback(_) => Kind::Feedback,
            Frame::Command(_) => Kind::Command,
            Frame::Bye(_) => Kind::Bye,
        }
    }
}
