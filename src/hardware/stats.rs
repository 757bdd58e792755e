//! Counters of the link as the host sees it.

use serde::Serialize;

/// Counters of the link as the host sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LinkStats {
    /// Fresh feedback frames handled.
    pub feedback: u64,
    pub commands_sent: u64,
    /// Frames with a bad checksum.
    pub checksum_errors: u64,
    /// Other frames that failed to decode (length, magic, version, fields).
    pub malformed: u64,
    /// Feedback frames with a tick not newer than the last one (repeats, reordered).
    pub stale: u64,
    /// Feedback frames missing from the tick sequence.
    pub missed: u64,
    /// Frames from another address or session.
    pub foreign: u64,
    /// Setpoints sent again because the controller had not applied them.
    pub resent: u64,
    /// Commands the controller received in time but refused: the next feedback had neither
    /// their tick as `applied_tick` nor a lost tick (ignored while a fault was latched, or a
    /// setpoint beyond a limit).
    pub refused: u64,
}
