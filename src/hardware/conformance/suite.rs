//! The suite's order: handshake, drop rules, faults, then (with a motion box) the motion
//! checks, and last the checks that end the session.

use super::probe::Probe;
use super::report::{CheckOutcome, ConformanceReport, Verdict};
use super::{ConformanceOptions, Entry, checks, drops, faults, motion};
use crate::hardware::LinkError;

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
