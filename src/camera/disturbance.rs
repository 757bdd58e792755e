//! The run-time disturbances of the cameras (sensor noise, lamp dimming, spurious reflexes, drift
//! of the cameras' poses and focal lengths) and their checks; the rig's methods that change
//! them are [`super::StereoCameras`]'s (`stereo.rs`), which holds them.

use super::{NUM_CAMERAS, Reflex, StereoConfig};
use crate::validate::{ConfigError, in_range};
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

/// The run-time disturbances (all neutral by default). Serialisable, so an experiment can save
/// and restore them with its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disturbances {
    /// Sensor noise (gray levels); initially the configured `noise.sigma`.
    pub noise_sigma: f64,
    /// Factor on the lamp's radiance (1 = nominal).
    pub lamp_dimming: f64,
    /// Spurious reflexes in each camera.
    pub reflexes: [Vec<Reflex>; NUM_CAMERAS],
    /// Drift of each camera's pose, in the camera's own frame (x right, y down, z forward):
    /// actual camera-to-world = nominal camera-to-world * offset.
    pub pose_offsets: [Isometry3<f64>; NUM_CAMERAS],
    /// Drift of each camera's focal lengths (factor, 1 = nominal).
    pub focal_scales: [f64; NUM_CAMERAS],
}

impl Disturbances {
    pub(super) fn neutral(config: &StereoConfig) -> Self {
        Disturbances {
            noise_sigma: config.noise.sigma,
            lamp_dimming: 1.0,
            reflexes: [Vec::new(), Vec::new()],
            pose_offsets: [Isometry3::identity(); NUM_CAMERAS],
            focal_scales: [1.0; NUM_CAMERAS],
        }
    }

    /// Check the values; the error's key names the field (`focal_scales[1]`, `reflexes[0][2]`).
    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        in_range("noise_sigma", self.noise_sigma, 0.0, 100.0)?;
        in_range("lamp_dimming", self.lamp_dimming, 0.0, 10.0)?;
        for k in 0..NUM_CAMERAS {
            in_range(
                &format!("focal_scales[{k}]"),
                self.focal_scales[k],
                0.1,
                10.0,
            )?;
            let o = &self.pose_offsets[k];
            if !(o.translation.vector.iter().all(|v| v.is_finite())
                && o.rotation.coords.iter().all(|v| v.is_finite()))
            {
                return Err(ConfigError::new(
                    format!("pose_offsets[{k}]"),
                    "must be finite",
                ));
            }
            for (i, r) in self.reflexes[k].iter().enumerate() {
                if !(r.position.iter().all(|v| v.is_finite())
                    && r.intensity.is_finite()
                    && r.intensity >= 0.0
                    && r.sigma_px.is_finite()
                    && r.sigma_px > 0.0
                    && r.sigma_px <= 30.0)
                {
                    return Err(ConfigError::new(
                        format!("reflexes[{k}][{i}]"),
                        "position must be finite, intensity non-negative, sigma_px in (0, 30]",
                    ));
                }
            }
        }
        Ok(())
    }
}
