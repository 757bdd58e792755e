//! Observing the lamp: the region render that the detector searches (with the full-frame
//! fallback described in the module docs of [`crate::camera`]), and the full-frame render.

use super::detect::CENTROID_RING_PX;
use super::frame::{Rect, merge_rects};
use super::occlusion::{PosedShape, arm_shading, posed_shapes, shade_at};
use super::render::{Spot, region_frame, render_full_over, render_region_float, to_u8};
use super::{
    DetectError, Detection, DetectionMethod, Frame, NUM_CAMERAS, NotVisibleCause, PinholeCamera,
    StereoCameras,
};
use crate::robot::{ArmModel, Joints, LinkPoses};
use nalgebra::{Point3, Vector2, Vector4};
use rand::Rng;

/// A pixel of the region render that was ray cast against the arm: (index of its region, index
/// in the region, the arm's shade there).
type ShadedPixel = (usize, usize, f32);

/// One camera's region render: the merged rectangles around the spots, the spots (the lamp's
/// first, then the reflexes) and the render settings.
struct Regions<'a> {
    cam: &'a PinholeCamera,
    shapes: &'a [PosedShape<'a>],
    rects: Vec<Rect>,
    spots: Vec<Spot>,
    /// Background (gray levels).
    bg: f64,
    /// Sensor noise (gray levels).
    sigma: f64,
    /// The arm's contrast over the background (gray levels).
    arm: f32,
    /// Shade every pixel of the regions, not only those that could join the brightest set:
    /// the centroid detector weighs the lamp's whole pixel set and the regions' borders.
    shade_all: bool,
}

impl Regions<'_> {
    /// Every region's gray levels before rounding, with `spots` and fresh noise from `rng`.
    fn render(&self, spots: &[Spot], rng: &mut impl Rng) -> Vec<Vec<f32>> {
        let (w, h) = (self.cam.width, self.cam.height);
        self.rects
            .iter()
            .map(|r| render_region_float(r, w, h, spots, self.bg, self.sigma, rng))
            .collect()
    }

    /// The arm's faint image adds at most `arm` gray levels, so only pixels within `arm` of
    /// the regions' maximum could join the brightest set; saturated ones stay saturated.
    /// Only those are ray cast and shaded, and they get the values the full-frame render
    /// would give them.
    fn shade_brightest(&self, on_f: &mut [Vec<f32>], region_max: f64) -> Vec<ShadedPixel> {
        let arm = self.arm;
        let mut shaded: Vec<ShadedPixel> = Vec::new();
        if arm > 0.0 {
            let threshold = if self.shade_all {
                f32::NEG_INFINITY
            } else {
                region_max as f32 - 0.5 - 1e-3 - arm
            };
            for (ri, (r, buf)) in self.rects.iter().zip(on_f.iter_mut()).enumerate() {
                let rw = r.x_max - r.x_min + 1;
                for (i, v) in buf.iter_mut().enumerate() {
                    if *v >= threshold && to_u8(*v) < 255 {
                        let (x, y) = (r.x_min + i as u32 % rw, r.y_min + i as u32 / rw);
                        let shade = shade_at(self.cam, self.shapes, x, y);
                        if shade > 0.0 {
                            *v += arm * shade;
                        }
                        shaded.push((ri, i, shade));
                    }
                }
            }
        }
        shaded
    }

    /// The lamp-off frame of the regions. The detector reads it at the brightest set's pixels
    /// only: give those the arm's shade.
    fn lamp_off(&self, on: &[Frame], shaded: &[ShadedPixel], rng: &mut impl Rng) -> Vec<Frame> {
        let arm = self.arm;
        let mut off_f: Vec<Vec<f32>> = self.render(&self.spots[1..], rng);
        if arm > 0.0 {
            let beta_on = on.iter().flat_map(|f| f.data.iter().copied()).max();
            for (ri, (r, f)) in self.rects.iter().zip(on).enumerate() {
                for (i, _) in f
                    .data
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| Some(**v) == beta_on)
                {
                    let shade = shaded
                        .iter()
                        .find(|s| s.0 == ri && s.1 == i)
                        .map(|s| s.2)
                        .unwrap_or_else(|| {
                            let rw = r.x_max - r.x_min + 1;
                            shade_at(
                                self.cam,
                                self.shapes,
                                r.x_min + i as u32 % rw,
                                r.y_min + i as u32 / rw,
                            )
                        });
                    off_f[ri][i] += arm * shade;
                }
            }
        }
        self.rects
            .iter()
            .zip(&off_f)
            .map(|(r, b)| region_frame(r, b))
            .collect()
    }
}

/// Whether the centroid detector's result on the regions might differ on the full frame: its
/// pixel set reaches an edge of its region that is not the image's (the set grown over the
/// full frame could go on there), or the shape tests failed (the set's size and covering are
/// those of the full frame's set only if it stayed inside).
fn set_may_go_on(result: &Result<Detection, DetectError>, rects: &[Rect], w: u32, h: u32) -> bool {
    let [x0, y0, x1, y1] = match result {
        Ok(d) => d.rect,
        Err(DetectError::Ambiguous { .. }) => return true,
        Err(_) => return false,
    };
    rects
        .iter()
        .filter(|r| r.x_min <= x0 && r.y_min <= y0 && x1 <= r.x_max && y1 <= r.y_max)
        .any(|r| {
            (x0 == r.x_min && r.x_min > 0)
                || (y0 == r.y_min && r.y_min > 0)
                || (x1 == r.x_max && r.x_max + 1 < w)
                || (y1 == r.y_max && r.y_max + 1 < h)
        })
}

impl StereoCameras {
    /// One stereo observation: `u = (u1, u2, u3, u4)` in pixels, or the first camera's failure.
    ///
    /// `lamp` is the lamp's true position (m, base frame; from the rig); `model` and `joints`
    /// pose the links that may hide it. The lamp-off frame needed by dubious cases is rendered
    /// with fresh noise from `rng`.
    pub fn observe(
        &self,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<Vector4<f64>, DetectError> {
        self.observe_posed(model, &model.link_poses(joints), lamp, rng)
    }

    /// [`StereoCameras::observe`] with the detector's details for both cameras.
    pub fn observe_detailed(
        &self,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<[Detection; NUM_CAMERAS], DetectError> {
        self.detect_posed(model, &model.link_poses(joints), lamp, rng)
    }

    /// [`StereoCameras::observe`] for links already posed (`poses`: the model's forward
    /// kinematics at the joints, [`ArmModel::link_poses`]; [`crate::rig::Rig::link_poses`]).
    pub fn observe_posed(
        &self,
        model: &ArmModel,
        poses: &LinkPoses,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<Vector4<f64>, DetectError> {
        let [a, b] = self.detect_posed(model, poses, lamp, rng)?;
        Ok(Vector4::new(
            a.position.x,
            a.position.y,
            b.position.x,
            b.position.y,
        ))
    }

    /// Both cameras' detections for links already posed.
    fn detect_posed(
        &self,
        model: &ArmModel,
        poses: &LinkPoses,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<[Detection; NUM_CAMERAS], DetectError> {
        let shapes = posed_shapes(model, poses);
        let a = self.observe_with(0, &shapes, lamp, rng)?;
        let b = self.observe_with(1, &shapes, lamp, rng)?;
        Ok([a, b])
    }

    /// One camera's observation.
    pub fn observe_camera(
        &self,
        k: usize,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<Detection, DetectError> {
        let poses = model.link_poses(joints);
        self.observe_with(k, &posed_shapes(model, &poses), lamp, rng)
    }

    /// [`StereoCameras::observe_camera`] as if the arm covered none of the lamp: its whole spot
    /// (the arm's image and everything else as they are). For measuring what occlusion does
    /// (`examples/detector_error.rs --occlusion`), not for observing.
    pub fn observe_camera_unoccluded(
        &self,
        k: usize,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<Detection, DetectError> {
        let poses = model.link_poses(joints);
        let shapes = posed_shapes(model, &poses);
        let uv = self.actual[k]
            .project(lamp)
            .ok_or(DetectError::NotVisible {
                camera: k,
                cause: NotVisibleCause::OutOfImage,
            })?;
        let whole = self.lamp_spot(k, lamp, uv);
        self.detect_regions(k, &shapes, lamp, uv, Some(whole), rng)
    }

    /// One camera's observation for shapes already posed: the lamp's spot as the arm leaves it
    /// (its disk's rays cast with the fast path of [`super::occlusion::lamp_coverage`]), the
    /// region render, or the full frame when the regions may not hold the brightest pixels;
    /// the detector decides, and a failure on a lamp the arm covers wholly is told as occluded.
    fn observe_with(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: &Point3<f64>,
        rng: &mut impl Rng,
    ) -> Result<Detection, DetectError> {
        let cam = &self.actual[k];
        let uv = cam.project(lamp).ok_or(DetectError::NotVisible {
            camera: k,
            cause: NotVisibleCause::OutOfImage,
        })?;
        let cover = self.coverage(k, shapes, lamp, true);
        let seen = self.seen_lamp_spot(k, lamp, uv, &cover);
        self.detect_regions(k, shapes, lamp, uv, seen, rng)
            .map_err(|e| self.explain(k, shapes, &cover, e))
    }

    /// [`Self::observe_with`] once the lamp's spot is known (`None`: wholly covered).
    fn detect_regions(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: &Point3<f64>,
        uv: Vector2<f64>,
        seen: Option<Spot>,
        rng: &mut impl Rng,
    ) -> Result<Detection, DetectError> {
        let cam = &self.actual[k];
        let (w, h) = (cam.width, cam.height);
        // A wholly covered lamp adds nothing; its (one-pixel) region stays where it would be.
        let lamp_spot = seen.unwrap_or(Spot {
            amplitude: 0.0,
            ..self.lamp_spot(k, lamp, uv)
        });
        let mut spots: Vec<Spot> = Vec::with_capacity(1 + self.disturbances.reflexes[k].len());
        spots.push(lamp_spot);
        spots.extend(self.reflex_spots(k));
        let centroid = self.config.detector.method == DetectionMethod::Centroid;
        let rects: Vec<Rect> = merge_rects(
            spots
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    let r = s.rect(w, h)?;
                    // The centroid detector reads the background on a ring outside the lamp's
                    // brightest set: the lamp's region reaches past it.
                    Some(if centroid && i == 0 {
                        r.grown(CENTROID_RING_PX + 1, w, h)
                    } else {
                        r
                    })
                })
                .collect(),
        );
        let regions = Regions {
            cam,
            shapes,
            rects,
            spots,
            bg: self.config.noise.background,
            sigma: self.disturbances.noise_sigma,
            arm: self.config.noise.arm_contrast as f32,
            shade_all: centroid,
        };
        let mut on_f: Vec<Vec<f32>> = regions.render(&regions.spots, rng);
        // The brightest rounded pixel: `to_u8` of the largest value, since rounding and
        // clipping never reverse an order (and a NaN, which `f32::max` passes over, gives 0).
        let region_max = to_u8(
            on_f.iter()
                .flat_map(|b| b.iter().copied())
                .fold(f32::NEG_INFINITY, f32::max),
        ) as f64;
        let ceiling = regions.bg + self.config.noise.arm_contrast + 6.0 * regions.sigma + 1.0;
        if region_max <= ceiling {
            // The regions may not hold the frame's brightest pixels: search the full frame.
            let on_full = self.render_full_spot(k, shapes, seen, rng);
            return self.detector.detect(k, &[on_full], || {
                Ok(vec![self.render_full_spot(k, shapes, None, rng)])
            });
        }
        let shaded = regions.shade_brightest(&mut on_f, region_max);
        let on: Vec<Frame> = regions
            .rects
            .iter()
            .zip(&on_f)
            .map(|(r, b)| region_frame(r, b))
            .collect();
        let result = self
            .detector
            .detect(k, &on, || Ok(regions.lamp_off(&on, &shaded, rng)));
        if centroid && set_may_go_on(&result, &regions.rects, w, h) {
            // The centroid's pixel set may go on past its region (a dim or partly covered
            // lamp over the arm's image): only the full frame holds all of it.
            let on_full = self.render_full_spot(k, shapes, seen, rng);
            return self.detector.detect(k, &[on_full], || {
                Ok(vec![self.render_full_spot(k, shapes, None, rng)])
            });
        }
        result
    }

    /// Render camera `k`'s whole frame: background, the arm's shaded silhouette, the lamp (if
    /// `lamp_on` and its centre projects into the image; the part of its disk the arm leaves
    /// uncovered), reflexes and noise.
    pub fn render_full(
        &self,
        k: usize,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        lamp_on: bool,
        rng: &mut impl Rng,
    ) -> Frame {
        let poses = model.link_poses(joints);
        self.render_full_with(k, &posed_shapes(model, &poses), lamp, lamp_on, rng)
    }

    /// [`StereoCameras::render_full`] for shapes already posed. The lamp's disk is sampled
    /// without the fast path (every shape's ray cast), the reference for the region render.
    pub(super) fn render_full_with(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: &Point3<f64>,
        lamp_on: bool,
        rng: &mut impl Rng,
    ) -> Frame {
        let seen = if lamp_on && let Some(uv) = self.actual[k].project(lamp) {
            let cover = self.coverage(k, shapes, lamp, false);
            self.seen_lamp_spot(k, lamp, uv, &cover)
        } else {
            None
        };
        self.render_full_spot(k, shapes, seen, rng)
    }

    /// The full frame with the lamp's spot `lamp` (if any), the reflexes, the arm and noise.
    fn render_full_spot(
        &self,
        k: usize,
        shapes: &[PosedShape],
        lamp: Option<Spot>,
        rng: &mut impl Rng,
    ) -> Frame {
        let cam = &self.actual[k];
        let bg = self.config.noise.background as f32;
        let arm = self.config.noise.arm_contrast as f32;
        let base: Vec<f32> = if arm > 0.0 {
            arm_shading(cam, shapes)
                .into_iter()
                .map(|s| bg + arm * s)
                .collect()
        } else {
            vec![bg; cam.width as usize * cam.height as usize]
        };
        let mut spots: Vec<Spot> = self.reflex_spots(k).collect();
        spots.extend(lamp);
        render_full_over(
            base,
            cam.width,
            cam.height,
            &spots,
            self.disturbances.noise_sigma,
            rng,
        )
    }
}
