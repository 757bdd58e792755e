//! The boxes the units' initial values are drawn from (section IV-A-1), and where their defaults
//! come from.

use super::limits::{ARC_MINUTE, INPUT_LIMIT};
use super::{LearnError, legacy};
use serde::{Deserialize, Serialize};

/// Library fallback for [`InitRanges::input_min`] / [`InitRanges::input_max`] when neither a
/// value nor a scenario gives one: the images of two 560 × 480 cameras.
pub const FALLBACK_INPUT_BOX: ([f64; 4], [f64; 4]) = ([0.0; 4], [560.0, 480.0, 560.0, 480.0]);

/// Library fallback for [`InitRanges::output_min`] / [`InitRanges::output_max`] when neither a
/// value nor a scenario gives one: `±π/2` on every joint. A scenario never uses it: it derives
/// the box from its target sampler's joint ranges (`Scenario::resolved`).
pub const FALLBACK_OUTPUT_BOX: ([f64; 3], [f64; 3]) = (
    [-std::f64::consts::FRAC_PI_2; 3],
    [std::f64::consts::FRAC_PI_2; 3],
);

/// Initial values of the units (section IV-A-1): all draws are uniform and come from the
/// learner's seeded `ChaCha8Rng`, unit by unit in index order: `w` (4 draws), `θ` (3), `A`
/// (12, row-major).
///
/// The boxes of `w` and `θ` are optional: a scenario that leaves one out gets it derived from
/// itself (`w` from the cameras' image sizes, `θ` from the target sampler's joint ranges: the
/// paper initialises "by a similar procedure", i.e. at random over the arm's working range). A
/// learner built outside a scenario uses [`FALLBACK_INPUT_BOX`] / [`FALLBACK_OUTPUT_BOX`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitRanges {
    /// Lower corner of the box in which the reference vectors `w` start (pixels). Default in a
    /// scenario: `[0, 0, 0, 0]`.
    #[serde(
        deserialize_with = "legacy::option_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub input_min: Option<[f64; 4]>,
    /// Upper corner of that box (pixels). Default in a scenario: the two cameras' image sizes,
    /// `[width0, height0, width1, height1]`.
    #[serde(
        deserialize_with = "legacy::option_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub input_max: Option<[f64; 4]>,
    /// Lower corner of the box in which the outputs `θ` start (rad). Default in a scenario: the
    /// lower ends of `sampler.joint_ranges`.
    #[serde(
        deserialize_with = "legacy::option_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub output_min: Option<[f64; 3]>,
    /// Upper corner of that box (rad). Default in a scenario: the upper ends of
    /// `sampler.joint_ranges`.
    #[serde(
        deserialize_with = "legacy::option_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub output_max: Option<[f64; 3]>,
    /// Every element of every `A` starts uniform in `[-jacobian, +jacobian]` (rad/pixel).
    /// Default `2.7'`/pixel `= 7.853981633974483e-4` rad/pixel, as in the paper.
    #[serde(deserialize_with = "legacy::f64")]
    pub jacobian: f64,
}

impl Default for InitRanges {
    fn default() -> Self {
        InitRanges {
            input_min: None,
            input_max: None,
            output_min: None,
            output_max: None,
            jacobian: 2.7 * ARC_MINUTE,
        }
    }
}

impl InitRanges {
    /// The box of `w`: the given corners, the missing ones from [`FALLBACK_INPUT_BOX`].
    pub fn input_box(&self) -> ([f64; 4], [f64; 4]) {
        (
            self.input_min.unwrap_or(FALLBACK_INPUT_BOX.0),
            self.input_max.unwrap_or(FALLBACK_INPUT_BOX.1),
        )
    }

    /// The box of `θ`: the given corners, the missing ones from [`FALLBACK_OUTPUT_BOX`].
    pub fn output_box(&self) -> ([f64; 3], [f64; 3]) {
        (
            self.output_min.unwrap_or(FALLBACK_OUTPUT_BOX.0),
            self.output_max.unwrap_or(FALLBACK_OUTPUT_BOX.1),
        )
    }

    /// Fill the corners that are not given: `w` in `[0, image]` for the two cameras' image sizes
    /// `(width, height)`, `θ` in `joint_ranges` (`[min, max]` per joint, rad). Given values stay.
    pub fn derive_missing(&mut self, images: [(f64, f64); 2], joint_ranges: &[[f64; 2]; 3]) {
        let [(w0, h0), (w1, h1)] = images;
        self.input_min.get_or_insert([0.0; 4]);
        self.input_max.get_or_insert([w0, h0, w1, h1]);
        self.output_min
            .get_or_insert(joint_ranges.map(|[lo, _]| lo));
        self.output_max
            .get_or_insert(joint_ranges.map(|[_, hi]| hi));
    }

    pub(super) fn validate(&self) -> Result<(), LearnError> {
        fn boxed(field: &str, lo: &[f64], hi: &[f64]) -> Result<(), LearnError> {
            for (i, (&a, &b)) in lo.iter().zip(hi).enumerate() {
                for (end, v) in [("min", a), ("max", b)] {
                    if !v.is_finite() || v.abs() > INPUT_LIMIT {
                        return Err(LearnError::config(
                            format!("init.{field}_{end}[{i}]"),
                            format!("{v} must be finite with magnitude <= {INPUT_LIMIT}"),
                        ));
                    }
                }
                if a > b {
                    return Err(LearnError::config(
                        format!("init.{field}_min[{i}]"),
                        format!("{a} is above {field}_max[{i}] = {b}"),
                    ));
                }
            }
            Ok(())
        }
        let (lo, hi) = self.input_box();
        boxed("input", &lo, &hi)?;
        let (lo, hi) = self.output_box();
        boxed("output", &lo, &hi)?;
        if !self.jacobian.is_finite() || self.jacobian < 0.0 || self.jacobian > INPUT_LIMIT {
            return Err(LearnError::config(
                "init.jacobian",
                format!("{} must be finite, in [0, {INPUT_LIMIT}]", self.jacobian),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learn_init_missing_corners_are_derived_given_ones_kept() {
        let mut init = InitRanges {
            output_max: Some([1.0, 2.0, 3.0]),
            ..InitRanges::default()
        };
        init.derive_missing(
            [(800.0, 600.0), (640.0, 480.0)],
            &[[-0.5, 0.5], [-0.25, 1.0], [-3.0, -1.5]],
        );
        assert_eq!(init.input_min, Some([0.0; 4]));
        assert_eq!(init.input_max, Some([800.0, 600.0, 640.0, 480.0]));
        assert_eq!(init.output_min, Some([-0.5, -0.25, -3.0]));
        assert_eq!(init.output_max, Some([1.0, 2.0, 3.0]));
        // None is not written, so a derived default never freezes into a saved scenario.
        let text = toml::to_string(&InitRanges::default()).unwrap();
        assert_eq!(text.trim(), "jacobian = 0.0007853981633974483");
        let back: InitRanges = toml::from_str(&toml::to_string(&init).unwrap()).unwrap();
        assert_eq!(back, init);
    }
}
