//! One vocabulary for checking configuration values: a [`ConfigError`] names the key (a dotted
//! path, relative to the table that was checked) and says what is wrong; the check functions
//! cover the common cases (finite, positive, in a range, an ordered pair).
//!
//! A configuration struct's `validate()` returns `Result<(), ConfigError>` with keys relative to
//! itself (`table.top_z`); whoever embeds it prefixes the table's own key with
//! [`ConfigError::under`] (`safety.table.top_z`), so that the scenario reader can point at the
//! line of the key in the file.

use std::fmt;

/// A configuration value that is not accepted: where it is and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{key}: {reason}")]
pub struct ConfigError {
    /// Dotted path of the key, e.g. `table.top_z` or `cameras[1].focal_px`.
    pub key: String,
    /// What is wrong and what is accepted, e.g. `must be finite, got NaN`.
    pub reason: String,
}

impl ConfigError {
    /// An error at `key` for `reason`.
    pub fn new(key: impl Into<String>, reason: impl fmt::Display) -> Self {
        ConfigError {
            key: key.into(),
            reason: reason.to_string(),
        }
    }

    /// The same error seen from the enclosing table: `under("safety")` turns `table.top_z` into
    /// `safety.table.top_z` (and `[1].x` into `safety[1].x`).
    pub fn under(mut self, prefix: &str) -> Self {
        if prefix.is_empty() {
            return self;
        }
        self.key = if self.key.is_empty() {
            prefix.to_string()
        } else if self.key.starts_with('[') {
            format!("{prefix}{}", self.key)
        } else {
            format!("{prefix}.{}", self.key)
        };
        self
    }
}

/// `v` must be finite.
pub fn finite(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(key, format!("must be finite, got {v}")))
    }
}

/// Every element of `v` must be finite.
pub fn all_finite(key: &str, v: &[f64]) -> Result<(), ConfigError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(ConfigError::new(key, format!("must be finite, got {v:?}")))
    }
}

/// `v` must be finite and greater than zero.
pub fn positive(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must be positive and finite, got {v}"),
        ))
    }
}

/// `v` must be finite and at least zero.
pub fn non_negative(key: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must be >= 0 and finite, got {v}"),
        ))
    }
}

/// `v` must lie in the closed interval `[lo, hi]`.
pub fn in_range(key: &str, v: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must be in [{lo}, {hi}], got {v}"),
        ))
    }
}

/// `r` must be `[min, max]` with finite `min < max`.
pub fn ordered(key: &str, r: [f64; 2]) -> Result<(), ConfigError> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(ConfigError::new(
            key,
            format!("must be [min, max] with min < max, got {r:?}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn under_prefixes_keys_and_indices() {
        let e = ConfigError::new("table.top_z", "must be finite, got NaN");
        assert_eq!(e.clone().under("safety").key, "safety.table.top_z");
        assert_eq!(
            ConfigError::new("[1].focal_px", "x").under("cameras").key,
            "cameras[1].focal_px"
        );
        assert_eq!(ConfigError::new("", "x").under("sweep").key, "sweep");
        assert_eq!(
            e.to_string(),
            "table.top_z: must be finite, got NaN",
            "the message names the key"
        );
    }

    #[test]
    fn checks_reject_what_they_say() {
        assert!(finite("a", f64::NAN).is_err());
        assert!(finite("a", 1.0).is_ok());
        assert!(all_finite("a", &[1.0, f64::INFINITY]).is_err());
        assert!(positive("a", 0.0).is_err());
        assert!(positive("a", f64::NAN).is_err());
        assert!(non_negative("a", -1e-12).is_err());
        assert!(non_negative("a", 0.0).is_ok());
        assert!(in_range("a", 2.0, 0.0, 1.0).is_err());
        assert!(in_range("a", 1.0, 0.0, 1.0).is_ok());
        assert!(ordered("a", [1.0, 1.0]).is_err());
        assert!(ordered("a", [0.0, 1.0]).is_ok());
        assert_eq!(positive("k.x", -1.0).unwrap_err().key, "k.x");
    }
}
