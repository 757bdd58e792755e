//! Limits of the commanded joints: the velocity and acceleration limits of a move, and the check
//! of commanded angles against the URDF's position limits.

use super::{ArmModel, Joints};
use serde::{Deserialize, Serialize};

/// Velocity and acceleration limits of the commanded joints (rad/s, rad/s^2). Either may be
/// left out of a scenario's `[motion]` (then its default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotionLimits {
    pub max_velocity: [f64; 3],
    pub max_acceleration: [f64; 3],
}

impl Default for MotionLimits {
    /// Half the PUMA's rated joint speeds, and accelerations that reach them in about 0.3 s:
    /// conservative, as RCCL trajectories for learning trials were.
    fn default() -> Self {
        MotionLimits {
            max_velocity: [0.95, 0.75, 1.2],
            max_acceleration: [3.0, 2.5, 4.0],
        }
    }
}

/// A commanded joint angle that the arm cannot take. `joint` counts from 1 (joint 1 is the
/// waist); angles are in rad, the message gives them in degrees.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// The command is NaN or infinite.
    #[error("joint {joint} command is not a number ({value})")]
    NotANumber { joint: usize, value: f64 },
    /// The command lies outside the joint's limits `[min, max]`.
    #[error(
        "joint {joint} command {:.3} deg outside its limits [{:.1}, {:.1}] deg",
        .value.to_degrees(),
        .min.to_degrees(),
        .max.to_degrees()
    )]
    OutsideLimits {
        joint: usize,
        value: f64,
        min: f64,
        max: f64,
    },
}

impl ArmModel {
    /// Check that commanded angles are finite and inside the joint limits; the error names the
    /// joint, the value and the limits in degrees.
    pub fn check_limits(&self, q: &Joints) -> Result<(), LimitError> {
        for k in 0..3 {
            let (lo, hi) = self.limits[k];
            if !q[k].is_finite() {
                return Err(LimitError::NotANumber {
                    joint: k + 1,
                    value: q[k],
                });
            }
            if q[k] < lo || q[k] > hi {
                return Err(LimitError::OutsideLimits {
                    joint: k + 1,
                    value: q[k],
                    min: lo,
                    max: hi,
                });
            }
        }
        Ok(())
    }
}
