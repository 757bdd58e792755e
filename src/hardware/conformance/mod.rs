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
//! - `report`: [`Verdict`], [`CheckOutcome`], [`ConformanceReport`] and its table.

mod checks;
mod drops;
mod faults;
mod motion;
mod probe;
mod report;

pub use report::{CheckOutcome, ConformanceReport, Verdict};

use crate::hardware::LinkError;
use probe::Probe;
use std::net::SocketAddr;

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

/// One check: its id in the table, what it checks, and the function that runs it.
type Entry = (&'static str, &'static str, probe::Check);

/// Run every check; fails only if the controller never answers a hello.
pub fn run(opts: &ConformanceOptions) -> Result<ConformanceReport, LinkError> {
    let mut probe = Probe::open(opts)?;
    let mut list: Vec<Entry> = Vec::new();
    list.extend_from_slice(checks::HANDSHAKE);
    list.extend_from_slice(drops::DROPS);
    list.extend_from_slice(faults::FAULTS);
    let mut outcomes = Vec::new();
    for (id, what, f) in list {
        outcomes.push(probe.run_check(id, what, f));
    }
    probe.motion = opts.motion;
    match opts.motion {
        Some(_) => {
            for (id, what, f) in motion::MOTION {
                outcomes.push(probe.run_check(id, what, *f));
            }
        }
        None => {
            for (id, what, _) in motion::MOTION {
                outcomes.push(CheckOutcome {
                    id,
                    what,
                    verdict: Verdict::Skipped("needs --allow-motion".into()),
                });
            }
        }
    }
    // The session checks end the session: last.
    for (id, what, f) in checks::SESSION {
        outcomes.push(probe.run_check(id, what, *f));
    }
    probe.bye();
    Ok(ConformanceReport { checks: outcomes })
}
