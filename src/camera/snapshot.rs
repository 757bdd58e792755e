//! Exporting one stereo frame pair as PNG files, with the detector's result on them.

use super::occlusion::posed_shapes;
use super::{DetectError, Detection, NUM_CAMERAS, NotVisibleCause, StereoCameras};
use crate::robot::{ArmModel, Joints};
use nalgebra::Point3;
use rand::Rng;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What [`StereoCameras::snapshot`] wrote and found.
#[derive(Debug, Clone, Serialize)]
pub struct Snapshot {
    /// The PNG files, one per camera (full frames, lamp on).
    pub files: Vec<PathBuf>,
    /// The lamp's position (m).
    pub lamp_m: [f64; 3],
    /// Exact projections of the lamp centre (actual cameras), if inside the images.
    pub projections: [Option<[f64; 2]>; NUM_CAMERAS],
    /// The detector's result on each exported frame.
    pub detections: [Result<Detection, DetectError>; NUM_CAMERAS],
}

impl StereoCameras {
    /// Export one stereo frame pair as `camera0.png`, `camera1.png` in `dir` (created if
    /// needed), lamp on, and run the detector on the exported frames.
    pub fn snapshot(
        &self,
        model: &ArmModel,
        joints: &Joints,
        lamp: &Point3<f64>,
        dir: &Path,
        rng: &mut impl Rng,
    ) -> std::io::Result<Snapshot> {
        std::fs::create_dir_all(dir)?;
        let poses = model.link_poses(joints);
        let shapes = posed_shapes(model, &poses);
        let mut files = Vec::new();
        let mut detections = Vec::new();
        for k in 0..NUM_CAMERAS {
            let on = self.render_full_with(k, &shapes, lamp, true, rng);
            let path = dir.join(format!("camera{k}.png"));
            on.save_png(&path)?;
            files.push(path);
            // As an observation: out of the image from geometry, else the detector decides.
            let det = match self.project(k, lamp) {
                None => Err(DetectError::NotVisible {
                    camera: k,
                    cause: NotVisibleCause::OutOfImage,
                }),
                Some(_) => {
                    let cover = self.coverage(k, &shapes, lamp, false);
                    self.detector
                        .detect(k, &[on], || {
                            Ok(vec![self.render_full_with(k, &shapes, lamp, false, rng)])
                        })
                        .map_err(|e| self.explain(k, &shapes, &cover, e))
                }
            };
            detections.push(det);
        }
        let p = |k: usize| self.project(k, lamp).map(|v| [v.x, v.y]);
        let mut it = detections.into_iter();
        Ok(Snapshot {
            files,
            lamp_m: [lamp.x, lamp.y, lamp.z],
            projections: [p(0), p(1)],
            detections: [it.next().unwrap(), it.next().unwrap()],
        })
    }
}
