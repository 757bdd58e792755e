//! The stereo camera rig: the two cameras' nominal calibration and their actual (drifted) poses,
//! the detector, exact projections, the lamp's spot as the arm leaves it, the geometric
//! visibility query, and the methods that change the run-time [`Disturbances`].

use super::disturbance::Disturbances;
use super::error::CameraError;
use super::occlusion::{
    LAMP_SAMPLES, LampCoverage, PosedShape, first_hit, lamp_coverage, posed_shapes,
};
use super::render::Spot;
use super::{
    DEFAULT_REFLEX_SIGMA_PX, DetectError, Detector, NUM_CAMERAS, NotVisibleCause, PinholeCamera,
    Reflex, StereoConfig,
};
use crate::robot::{ArmModel, Joints, LAMP_LINK, LINK_NAMES};
use crate::validate::ConfigError;
use nalgebra::{Isometry3, Point3, Vector2, Vector4};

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

    /// How much of the lamp at `lamp` the arm covers in camera `k` (`fast`: see
    /// [`lamp_coverage`]; the result is the same).
    pub(super) fn coverage(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: &Point3<f64>,
        fast: bool,
    ) -> LampCoverage {
        lamp_coverage(&self.actual[k], shapes, lamp, self.config.lamp.radius, fast)
    }

    /// The lamp's spot in camera `k` as the arm leaves it: the whole lamp's ([`Self::lamp_spot`],
    /// the same image as before occlusion was rendered) when nothing covers it, the uncovered
    /// part's when some of its disk is covered, `None` when all of it is.
    pub(super) fn seen_lamp_spot(
        &self,
        k: usize,
        lamp: &Point3<f64>,
        uv: Vector2<f64>,
        cover: &LampCoverage,
    ) -> Option<Spot> {
        let Some(offsets) = &cover.offsets else {
            return Some(self.lamp_spot(k, lamp, uv));
        };
        let open: Vec<Vector2<f64>> = offsets
            .iter()
            .zip(&cover.hits)
            .filter(|(_, h)| h.is_none())
            .map(|(o, _)| *o)
            .collect();
        let cam = &self.actual[k];
        Spot::covered_lamp(
            cam,
            &cam.to_camera(lamp),
            uv,
            &self.config.lamp,
            self.disturbances.lamp_dimming,
            &open,
            LAMP_SAMPLES,
        )
    }

    /// The detector's failure `e` in camera `k`, told as the lamp hidden by the link that covers
    /// most of it when the arm covers all of it (the detector's own report kept inside). A
    /// failure on a partly covered lamp stays the detector's: the part seen may have failed for
    /// reasons of its own (a lamp far away whose one saturated pixel is 3% covered).
    pub(super) fn explain(
        &self,
        k: usize,
        shapes: &[PosedShape],
        cover: &LampCoverage,
        e: DetectError,
    ) -> DetectError {
        if cover.covered() < LAMP_SAMPLES {
            return e;
        }
        match cover.main_cover() {
            Some(i) => {
                let s = shapes[i].shape;
                DetectError::NotVisible {
                    camera: k,
                    cause: NotVisibleCause::Occluded {
                        link: LINK_NAMES[s.link].to_string(),
                        shape: s.name.clone(),
                        covered: cover.fraction(),
                        detector: Some(Box::new(e)),
                    },
                }
            }
            None => e,
        }
    }

    /// The spots of camera `k`'s spurious reflexes.
    pub(super) fn reflex_spots(&self, k: usize) -> impl Iterator<Item = Spot> + '_ {
        self.disturbances.reflexes[k].iter().map(|r| Spot {
            center: Vector2::new(r.position[0], r.position[1]),
            amplitude: r.intensity,
            s2: r.sigma_px * r.sigma_px,
            cov: None,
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
                covered: self.coverage(k, shapes, lamp, true).fraction(),
                detector: None,
            });
        }
        Ok(uv)
    }

    /// The fraction of the lamp's disk at `lamp` that the arm posed at `joints` covers in
    /// camera `k` (of its [`LAMP_SAMPLES`] rays): 0 in the open, 1 wholly hidden.
    pub fn covered_fraction(
        &self,
        k: usize,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
    ) -> f64 {
        let poses = model.link_poses(joints);
        self.coverage(k, &posed_shapes(model, &poses), lamp, true)
            .fraction()
    }

    /// The geometric query: whether the lamp's centre at `lamp` projects into camera `k`'s image
    /// and the ray to it passes the arm posed at `joints`, and if so the exact projection of the
    /// centre. Not what decides an observation: [`StereoCameras::observe`] renders the part of
    /// the lamp the arm leaves uncovered and the detector decides on the image (a lamp whose
    /// centre is clear may be half covered, one whose centre is hidden may be found).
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
