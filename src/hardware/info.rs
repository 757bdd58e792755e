//! What the controller said about itself in its config frame, and the link timeout that follows
//! from it.

use super::config::HardwareConfig;
use super::protocol::{self, CAP_LAMP_POSITION, EncoderScale};
use std::net::SocketAddr;

/// What the controller said about itself in its config frame, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerInfo {
    pub addr: SocketAddr,
    pub session: u32,
    /// Wall-clock tick period (s).
    pub tick_period: f64,
    /// Control cycle each setpoint stands for (s).
    pub cycle: f64,
    pub max_lost: u16,
    pub scale: EncoderScale,
    /// Joint limits the controller enforces (rad).
    pub joint_limits: [(f64, f64); 3],
    pub limits_counts: [[i32; 2]; 3],
    /// Largest setpoint change per tick (rad).
    pub max_step: [f64; 3],
    /// Whether feedback carries the lamp position.
    pub lamp_position: bool,
}

impl ControllerInfo {
    /// The controller at `addr` as its config frame `c` describes it.
    pub(super) fn from_config(addr: SocketAddr, c: &protocol::Config) -> ControllerInfo {
        let scale = EncoderScale {
            counts_per_rad: c.counts_per_rad,
        };
        ControllerInfo {
            addr,
            session: c.session,
            tick_period: c.tick_period_us as f64 / 1e6,
            cycle: c.cycle_us as f64 / 1e6,
            max_lost: c.max_lost,
            scale,
            joint_limits: scale.limits_to_rad(&c.limits),
            limits_counts: c.limits,
            max_step: std::array::from_fn(|k| c.max_step[k] as f64 / c.counts_per_rad[k]),
            lamp_position: c.capabilities & CAP_LAMP_POSITION != 0,
        }
    }
}

/// The link is lost after this long without fresh feedback (s): the configured timeout, but
/// never shorter than twice the controller's watchdog time.
pub(super) fn link_timeout(config: &HardwareConfig, info: &ControllerInfo) -> f64 {
    config
        .link_timeout
        .max(info.max_lost as f64 * info.tick_period * 2.0)
}
