//! The run-time disturbances of the cameras (sensor noise, lamp dimming, spurious reflexes, drift
//! of the cameras' poses and focal lengths) and the rig's methods that change them.

use super::error::CameraError;
use super::{DEFAULT_REFLEX_SIGMA_PX, NUM_CAMERAS, Reflex, StereoCameras, StereoConfig};
use crate::validate::{ConfigError, in_range};
use nalgebra::{Isometry3, Vector2};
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
    fn validate(&self) -> Result<(), ConfigError> {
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

/// `k` must name one of the cameras.
fn camera_index(k: usize) -> Result<(), CameraError> {
    if k >= NUM_CAMERAS {
        return Err(CameraError::NoCamera { camera: k });
    }
    Ok(())
}

impl StereoCameras {
    /// The current disturbances.
    pub fn disturbances(&self) -> &Disturbances {
        &self.disturbances
    }

    /// Replace all disturbances at once (e.g. when resuming an experiment).
    pub fn set_disturbances(&mut self, d: Disturbances) -> Result<(), CameraError> {
        d.validate().map_err(CameraError::Disturbance)?;
        self.disturbances = d;
        self.update_actual();
        Ok(())
    }

    /// Back to the configuration: configured noise, no reflexes, no dimming, no drift.
    pub fn reset_disturbances(&mut self) {
        self.disturbances = Disturbances::neutral(&self.config);
        self.update_actual();
    }

    fn update_actual(&mut self) {
        for k in 0..NUM_CAMERAS {
            self.actual[k] = self.nominal[k].drifted(
                &self.disturbances.pose_offsets[k],
                self.disturbances.focal_scales[k],
            );
        }
    }

    fn try_change(&mut self, f: impl FnOnce(&mut Disturbances)) -> Result<(), CameraError> {
        let mut d = self.disturbances.clone();
        f(&mut d);
        self.set_disturbances(d)
    }

    /// Sensor noise standard deviation (gray levels, in [0, 100]).
    pub fn set_noise_sigma(&mut self, sigma: f64) -> Result<(), CameraError> {
        self.try_change(|d| d.noise_sigma = sigma)
    }

    /// Add a spurious reflex of [`DEFAULT_REFLEX_SIGMA_PX`] to camera `k` at image position
    /// `position` with peak `intensity` (gray levels above background).
    pub fn add_reflex(
        &mut self,
        k: usize,
        position: Vector2<f64>,
        intensity: f64,
    ) -> Result<(), CameraError> {
        self.add_reflex_spot(
            k,
            Reflex {
                position: [position.x, position.y],
                intensity,
                sigma_px: DEFAULT_REFLEX_SIGMA_PX,
            },
        )
    }

    /// Add a spurious reflex of any width to camera `k`.
    pub fn add_reflex_spot(&mut self, k: usize, reflex: Reflex) -> Result<(), CameraError> {
        camera_index(k)?;
        self.try_change(|d| d.reflexes[k].push(reflex))
    }

    /// Remove all reflexes from both cameras.
    pub fn clear_reflexes(&mut self) {
        for r in &mut self.disturbances.reflexes {
            r.clear();
        }
    }

    /// Scale the lamp's radiance (1 = nominal, in [0, 10]).
    pub fn set_lamp_dimming(&mut self, factor: f64) -> Result<(), CameraError> {
        self.try_change(|d| d.lamp_dimming = factor)
    }

    /// Drift camera `k`'s pose by `offset` in its own frame (x right, y down, z forward):
    /// actual camera-to-world = nominal camera-to-world * offset. Replaces any earlier offset.
    pub fn set_camera_pose_offset(
        &mut self,
        k: usize,
        offset: Isometry3<f64>,
    ) -> Result<(), CameraError> {
        camera_index(k)?;
        self.try_change(|d| d.pose_offsets[k] = offset)
    }

    /// Drift camera `k`'s focal lengths by a factor (1 = nominal, in [0.1, 10]).
    pub fn set_focal_scale(&mut self, k: usize, factor: f64) -> Result<(), CameraError> {
        camera_index(k)?;
        self.try_change(|d| d.focal_scales[k] = factor)
    }
}
