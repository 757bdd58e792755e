//! The time-dependent disturbances of a trial (camera and encoder drift, sensor noise, reflexes,
//! dimming), from the scenario's events, and how they are put into the cameras.

use super::error::DisturbanceError;
use crate::camera::StereoCameras;
use crate::scenario::{Event, Now};
use nalgebra::{Isometry3, Vector2, Vector3};

/// The time-dependent disturbances at one trial, from the scenario's events.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Disturbances {
    /// Encoder offsets (rad) of joints 1-3.
    pub encoder_offset: Vector3<f64>,
    /// Per camera: rotation (rad, axis-angle in the camera frame), translation (m, camera frame:
    /// x right, y down, z forward), focal scale.
    pub camera_drift: [(Vector3<f64>, Vector3<f64>, f64); 2],
    pub noise_sigma: Option<f64>,
    pub dimming: f64,
    pub reflexes: Vec<(usize, [f64; 2], f64)>,
}

impl Disturbances {
    /// The disturbances in force before a trial, at `now` (each event on its own clock).
    pub fn at(events: &[Event], now: Now) -> Self {
        let mut d = Disturbances {
            camera_drift: [
                (Vector3::zeros(), Vector3::zeros(), 1.0),
                (Vector3::zeros(), Vector3::zeros(), 1.0),
            ],
            dimming: 1.0,
            ..Default::default()
        };
        for ev in events {
            d.add(ev, now);
        }
        d
    }

    /// Add one event's disturbance at `now`.
    fn add(&mut self, ev: &Event, now: Now) {
        let when = ev.when();
        match ev {
            Event::Segment { .. } => {}
            Event::CameraDrift {
                camera,
                rotation_deg,
                translation_mm,
                focal_scale,
                ..
            } => {
                let f = when.ramp(now);
                let c = &mut self.camera_drift[*camera];
                c.0 += Vector3::from(*rotation_deg).map(f64::to_radians) * f;
                c.1 += Vector3::from(*translation_mm) * 1e-3 * f;
                c.2 *= 1.0 + (focal_scale - 1.0) * f;
            }
            Event::EncoderDrift {
                joint, offset_deg, ..
            } => {
                self.encoder_offset[joint - 1] += offset_deg.to_radians() * when.ramp(now);
            }
            Event::Noise { sigma, .. } => {
                if when.active(now) {
                    self.noise_sigma = Some(*sigma);
                }
            }
            Event::Reflex {
                camera,
                pixel,
                intensity,
                ..
            } => {
                if when.active(now) {
                    self.reflexes.push((*camera, *pixel, *intensity));
                }
            }
            Event::Dimming { factor, .. } => {
                if when.active(now) {
                    self.dimming *= factor;
                }
            }
        }
    }

    /// Put these disturbances into the cameras.
    pub fn apply(
        &self,
        cams: &mut StereoCameras,
        nominal_sigma: f64,
    ) -> Result<(), DisturbanceError> {
        for k in 0..2 {
            let (rot, trans, focal) = self.camera_drift[k];
            let offset = Isometry3::new(trans, rot);
            cams.set_camera_pose_offset(k, offset)?;
            cams.set_focal_scale(k, focal)?;
        }
        cams.set_noise_sigma(self.noise_sigma.unwrap_or(nominal_sigma))?;
        cams.set_lamp_dimming(self.dimming)?;
        cams.clear_reflexes();
        for (k, px, i) in &self.reflexes {
            cams.add_reflex(*k, Vector2::new(px[0], px[1]), *i)?;
        }
        Ok(())
    }
}
