//! What a run of a scenario needs of the machine, estimated before anything is allocated, so
//! that a size the machine cannot hold (`units = 100000000`) is refused up front with the
//! estimate instead of being discovered by the allocator after minutes.
//!
//! Whether a machine holds a run is not a property of the scenario file: reading and checking
//! a file ([`Scenario::load`], `visuomotor check`) never refuses a size, so that a file valid on
//! a login node is valid on the compute node. The run asks, on the machine that runs it:
//! [`Scenario::check_memory`] with [`physical_memory`] (`visuomotor run` before anything is
//! written, each Slurm task on its node, the library's run); `visuomotor check` prints the
//! estimate and a warning when this machine would refuse it.

use super::spec::Scenario;
use crate::learn::LearnerConfig;
use crate::validate::ConfigError;

/// Peak bytes per unit of a learner: the unit itself (`w`, `θ`, `A`: 19 floats), the ranking
/// and recall buffers, and at the end `learner_state.json` built in memory (the state's records
/// and their JSON text, about 450 bytes per unit). Measured: 756 bytes per unit (maximum
/// resident size of a 2-trial kinematic run with 10^6 units, neural gas and SOM alike, less
/// that of a run with 10 units); rounded up.
pub const BYTES_PER_UNIT: u64 = 800;

/// Bytes per trial held for the whole run (the fine-move-1 moving average, the step clock and
/// each learning step's errors, kept for the recovery figures and the oracle's clock; the
/// trials themselves go to `trials.csv` as the run goes).
pub const BYTES_PER_TRIAL: u64 = 64;

/// Bytes per pixel of a camera: the rendered image, the lamp-off image and the detector's
/// buffers (a few bytes each).
pub const BYTES_PER_PIXEL: u64 = 16;

/// Everything else of a run (the arm model, the rig, the safety geometry, the program itself).
pub const BASE_BYTES: u64 = 64 << 20;

/// The estimate of one run's peak memory, by the key that makes each part.
#[derive(Debug, Clone, PartialEq)]
pub struct MemoryEstimate {
    /// `(dotted key, bytes)`, the base first.
    pub parts: Vec<(String, u64)>,
}

impl MemoryEstimate {
    /// The whole estimate (bytes).
    pub fn total(&self) -> u64 {
        self.parts
            .iter()
            .fold(0u64, |acc, (_, b)| acc.saturating_add(*b))
    }

    /// `about 74.6 GiB (74.5 GiB of it for `learner.units`)`: the total and its largest part.
    pub fn describe(&self) -> String {
        let (key, bytes) = self.largest();
        format!(
            "about {} ({} of it for `{key}`)",
            gib(self.total()),
            gib(bytes)
        )
    }

    /// The key of the largest part, and its bytes.
    pub fn largest(&self) -> (&str, u64) {
        self.parts
            .iter()
            .max_by_key(|(_, b)| *b)
            .map(|(k, b)| (k.as_str(), *b))
            .unwrap_or(("", 0))
    }
}

/// Bytes in GiB, for messages.
pub fn gib(bytes: u64) -> String {
    format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
}

/// The machine's physical memory (bytes), from `/proc/meminfo` (`None` where there is none:
/// then nothing is refused). Only what runs a scenario asks (see the module's head): reading
/// one never does.
pub fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

impl Scenario {
    /// The estimated peak memory of one run of this scenario (without a sweep's other runs).
    pub fn memory_estimate(&self) -> MemoryEstimate {
        let units_key = match self.learner.config {
            LearnerConfig::NeuralGas(_) => "learner.units",
            LearnerConfig::ExtendedSom(_) => "learner.lattice",
            LearnerConfig::NearestTable(_) => "learner.units",
        };
        let units = self.learner.config.units().try_into().unwrap_or(u64::MAX);
        let trials = u64::try_from(self.trials).unwrap_or(u64::MAX);
        let mut parts = vec![
            ("base".to_string(), BASE_BYTES),
            (units_key.to_string(), units.saturating_mul(BYTES_PER_UNIT)),
            ("trials".to_string(), trials.saturating_mul(BYTES_PER_TRIAL)),
            (
                "snapshots".to_string(),
                (self.snapshots.len() as u64).saturating_mul(8),
            ),
        ];
        for (i, c) in self.cameras.cameras.iter().enumerate() {
            let pixels = u64::from(c.width) * u64::from(c.height);
            parts.push((
                format!("cameras.cameras[{i}].width"),
                pixels.saturating_mul(BYTES_PER_PIXEL),
            ));
        }
        MemoryEstimate { parts }
    }

    /// Refuse a scenario whose `at_once` runs (a sweep's points run in parallel) would need
    /// more than `physical` bytes: the error names the key of the largest part and the
    /// estimate. Nothing is refused when `physical` is unknown.
    pub fn check_memory(&self, at_once: usize, physical: Option<u64>) -> Result<(), ConfigError> {
        let Some(physical) = physical else {
            return Ok(());
        };
        let estimate = self.memory_estimate();
        let total = estimate.total().saturating_mul(at_once.max(1) as u64);
        if total <= physical {
            return Ok(());
        }
        let (key, bytes) = estimate.largest();
        let need = if at_once > 1 {
            format!(
                "{at_once} runs at once (a sweep's runs go in parallel) need about {} ({} each, \
                 {} of it for `{key}`)",
                gib(total),
                gib(estimate.total()),
                gib(bytes)
            )
        } else {
            format!(
                "a run needs about {} ({} of it for `{key}`)",
                gib(total),
                gib(bytes)
            )
        };
        Err(ConfigError::new(
            key,
            format!(
                "too large for this machine: {need}, more than its {} of physical memory",
                gib(physical)
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::NeuralGasConfig;

    #[test]
    fn a_size_beyond_the_memory_is_refused_naming_its_key() {
        let mut scn = Scenario::default();
        assert!(scn.check_memory(1, Some(8 << 30)).is_ok());
        assert!(scn.check_memory(1, None).is_ok());
        scn.learner.config = LearnerConfig::NeuralGas(NeuralGasConfig {
            units: 100_000_000,
            ..NeuralGasConfig::default()
        });
        let e = scn.check_memory(1, Some(24 << 30)).unwrap_err();
        assert_eq!(e.key, "learner.units");
        assert!(e.reason.contains("74.6 GiB"), "{e}");
        assert!(e.reason.contains("24.0 GiB"), "{e}");
        let mut scn = Scenario {
            trials: usize::MAX,
            ..Scenario::default()
        };
        assert_eq!(
            scn.check_memory(1, Some(24 << 30)).unwrap_err().key,
            "trials"
        );
        scn.trials = 4000;
        scn.cameras.cameras[1].width = 200_000;
        scn.cameras.cameras[1].height = 200_000;
        assert_eq!(
            scn.check_memory(1, Some(24 << 30)).unwrap_err().key,
            "cameras.cameras[1].width"
        );
        // Parallel runs multiply.
        let scn = Scenario {
            trials: 100_000_000,
            ..Scenario::default()
        };
        assert!(scn.check_memory(1, Some(10 << 30)).is_ok());
        assert!(scn.check_memory(2, Some(10 << 30)).is_err());
    }
}
