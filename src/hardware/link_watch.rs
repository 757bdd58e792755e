//! The control task's view of the link's health: when the last fresh feedback came and what
//! kept the next one away, for the error when the link is lost.

use super::error::LinkError;
use std::time::Instant;

/// The problem that kept the last valid feedback away, for the error when the link is lost.
pub(super) enum Trouble {
    Silence,
    Checksum,
    Malformed(String),
    Frozen(u32, u64),
}

/// The control task's view of the link's health.
pub(super) struct LinkWatch {
    pub(super) last_fresh: Instant,
    /// Tick and arrival of the last fresh feedback.
    pub(super) last: Option<(u32, Instant)>,
    pub(super) trouble: Trouble,
    pub(super) checksum_run: u64,
}

impl LinkWatch {
    /// A watch started now, with no feedback yet.
    pub(super) fn new() -> LinkWatch {
        LinkWatch {
            last_fresh: Instant::now(),
            last: None,
            trouble: Trouble::Silence,
            checksum_run: 0,
        }
    }

    pub(super) fn error(&self, waited_s: f64) -> LinkError {
        match &self.trouble {
            Trouble::Silence => LinkError::Timeout { waited_s },
            Trouble::Checksum => LinkError::Checksum {
                count: self.checksum_run,
                waited_s,
            },
            Trouble::Malformed(m) => LinkError::Malformed { last: m.clone() },
            Trouble::Frozen(tick, repeats) => LinkError::FeedbackFrozen {
                tick: *tick,
                repeats: *repeats,
            },
        }
    }
}
