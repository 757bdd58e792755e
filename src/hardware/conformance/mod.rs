//! The conformance suite a controller implementer runs against their own controller
//! (`visuomotor conformance --controller HOST:PORT`, `docs/protocol.md`, "Conformance"): it
//! drives the documented behaviour over the wire with a client of its own (not
//! [`crate::hardware::HardwareRig`]) and gives a verdict per check.
//!
//! Safe on a real arm: by default it commands no motion (holds, stops, resets, frames that must
//! be dropped, silence). Only with [`MotionBox`] (`--allow-motion`) does it send setpoints: a
//! move inside the user's joint box at reduced speed, and setpoints beyond a limit that the
//! controller must refuse.
//!
//! - `probe`: the suite's protocol client.
//! - `checks`, `drops`, `faults`, `motion`: the checks (handshake, timing, session; receiver
//!   drop rules; faults and silence; motion and limits).
//! - `suite`: [`run`], the checks in order.
//! - `report`: [`Verdict`], [`CheckOutcome`], [`ConformanceReport`] and its table.

mod checks;
mod drops;
mod faults;
mod motion;
mod probe;
mod report;
mod suite;

pub use report::{CheckOutcome, ConformanceReport, Verdict};
pub use suite::run;

use std::net::SocketAddr;

/// One check: its id in the table, what it checks, and the function that runs it.
type Entry = (&'static str, &'static str, probe::Check);

/// The joint box and speed of the motion checks (`--allow-motion`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionBox {
    /// Lower and upper joint angles (rad) the arm may move within.
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    /// Joint speed (rad/s) of the move, at most the controller's step limit allows.
    pub speed: f64,
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ConformanceOptions {
    pub controller: SocketAddr,
    /// Local address to bind (port 0: any).
    pub bind: SocketAddr,
    /// Motion checks inside this box; `None`: no motion at all.
    pub motion: Option<MotionBox>,
}
