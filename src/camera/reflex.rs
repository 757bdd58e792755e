//! Spurious reflexes: bright spots in one camera's image that do not respond to the lamp.

use serde::{Deserialize, Serialize};

/// A spurious reflex: a bright Gaussian spot in one camera's image that does not respond to the
/// lamp (a glint of a light source on a shiny surface).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reflex {
    /// Centre in image coordinates (pixels).
    pub position: [f64; 2],
    /// Peak brightness above background (gray levels, before saturation). Compare with
    /// [`StereoCameras::lamp_peak`](super::StereoCameras::lamp_peak); above about 225 the
    /// reflex's core saturates like the lamp.
    pub intensity: f64,
    /// Standard deviation of the spot (pixels).
    pub sigma_px: f64,
}

/// Width of a reflex added by [`StereoCameras::add_reflex`](super::StereoCameras::add_reflex)
/// (pixels).
pub const DEFAULT_REFLEX_SIGMA_PX: f64 = 1.0;
