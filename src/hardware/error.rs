//! Typed link errors: every way the protocol can fail, as the host sees it, and their conversion
//! into the rig interface's error.

use super::protocol::FaultCode;
use crate::rig::RigError;
use crate::validate::ConfigError;

/// Why the link to the controller failed or the controller stopped the arm. Converted into
/// [`RigError::Backend`] (backend `"hardware"`); [`RigError::backend`] gets it back:
/// `e.backend::<LinkError>()`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkError {
    /// A configuration (ours or the controller's) is unusable; names the key (`hardware.bind`,
    /// `motion.max_velocity[0]`).
    #[error("{0}")]
    Config(ConfigError),
    /// A socket operation failed.
    #[error("socket error ({context}): {message}")]
    Io { context: String, message: String },
    /// The controller never answered the hello.
    #[error(
        "no configuration from the controller at {addr} after {attempts} hellos ({timeout_s} s each): is it running and listening there?"
    )]
    Handshake {
        addr: String,
        attempts: u32,
        timeout_s: f64,
    },
    /// The controller speaks another protocol version.
    #[error("the controller speaks protocol version {got}, this host speaks version {ours}")]
    Version { got: u16, ours: u16 },
    /// No valid fresh feedback for too long: the link is lost.
    #[error("no feedback from the controller for {waited_s:.3} s: link lost")]
    Timeout { waited_s: f64 },
    /// Frames kept arriving but failed their checksum until the link was declared lost.
    #[error(
        "{count} frames with bad checksums and no valid feedback for {waited_s:.3} s: link lost"
    )]
    Checksum { count: u64, waited_s: f64 },
    /// Frames kept arriving but were malformed (wrong length, magic or field).
    #[error("malformed frames from the controller ({last}): link lost")]
    Malformed { last: String },
    /// The controller repeated the same feedback tick instead of advancing.
    #[error("feedback frozen at tick {tick} ({repeats} repeats): link lost")]
    FeedbackFrozen { tick: u32, repeats: u64 },
    /// More consecutive feedback frames were lost than the controller allows commands to be.
    #[error("feedback jumped from tick {from} to tick {to}")]
    SequenceGap { from: u32, to: u32 },
    /// The controller stopped the arm because our commands arrived after their tick.
    #[error(
        "the controller stopped the arm: commands arrived late {count} ticks in a row (tick {tick})"
    )]
    Late { count: u16, tick: u32 },
    /// The emergency stop was pressed.
    #[error("emergency stop pressed at the controller (tick {tick}); release it and reset")]
    EStop { tick: u32 },
    /// A setpoint beyond a joint limit or the per-tick step limit, refused by the host before
    /// sending or by the controller (which then stops with a latched fault).
    #[error("joint {joint}: {reason}")]
    LimitViolation { joint: u8, reason: String },
    /// Any other latched controller fault.
    #[error("controller fault at tick {tick}: {code}")]
    ControllerFault { code: FaultCode, tick: u32 },
    /// The host closed the link.
    #[error("the link to the controller is closed")]
    Closed,
}

impl LinkError {
    /// A failed socket operation, `context` saying which.
    pub(super) fn io(context: &str, e: std::io::Error) -> LinkError {
        LinkError::Io {
            context: context.to_string(),
            message: e.to_string(),
        }
    }

    /// Errors the controller latched and a reset can clear (the link itself is still up).
    pub fn is_resettable(&self) -> bool {
        matches!(
            self,
            LinkError::Late { .. }
                | LinkError::EStop { .. }
                | LinkError::LimitViolation { .. }
                | LinkError::ControllerFault { .. }
                | LinkError::SequenceGap { .. }
        )
    }
}

impl From<LinkError> for RigError {
    fn from(e: LinkError) -> Self {
        RigError::from_backend("hardware", e)
    }
}
