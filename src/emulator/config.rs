//! The emulator's configuration (a TOML file for `visuomotor emulate-controller --config`).

use super::faults::FaultConfig;
use super::misbehave::Misbehaviour;
use crate::hardware::protocol;
use crate::robot::trajectory::CONTROL_CYCLE;
use crate::sim::ServoConfig;
use crate::validate::ConfigError;
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;

/// The emulator's configuration (a TOML file for `visuomotor emulate-controller --config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmulatorConfig {
    /// Address to listen on. Port 0 picks a free port.
    pub listen: String,
    /// Allow a non-loopback listen address.
    pub allow_remote: bool,
    /// Wall-clock tick period (s): 0.020 for real time, shorter to run faster than real time.
    pub tick_period: f64,
    /// Consecutive lost commands after which the arm stops with a latched fault.
    pub max_lost_cycles: u16,
    /// Encoder resolution of joints 1-3 (counts/rad); the PUMA's by default.
    pub counts_per_rad: [f64; 3],
    /// Joint speeds (rad/s) that bound the setpoint change per tick: the PUMA's rated speeds.
    pub max_joint_speed: [f64; 3],
    /// Joint limits (rad) enforced by the controller; the URDF's by default.
    pub joint_limits: Option<[[f64; 2]; 3]>,
    /// Report the simulated lamp position in every feedback frame.
    pub report_lamp_position: bool,
    /// Start pose (rad); the simulator's rest pose by default.
    pub start: Option<[f64; 3]>,
    /// URDF to load instead of the bundled one.
    pub urdf: Option<std::path::PathBuf>,
    /// Stop after this long (s) in any case.
    pub max_seconds: f64,
    /// Stop when the first session ends (bye).
    pub once: bool,
    /// Seed of the session ids. None (the default): drawn from the operating system's
    /// randomness, so that a host left over from an earlier run cannot pass the session check.
    /// Set it only where a test needs reproducible ids.
    pub session_seed: Option<u64>,
    /// The tick counter's value before the first tick (the first feedback has the tick after
    /// it). Tests start it near `u32::MAX` to cross the wrap-around.
    pub start_tick: u32,
    /// Rules to break on purpose (`--misbehave`), for testing the conformance suite.
    pub misbehave: Vec<Misbehaviour>,
    pub servo: ServoConfig,
    pub faults: FaultConfig,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            listen: "127.0.0.1:7362".into(),
            allow_remote: false,
            tick_period: CONTROL_CYCLE,
            max_lost_cycles: 5,
            counts_per_rad: protocol::puma_counts_per_rad(),
            max_joint_speed: [1.9, 1.5, 2.4],
            joint_limits: None,
            report_lamp_position: true,
            start: None,
            urdf: None,
            max_seconds: 3600.0,
            once: false,
            session_seed: None,
            start_tick: 0,
            misbehave: Vec::new(),
            servo: ServoConfig::default(),
            faults: FaultConfig::default(),
        }
    }
}

impl EmulatorConfig {
    /// Check the configuration; the error names the key (relative to the configuration file:
    /// `listen`, `faults.drop_rate`). Returns the listen address.
    pub fn validate(&self) -> Result<SocketAddr, ConfigError> {
        let addr: SocketAddr = self.listen.parse().map_err(|e| {
            ConfigError::new(
                "listen",
                format!("`{}` is not an IP:port address ({e})", self.listen),
            )
        })?;
        if !addr.ip().is_loopback() && !self.allow_remote {
            return Err(ConfigError::new(
                "listen",
                format!("{addr} is not a loopback address; set allow_remote to listen there"),
            ));
        }
        if !(self.tick_period.is_finite() && (0.0005..=1.0).contains(&self.tick_period)) {
            return Err(ConfigError::new(
                "tick_period",
                format!("must be in [0.0005, 1] s, got {}", self.tick_period),
            ));
        }
        if self.max_lost_cycles == 0 {
            return Err(ConfigError::new("max_lost_cycles", "must be at least 1"));
        }
        self.validate_joints()?;
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return Err(ConfigError::new(
                "max_seconds",
                format!("must be positive, got {}", self.max_seconds),
            ));
        }
        self.servo.validate().map_err(|e| e.under("servo"))?;
        self.faults.validate().map_err(|e| e.under("faults"))?;
        Ok(addr)
    }

    /// The per-joint keys: encoder resolution, speed, limits.
    fn validate_joints(&self) -> Result<(), ConfigError> {
        for k in 0..3 {
            let c = self.counts_per_rad[k];
            if !(c.is_finite() && (1.0..=1e8).contains(&c)) {
                return Err(ConfigError::new(
                    format!("counts_per_rad[{k}]"),
                    format!("must be in [1, 1e8], got {c}"),
                ));
            }
            let v = self.max_joint_speed[k];
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(
                    format!("max_joint_speed[{k}]"),
                    format!("must be positive, got {v}"),
                ));
            }
            if let Some(l) = self.joint_limits
                && !(l[k][0].is_finite() && l[k][1].is_finite() && l[k][0] < l[k][1])
            {
                return Err(ConfigError::new(
                    format!("joint_limits[{k}]"),
                    format!("must be [lo, hi] with lo < hi, got {:?}", l[k]),
                ));
            }
        }
        Ok(())
    }
}
