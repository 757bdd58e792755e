//! The host's configuration (`[hardware]` in a scenario).

use crate::validate::{ConfigError, in_range};
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;

/// How the host reaches and supervises the controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HardwareConfig {
    /// The controller's address (IP:port).
    pub controller: String,
    /// Local address to bind (IP:port; port 0 picks one).
    pub bind: String,
    /// Time to wait for the configuration after each hello (s).
    pub hello_timeout: f64,
    /// Hellos to send before giving up.
    pub hello_attempts: u32,
    /// The link is lost when no valid fresh feedback arrives for this long (s). It is never
    /// shorter than twice the controller's watchdog time (`max_lost` ticks).
    pub link_timeout: f64,
    /// A move has settled when every joint is within this of the target (rad) ...
    pub settle_tolerance: f64,
    /// ... and moves slower than this (rad/s), measured over one control cycle.
    pub settle_speed: f64,
    /// Time allowed after the last setpoint to settle (s).
    pub settle_timeout: f64,
    /// Every motion runs at this fraction of its planned speed (0 < speed_scale <= 1): the
    /// setpoints of a move are spread over 1/speed_scale times as many control cycles. For
    /// first runs on a real arm.
    pub speed_scale: f64,
}

impl Default for HardwareConfig {
    fn default() -> Self {
        HardwareConfig {
            controller: "127.0.0.1:7362".into(),
            bind: "127.0.0.1:0".into(),
            hello_timeout: 0.25,
            hello_attempts: 8,
            link_timeout: 0.25,
            settle_tolerance: 1e-4,
            settle_speed: 2e-3,
            settle_timeout: 3.0,
            speed_scale: 1.0,
        }
    }
}

impl HardwareConfig {
    /// Check the configuration; the error names the key (relative to `[hardware]`). Returns the
    /// controller and bind addresses.
    pub fn validate(&self) -> Result<(SocketAddr, SocketAddr), ConfigError> {
        let addr = |key: &str, v: &str| {
            v.parse::<SocketAddr>().map_err(|e| {
                ConfigError::new(key, format!("`{v}` is not an IP:port address ({e})"))
            })
        };
        let controller = addr("controller", &self.controller)?;
        let bind = addr("bind", &self.bind)?;
        if controller.port() == 0 {
            return Err(ConfigError::new("controller", "the port must not be 0"));
        }
        if controller.is_ipv4() != bind.is_ipv4() {
            return Err(ConfigError::new(
                "bind",
                format!("{bind} and the controller {controller} are of different IP versions"),
            ));
        }
        for (key, v, lo, hi) in [
            ("hello_timeout", self.hello_timeout, 1e-3, 60.0),
            ("link_timeout", self.link_timeout, 1e-3, 60.0),
            ("settle_tolerance", self.settle_tolerance, 1e-9, 0.1),
            ("settle_speed", self.settle_speed, 1e-9, 10.0),
            ("settle_timeout", self.settle_timeout, 1e-3, 600.0),
        ] {
            in_range(key, v, lo, hi)?;
        }
        if !(self.speed_scale.is_finite() && self.speed_scale > 0.0 && self.speed_scale <= 1.0) {
            return Err(ConfigError::new(
                "speed_scale",
                format!("must be in (0, 1], got {}", self.speed_scale),
            ));
        }
        if !(1..=1000).contains(&self.hello_attempts) {
            return Err(ConfigError::new(
                "hello_attempts",
                format!("must be in 1..=1000, got {}", self.hello_attempts),
            ));
        }
        Ok((controller, bind))
    }
}
