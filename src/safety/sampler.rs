//! Set-target mode's sampler (section III-C): joint angles drawn uniformly in one posture family,
//! kept when the lamp lies in the workspace and the pose is safe.

use super::SafetyChecker;
use crate::robot::{ArmModel, Joints};
use crate::validate::{self, ConfigError};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Settings of the set-target sampler.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SamplerConfig {
    /// Joint ranges (rad), `[min, max]` per joint, sampled uniformly (section III-C).
    /// Default: the elbow-up posture family in front of the robot, q1 in [-50, 50] deg, q2 in
    /// [-40, 100] deg, q3 in [-225, -95] deg. Uniform sampling over the full joint ranges would
    /// mix inverse-kinematics branches (elbow up and down, shoulder left and right) that put the
    /// lamp at the same image point; averaging the outputs of neighbouring units from different
    /// branches is meaningless and learning stalls.
    pub joint_ranges: [[f64; 2]; 3],
    /// Draws allowed for one sample before giving up (an absurdly low acceptance rate means a
    /// configuration error). Default 2000.
    pub max_draws: usize,
}

impl Default for SamplerConfig {
    fn default() -> Self {
        let r = |a: f64, b: f64| [a.to_radians(), b.to_radians()];
        SamplerConfig {
            joint_ranges: [r(-50.0, 50.0), r(-40.0, 100.0), r(-225.0, -95.0)],
            max_draws: 2000,
        }
    }
}

impl SamplerConfig {
    /// Check the configuration; the error names the bad key, relative to this table
    /// (`joint_ranges[0]`, `max_draws`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (k, r) in self.joint_ranges.iter().enumerate() {
            validate::ordered(&format!("joint_ranges[{k}]"), *r)?;
        }
        if self.max_draws == 0 {
            return Err(ConfigError::new("max_draws", "must be at least 1"));
        }
        Ok(())
    }
}

/// The sampler gave up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no safe target with the lamp in the workspace in {draws} draws (acceptance so far {:.2}% of {total} draws): check sampler.joint_ranges and safety.workspace", 100.0 * *accepted as f64 / (*total).max(1) as f64
)]
pub struct SampleError {
    pub draws: usize,
    pub accepted: u64,
    pub total: u64,
}

/// Set-target mode's sampler: joint angles uniform in the configured ranges, kept if the lamp
/// lies in the workspace and the pose passes [`SafetyChecker::check_pose`]. Seeded and
/// serialisable, so an experiment can resume it bit-identically.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TargetSampler {
    config: SamplerConfig,
    rng: ChaCha8Rng,
    draws: u64,
    accepted: u64,
}

impl TargetSampler {
    pub fn new(config: SamplerConfig, seed: u64) -> Self {
        TargetSampler {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            draws: 0,
            accepted: 0,
        }
    }

    /// Draw one set-target pose.
    pub fn sample(
        &mut self,
        model: &ArmModel,
        checker: &SafetyChecker,
    ) -> Result<Joints, SampleError> {
        let r = self.config.joint_ranges;
        for _ in 0..self.config.max_draws {
            self.draws += 1;
            let q = Joints::from_fn(|k, _| self.rng.random_range(r[k][0]..r[k][1]));
            if checker.workspace().contains(&model.lamp_position(&q))
                && checker.check_pose(model, &q).is_ok()
            {
                self.accepted += 1;
                return Ok(q);
            }
        }
        Err(SampleError {
            draws: self.config.max_draws,
            accepted: self.accepted,
            total: self.draws,
        })
    }

    /// Fraction of draws kept so far.
    pub fn acceptance_rate(&self) -> f64 {
        self.accepted as f64 / self.draws.max(1) as f64
    }

    /// Draws so far.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Samples returned so far.
    pub fn accepted(&self) -> u64 {
        self.accepted
    }

    pub fn config(&self) -> &SamplerConfig {
        &self.config
    }

    /// The random stream and the counters (for a run's checkpoint; the configuration comes
    /// from the scenario).
    pub fn stream(&self) -> SamplerStream {
        SamplerStream {
            rng: self.rng.clone(),
            draws: self.draws,
            accepted: self.accepted,
        }
    }

    /// A sampler of `config` that goes on from a saved stream.
    pub fn resume(config: SamplerConfig, stream: SamplerStream) -> Self {
        TargetSampler {
            config,
            rng: stream.rng,
            draws: stream.draws,
            accepted: stream.accepted,
        }
    }
}

/// A [`TargetSampler`]'s random stream and counters: all of its state but the configuration,
/// which comes from the scenario (the checkpoint holds the scenario too, so the stream does not
/// repeat it). In JSON (`checkpoint.json`'s `sampler`) only integers: the ChaCha8 `seed` (32
/// bytes), `stream` and `word_pos`, and the counters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerStream {
    pub rng: ChaCha8Rng,
    pub draws: u64,
    pub accepted: u64,
}
