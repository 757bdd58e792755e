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
//! - `options`: what to run ([`ConformanceOptions`], the motion box [`MotionBox`]).
//! - `probe`: the suite's protocol client.
//! - `checks`, `drops`, `faults`, `motion`: the checks (handshake, timing, session; receiver
//!   drop rules; faults and silence; motion and limits).
//! - `suite`: [`run`], the checks in order.
//! - `report`: [`Verdict`], [`CheckOutcome`], [`ConformanceReport`] and its table.

mod checks;
mod drops;
mod faults;
mod motion;
mod options;
mod probe;
mod report;
mod suite;

pub use options::{ConformanceOptions, MotionBox};
pub use report::{CheckOutcome, ConformanceReport, Verdict};
pub use suite::run;

/// One check: its id in the table, what it checks, and the function that runs it.
type Entry = (&'static str, &'static str, probe::Check);
