//! The wire protocol between the host (the paper's workstation "control task") and the arm's
//! controller: fixed-size little-endian frames over UDP, each with a magic number, a version, a
//! session id, a tick number and a CRC-32. `docs/protocol.md` is the normative description; this
//! module is its only implementation, and both the host backend and the emulator
//! ([`crate::emulator`]) use it.
//!
//! Decoding is strict: the length must be exactly that of the frame's kind, reserved bytes must be
//! zero, every enumerated field must hold a defined value and the checksum must match. A frame
//! that fails any test is dropped by the receiver and never acted on.
//!
//! - `frame`: the header's constants, the [`Kind`]s and the five frames ([`Frame`]).
//! - `fields`: the enumerated fields [`Status`], [`FaultCode`], [`Mode`].
//! - `encode`, `decode`: [`Frame::encode`] and the strict [`Frame::decode`] ([`DecodeError`]).
//! - `ticks`: the tick counter's wrap-around ([`next_tick`], [`tick_delta`]).
//! - `units`: encoder counts ([`EncoderScale`]) and micrometres of the lamp position.

mod decode;
mod encode;
mod fields;
mod frame;
mod ticks;
mod units;

#[cfg(test)]
mod examples;
#[cfg(test)]
mod tests;

pub use decode::DecodeError;
pub use fields::{FaultCode, Mode, Status};
pub use frame::{
    Bye, CAP_LAMP_POSITION, CRC_LEN, Command, Config, Feedback, Frame, HEADER_LEN, Hello, Kind,
    MAGIC, MAX_FRAME, VERSION,
};
pub use ticks::{is_newer, next_tick, tick_delta};
pub use units::{
    EncoderScale, PUMA_COUNTS_PER_DEGREE, from_micrometres, puma_counts_per_rad, to_micrometres,
};
