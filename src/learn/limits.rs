//! The limits every configuration and every input of the learners is checked against, and the
//! unit of the initial Jacobians: a leaf of `learn` that the configuration (`config.rs`), the
//! initial ranges (`init.rs`) and the checks of the inputs (`check.rs`) share.

/// One arc-minute in radians.
pub const ARC_MINUTE: f64 = std::f64::consts::PI / 10_800.0;

/// Largest accepted magnitude of any input coordinate (pixels) or joint angle (rad), and of any
/// configured range. Larger finite values are rejected with [`LearnError::OutOfRange`]: they are
/// no camera coordinates or joint angles, and they are what could make products overflow.
///
/// [`LearnError::OutOfRange`]: crate::learn::LearnError::OutOfRange
pub const INPUT_LIMIT: f64 = 1e9;

/// Smallest accepted [`NeuralGasConfig::min_dv_px`] / [`ExtendedSomConfig::min_dv_px`]. With the
/// inputs bounded by [`INPUT_LIMIT`], this bounds the Widrow-Hoff step (9) and keeps the
/// Jacobians finite.
///
/// [`NeuralGasConfig::min_dv_px`]: crate::learn::NeuralGasConfig::min_dv_px
/// [`ExtendedSomConfig::min_dv_px`]: crate::learn::ExtendedSomConfig::min_dv_px
pub const MIN_DV_FLOOR: f64 = 1e-6;
