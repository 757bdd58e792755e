//! What the emulator injects: which datagrams it touches, at what rates, and when it freezes
//! the feedback or presses the e-stop (the `[faults]` table of its configuration).

use crate::validate::{ConfigError, in_range};
use serde::{Deserialize, Serialize};

/// Which datagrams fault injection touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FaultDirection {
    /// Frames from the host and frames to the host.
    #[default]
    Both,
    /// Only frames from the host (as if lost on the way in).
    Inbound,
    /// Only frames to the host.
    Outbound,
}

/// Faults the emulator injects. Rates are probabilities per datagram; times are seconds of wall
/// time after the session's hello.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// Seed of the fault RNG.
    pub seed: u64,
    pub direction: FaultDirection,
    /// Probability that a datagram is dropped.
    pub drop_rate: f64,
    /// Delay (s) given to a delayed datagram.
    pub delay: f64,
    /// Probability that a datagram is delayed by `delay`.
    pub delay_rate: f64,
    /// Probability that a datagram is held back and delivered after the next one.
    pub reorder_rate: f64,
    /// Probability that one to three bits of a datagram are flipped.
    pub corrupt_rate: f64,
    /// From this time on the controller repeats its last feedback frame unchanged.
    pub freeze_feedback_at: Option<f64>,
    /// At this time the e-stop is pressed (and stays pressed).
    pub estop_at: Option<f64>,
}

impl Default for FaultConfig {
    fn default() -> Self {
        FaultConfig {
            seed: 0,
            direction: FaultDirection::Both,
            drop_rate: 0.0,
            delay: 0.0,
            delay_rate: 0.0,
            reorder_rate: 0.0,
            corrupt_rate: 0.0,
            freeze_feedback_at: None,
            estop_at: None,
        }
    }
}

impl FaultConfig {
    /// Check the configuration; the error names the key (relative to `[faults]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (name, v) in [
            ("drop_rate", self.drop_rate),
            ("delay_rate", self.delay_rate),
            ("reorder_rate", self.reorder_rate),
            ("corrupt_rate", self.corrupt_rate),
        ] {
            in_range(name, v, 0.0, 1.0)?;
        }
        if !(self.delay.is_finite() && (0.0..=10.0).contains(&self.delay)) {
            return Err(ConfigError::new(
                "delay",
                format!("must be in [0, 10] s, got {}", self.delay),
            ));
        }
        if self.delay_rate > 0.0 && self.delay == 0.0 {
            return Err(ConfigError::new("delay", "must be > 0 when delay_rate is"));
        }
        for (name, v) in [
            ("freeze_feedback_at", self.freeze_feedback_at),
            ("estop_at", self.estop_at),
        ] {
            if let Some(t) = v
                && !(t.is_finite() && t >= 0.0)
            {
                return Err(ConfigError::new(
                    name,
                    format!("must be a time >= 0 s, got {t}"),
                ));
            }
        }
        Ok(())
    }
}
