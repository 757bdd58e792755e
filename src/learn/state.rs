//! Saving and restoring a learner: a documented, versioned, bit-exact format.

use super::config::LearnerConfig;
use super::unit::{Unit, Units};
use super::{LearnError, exact};
use nalgebra::{Matrix3x4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// The schema version this build writes ([`LearnerState::format_version`], written as
/// `schema_version`). 2: the key renamed from `format_version` (version 1, which this build also
/// reads); the content is the same.
pub const STATE_FORMAT_VERSION: u32 = 2;

/// The oldest schema version this build reads.
pub const STATE_FORMAT_OLDEST: u32 = 1;

/// The whole state of a learner, for reuse of a trained network and bit-identical resumption.
///
/// Schema version 2 (JSON via [`LearnerState::to_json`], or embedded in any serde format;
/// version 1 wrote the first key as `format_version`):
///
/// ```json
/// { "schema_version": 2,
///   "config": { "algorithm": "neural_gas", "units": 300, ... },
///   "seed": 7,            // the seed the units were first drawn with (provenance only)
///   "steps": 4000,        // t, learning steps performed: the schedules continue from here
///   "units": [ { "w": [4 numbers], "theta": [3 numbers], "a": [12 numbers, row-major] }, ... ] }
/// ```
///
/// Units are in index order (SOM: lattice index `i + n_x (j + n_y l)`). Every float is written
/// so that it reads back bit-exactly with any parser: as a plain number when that is safe, else
/// as a string with the shortest round-trip decimal form (e.g. `"0.30000000000000004"`); reading
/// accepts both. The learner keeps no other state (no random draws after initialisation), so a
/// restored learner continues exactly like the original.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerState {
    /// [`STATE_FORMAT_OLDEST`] to [`STATE_FORMAT_VERSION`] on load. Written as
    /// `schema_version`; `format_version` (version 1) is read too.
    #[serde(rename = "schema_version", alias = "format_version")]
    pub format_version: u32,
    /// Algorithm and parameters.
    pub config: LearnerConfig,
    /// Seed of the initial draw (provenance; not used on load).
    pub seed: u64,
    /// `t`, the number of learning steps performed.
    pub steps: u64,
    /// Every unit.
    pub units: Vec<UnitRecord>,
}

/// One unit in a [`LearnerState`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitRecord {
    /// Reference vector `w` (pixels).
    #[serde(with = "exact::array")]
    pub w: [f64; 4],
    /// Output `θ` (rad).
    #[serde(with = "exact::array")]
    pub theta: [f64; 3],
    /// Jacobian `A` (rad/pixel), row-major: `a[4 r + c] = A[(r, c)]`.
    #[serde(with = "exact::array")]
    pub a: [f64; 12],
}

impl From<&Unit> for UnitRecord {
    fn from(u: &Unit) -> Self {
        let mut a = [0.0; 12];
        for r in 0..3 {
            for c in 0..4 {
                a[4 * r + c] = u.a[(r, c)];
            }
        }
        UnitRecord {
            w: u.w.into(),
            theta: u.theta.into(),
            a,
        }
    }
}

impl From<&UnitRecord> for Unit {
    fn from(r: &UnitRecord) -> Self {
        Unit {
            w: Vector4::from(r.w),
            theta: Vector3::from(r.theta),
            a: Matrix3x4::from_row_slice(&r.a),
        }
    }
}

#[derive(Deserialize)]
struct VersionProbe {
    #[serde(rename = "schema_version", alias = "format_version")]
    format_version: u32,
}

impl LearnerState {
    pub(crate) fn new(config: LearnerConfig, seed: u64, steps: u64, units: &Units) -> Self {
        LearnerState {
            format_version: STATE_FORMAT_VERSION,
            config,
            seed,
            steps,
            units: (0..units.len())
                .map(|i| UnitRecord::from(&units.get(i)))
                .collect(),
        }
    }

    /// Compact JSON text of the state.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a learner state always serializes")
    }

    /// Parses JSON text written by [`LearnerState::to_json`]; checks the format version first,
    /// so that a state of another version is reported as such.
    pub fn from_json(text: &str) -> Result<Self, LearnError> {
        let probe: VersionProbe =
            serde_json::from_str(text).map_err(|e| LearnError::Json(e.to_string()))?;
        check_version(probe.format_version)?;
        serde_json::from_str(text).map_err(|e| LearnError::Json(e.to_string()))
    }

    /// Checks version, configuration and unit data; returns the parts.
    pub(crate) fn into_parts(self) -> Result<(LearnerConfig, u64, u64, Vec<Unit>), LearnError> {
        check_version(self.format_version)?;
        self.config.validate()?;
        if self.units.len() != self.config.units() {
            return Err(LearnError::state(
                "units",
                format!(
                    "{} units, the configuration has {}",
                    self.units.len(),
                    self.config.units()
                ),
            ));
        }
        for (i, u) in self.units.iter().enumerate() {
            for (name, values) in [("w", &u.w[..]), ("theta", &u.theta[..]), ("a", &u.a[..])] {
                if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                    return Err(LearnError::state(
                        format!("units[{i}].{name}"),
                        format!("non-finite value {v}"),
                    ));
                }
            }
        }
        let units = self.units.iter().map(Unit::from).collect();
        Ok((self.config, self.seed, self.steps, units))
    }
}

fn check_version(found: u32) -> Result<(), LearnError> {
    if !(STATE_FORMAT_OLDEST..=STATE_FORMAT_VERSION).contains(&found) {
        return Err(LearnError::FormatVersion {
            found,
            expected: STATE_FORMAT_VERSION,
        });
    }
    Ok(())
}
