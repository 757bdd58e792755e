//! The hardware backend: drive a real arm controller over a documented UDP protocol
//! (`docs/protocol.md`), as the paper's workstation drove the PUMA's Mark III controller through
//! RCCL/RCI (section III-A): the controller sets the 20 ms clock, the host answers each feedback
//! frame with a command echoing its tick, and a lost or late answer makes the controller hold;
//! several in a row make it stop with a latched fault.
//!
//! - [`protocol`]: frames, encoding, strict decoding, encoder scale; [`crc32`] their checksum.
//! - [`HardwareRig`]: the host side, an implementation of [`crate::rig::Rig`]: the session's
//!   opening (`handshake`), the control task that answers every feedback (`control`,
//!   `move_step`, `link_watch`) and the state it shares with the rig (`shared`).
//! - [`conformance`]: the suite a controller implementer runs against their controller.
//! - [`LinkError`]: every way the link can fail, converted into
//!   [`crate::rig::RigError::Backend`].
//!
//! The controller emulator that serves this protocol from the rapier arm is a module of its
//! own, [`crate::emulator`]: this module knows nothing of the simulator.
//!
//! Cameras on the hardware path: the controller may report the lamp's position in every
//! feedback frame (the emulator reports the simulator's truth). [`LampSource`] is what
//! simulated cameras render from; on a real installation real cameras replace them and no lamp
//! position is needed from the controller.

mod config;
pub mod conformance;
mod control;
mod crc;
mod error;
mod handshake;
mod hardware_rig;
mod info;
mod lamp;
mod link_watch;
mod move_step;
pub mod protocol;
mod reading;
mod shared;
mod stats;
mod timing;

pub use config::HardwareConfig;
pub use crc::crc32;
pub use error::LinkError;
pub use hardware_rig::HardwareRig;
pub use info::ControllerInfo;
pub use lamp::LampSource;
pub use reading::Reading;
pub use stats::LinkStats;
pub(crate) use timing::CycleTimer;
pub use timing::{JitterStats, TimingReport};
