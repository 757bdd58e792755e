//! The stereo camera rig: the two cameras' nominal calibration and their actual (drifted) poses,
//! the detector, exact projections and the lamp's visibility past the arm.

use super::disturbance::Disturbances;
use super::occlusion::{PosedShape, first_hit, posed_shapes};
use super::render::Spot;
use super::{Detector, NUM_CAMERAS, NotVisibleCause, PinholeCamera, StereoConfig};
use crate::robot::{ArmModel, Joints, LAMP_LINK, LINK_NAMES};
use crate::validate::ConfigError;
use nalgebra::{Point3, Vector2, Vector4};

/// The stereo camera rig: nominal calibration, drifted (actual) cameras, renderer and detector.
#[derive(Debug, Clone)]
pub struct StereoCameras {
    pub(super) config: StereoConfig,
    pub(super) nominal: [PinholeCamera; NUM_CAMERAS],
    pub(super) actual: [PinholeCamera; NUM_CAMERAS],
    pub(super) detector: Detector,
    pub(super) disturbances: Disturbances,
}

impl StereoCameras {
    /// Build the rig; the error names the bad configuration key (relative to the rig's table,
    /// e.g. `cameras[1].focal_px` or `noise.sigma`).
    pub fn new(config: StereoConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let nominal = [
            PinholeCamera::from_config(&config.cameras[0]),
            PinholeCamera::from_config(&config.cameras[1]),
        ];
        Ok(StereoCameras {
            actual: nominal.clone(),
            nominal,
            detector: Detector::new(config.detector.clone()),
            disturbances: Disturbances::neutral(&config),
            config,
        })
    }

    /// The configuration (nominal values).
    pub fn config(&self) -> &StereoConfig {
        &self.config
    }

    /// The detector (usable on frames from any source).
    pub fn detector(&self) -> &Detector {
        &self.detector
    }

    /// Camera `k` as it actually is (with drift). Panics if `k > 1`.
    pub fn camera(&self, k: usize) -> &PinholeCamera {
        &self.actual[k]
    }

    /// Camera `k`'s nominal calibration (the configuration, without drift).
    pub fn nominal_camera(&self, k: usize) -> &PinholeCamera {
        &self.nominal[k]
    }

    /// Exact projection of a point into camera `k` as it actually is (pixels, pixel centres at
    /// integer coordinates); `None` behind the camera or outside the image.
    pub fn project(&self, k: usize, p: &Point3<f64>) -> Option<Vector2<f64>> {
        self.actual[k].project(p)
    }

    /// Exact projection with the nominal calibration.
    pub fn project_nominal(&self, k: usize, p: &Point3<f64>) -> Option<Vector2<f64>> {
        self.nominal[k].project(p)
    }

    /// Exact projection into both actual cameras as `(u1, u2, u3, u4)`.
    pub fn project_stereo(&self, p: &Point3<f64>) -> Option<Vector4<f64>> {
        let a = self.project(0, p)?;
        let b = self.project(1, p)?;
        Some(Vector4::new(a.x, a.y, b.x, b.y))
    }

    /// Peak brightness (gray levels above background, before saturation) of the lamp's spot in
    /// camera `k`, with the current dimming; `None` if the lamp is behind the camera.
    pub fn lamp_peak(&self, k: usize, lamp: &Point3<f64>) -> Option<f64> {
        let cam = &self.actual[k];
        let uv = cam.project_unbounded(lamp)?;
        Some(self.lamp_spot(k, lamp, uv).amplitude)
    }

    /// The lamp's spot in camera `k` for the lamp at `lamp`, projected at `uv`, with the current
    /// dimming.
    pub(super) fn lamp_spot(&self, k: usize, lamp: &Point3<f64>, uv: Vector2<f64>) -> Spot {
        let cam = &self.actual[k];
        Spot::lamp(
            cam,
            &cam.to_camera(lamp),
            uv,
            &self.config.lamp,
            self.disturbances.lamp_dimming,
        )
    }

    /// The spots of camera `k`'s spurious reflexes.
    pub(super) fn reflex_spots(&self, k: usize) -> impl Iterator<Item = Spot> + '_ {
        self.disturbances.reflexes[k].iter().map(|r| Spot {
            center: Vector2::new(r.position[0], r.position[1]),
            amplitude: r.intensity,
            s2: r.sigma_px * r.sigma_px,
        })
    }

    /// [`StereoCameras::visibility`] for shapes already posed.
    pub(super) fn visible_with(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: &Point3<f64>,
    ) -> Result<Vector2<f64>, NotVisibleCause> {
        let cam = &self.actual[k];
        let uv = cam.project(lamp).ok_or(NotVisibleCause::OutOfImage)?;
        if let Some((i, _)) = first_hit(
            shapes,
            &cam.position(),
            lamp,
            self.config.lamp.radius,
            LAMP_LINK,
        ) {
            let s = shapes[i].shape;
            return Err(NotVisibleCause::Occluded {
                link: LINK_NAMES[s.link].to_string(),
                shape: s.name.clone(),
            });
        }
        Ok(uv)
    }

    /// Whether camera `k` sees the lamp at `lamp` past the arm posed at `joints`, and if so the
    /// exact projection of its centre.
    pub fn visibility(
        &self,
        k: usize,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
    ) -> Result<Vector2<f64>, NotVisibleCause> {
        let poses = model.link_poses(joints);
        self.visible_with(k, &posed_shapes(model, &poses), lamp)
    }
}
