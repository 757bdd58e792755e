//! Servo and simulation settings of the rapier arm: the physics rate, the joint servos' gains
//! and torque limits, and when a move counts as settled.

use crate::validate::{ConfigError, non_negative, positive};
use serde::{Deserialize, Serialize};

/// Servo and simulation settings of the rapier arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServoConfig {
    /// Physics steps per 20 ms control cycle (the physics time step is 20 ms / this).
    pub substeps: usize,
    /// Solver iterations per physics step.
    pub solver_iterations: usize,
    /// Proportional gains of joints 1-3 (N m / rad).
    pub stiffness: [f64; 3],
    /// Damping ratios of joints 1-3 (1 = critical, with `inertia`).
    pub damping_ratio: f64,
    /// Approximate joint inertias used to turn the damping ratio into gains (kg m^2).
    pub inertia: [f64; 3],
    /// Integral gain (1/s): the position target is offset by `ki * integral(error)`.
    pub integral_gain: f64,
    /// Torque limits of joints 1-3 (N m); the PUMA's peak torques by default.
    pub max_torque: [f64; 3],
    /// A move has settled when every joint error is below this (rad) ...
    pub settle_tolerance: f64,
    /// ... and every joint speed below this (rad/s).
    pub settle_speed: f64,
    /// Time allowed after the trajectory's end to settle (s).
    pub settle_timeout: f64,
}

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            substeps: 4,
            solver_iterations: 1,
            stiffness: [2.0e4, 4.0e4, 1.5e4],
            damping_ratio: 1.0,
            inertia: [3.0, 4.0, 0.8],
            integral_gain: 25.0,
            max_torque: [97.6, 186.4, 89.4],
            settle_tolerance: 1e-4,
            settle_speed: 2e-3,
            settle_timeout: 3.0,
        }
    }
}

impl ServoConfig {
    /// The motor damping of joint `k` (0-2, N m s/rad): `damping_ratio` times the critical
    /// damping `2 sqrt(stiffness inertia)` of that joint's servo.
    pub fn damping(&self, k: usize) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness[k] * self.inertia[k]).sqrt()
    }

    /// Check the configuration; the error's key is relative to the `[servo]` table
    /// (`substeps`, `stiffness`, ...).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(ConfigError::new(
                "substeps",
                format!("must be in 1..=1000, got {}", self.substeps),
            ));
        }
        if self.solver_iterations == 0 || self.solver_iterations > 100 {
            return Err(ConfigError::new(
                "solver_iterations",
                format!("must be in 1..=100, got {}", self.solver_iterations),
            ));
        }
        for k in 0..3 {
            positive("stiffness", self.stiffness[k])?;
            positive("inertia", self.inertia[k])?;
            positive("max_torque", self.max_torque[k])?;
        }
        positive("damping_ratio", self.damping_ratio)?;
        positive("settle_tolerance", self.settle_tolerance)?;
        positive("settle_speed", self.settle_speed)?;
        positive("settle_timeout", self.settle_timeout)?;
        non_negative("integral_gain", self.integral_gain)?;
        Ok(())
    }
}
