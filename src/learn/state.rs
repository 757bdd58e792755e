//! Saving and restoring a learner: a documented, versioned, bit-exact format.

use super::config::LearnerConfig;
use super::unit::{Unit, Units};
use super::{LearnError, legacy};
use nalgebra::{Matrix3x4, Vector3, Vector4};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The schema version this build writes ([`LearnerState::format_version`], written as
/// `schema_version`). 3: every float a plain JSON number (versions 1 and 2 wrote some of them
/// as strings, see below); 2: the key renamed from `format_version` (version 1). This build
/// reads all three, with the same values bit for bit.
pub const STATE_FORMAT_VERSION: u32 = 3;

/// The oldest schema version this build reads.
pub const STATE_FORMAT_OLDEST: u32 = 1;

/// The whole state of a learner, for reuse of a trained network and bit-identical resumption.
///
/// Schema version 3 (JSON via [`LearnerState::to_json`], or embedded in any serde format, e.g.
/// `checkpoint.json`'s `learner`):
///
/// ```json
/// { "schema_version": 3,
///   "config": { "algorithm": "neural_gas", "units": 300, ... },
///   "seed": 7,            // the seed the units were first drawn with (provenance only)
///   "steps": 4000,        // t, learning steps performed: the schedules continue from here
///   "units": [ { "w": [4 numbers], "theta": [3 numbers], "a": [12 numbers, row-major] }, ... ] }
/// ```
///
/// Units are in index order (SOM: lattice index `i + n_x (j + n_y l)`). Every float is a plain
/// JSON number in its shortest round-trip decimal form (Rust's, e.g. `0.30000000000000004`),
/// which reads back to the same bits with any correctly rounding parser: this crate's
/// (serde_json with `float_roundtrip`), Python's `json.load`, NumPy. Every value is finite (a
/// learner's state always is, see [`crate::learn::Learner`]; [`LearnerState::check_finite`]).
/// The learner keeps no other state (no random draws after initialisation), so a restored
/// learner continues exactly like the original.
///
/// Older versions, read by [`LearnerState::from_json`] / [`LearnerState::from_value`] into the
/// same values: version 2 wrote a float as a plain number only when its shortest form has at
/// most 2^53 as digits and a decimal exponent within ±22 (exact even for an approximate
/// parser), otherwise as a string holding that form (e.g. `"0.30000000000000004"`); version 1
/// did the same, with the first key named `format_version`. Their strings are turned into
/// numbers (the units by `legacy::upgrade_units` before the typed read, the configuration's
/// floats by its readers, which take a number or a string) and parsed correctly rounded.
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
    pub w: [f64; 4],
    /// Output `θ` (rad).
    pub theta: [f64; 3],
    /// Jacobian `A` (rad/pixel), row-major: `a[4 r + c] = A[(r, c)]`.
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

    /// Compact JSON text of the state (schema version [`STATE_FORMAT_VERSION`] if the state says
    /// so). A non-finite value, which no learner's state holds (check with
    /// [`LearnerState::check_finite`] before writing a state of unknown origin), is no JSON
    /// number: serde_json writes `null` there, and [`LearnerState::from_json`] refuses it
    /// naming the element.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a learner state always serializes")
    }

    /// Parses JSON text written by [`LearnerState::to_json`], of any schema version from
    /// [`STATE_FORMAT_OLDEST`] to [`STATE_FORMAT_VERSION`] (see the type's doc): the version
    /// is checked first, so that a state of another version is reported as such.
    pub fn from_json(text: &str) -> Result<Self, LearnError> {
        let value: Value =
            serde_json::from_str(text).map_err(|e| LearnError::Json(e.to_string()))?;
        Self::from_value(value)
    }

    /// [`LearnerState::from_json`] of a state already parsed as JSON (e.g. inside
    /// `checkpoint.json`). The state comes back with [`LearnerState::format_version`] as the
    /// file said; its content is that of the current version.
    pub fn from_value(mut value: Value) -> Result<Self, LearnError> {
        let found = value
            .get("schema_version")
            .or_else(|| value.get("format_version"))
            .ok_or_else(|| LearnError::Json("missing field `schema_version`".into()))?;
        let found = found
            .as_u64()
            .and_then(|v| u32::try_from(v).ok())
            .ok_or_else(|| {
                LearnError::Json(format!("`schema_version` {found} is not a version number"))
            })?;
        check_version(found)?;
        if found < 3
            && let Some(units) = value.get_mut("units")
        {
            legacy::upgrade_units(units)
                .map_err(|(field, reason)| LearnError::state(field, reason))?;
        }
        if let Some(units) = value.get("units").and_then(Value::as_array) {
            null_unit_value(units)?;
        }
        serde_json::from_value(value).map_err(|e| LearnError::Json(e.to_string()))
    }

    /// Every float of the units finite, else [`LearnError::InvalidState`] naming the first
    /// other one (`units[3].w`): JSON numbers are finite, and a learner never holds such a
    /// value.
    pub fn check_finite(&self) -> Result<(), LearnError> {
        match self.non_finite() {
            None => Ok(()),
            Some((field, v)) => Err(LearnError::state(field, format!("non-finite value {v}"))),
        }
    }

    /// The first float of the units that is not finite, as `units[3].w` and the value.
    pub fn non_finite(&self) -> Option<(String, f64)> {
        self.units.iter().enumerate().find_map(|(i, u)| {
            [("w", &u.w[..]), ("theta", &u.theta[..]), ("a", &u.a[..])]
                .into_iter()
                .find_map(|(name, values)| {
                    let v = values.iter().find(|v| !v.is_finite())?;
                    Some((format!("units[{i}].{name}"), *v))
                })
        })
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
        self.check_finite()?;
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

/// A `null` among the units' numbers is what serde_json writes for a non-finite value (a
/// state that broke the finite-state contract): named here rather than as a type error.
fn null_unit_value(units: &[Value]) -> Result<(), LearnError> {
    for (i, unit) in units.iter().enumerate() {
        let Some(unit) = unit.as_object() else {
            continue;
        };
        for (name, values) in unit {
            if let Some(k) = values
                .as_array()
                .and_then(|v| v.iter().position(Value::is_null))
            {
                return Err(LearnError::state(
                    format!("units[{i}].{name}[{k}]"),
                    "null: a non-finite value (NaN or infinite) was saved here",
                ));
            }
        }
    }
    Ok(())
}
