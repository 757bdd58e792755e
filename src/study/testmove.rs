//! Fig. 5, the measurement: a straight transversal test move of the lamp in small steps, on the
//! rapier arm, watched by the cameras: the image coordinates rise in 0.5-pixel plateaus, and
//! repeating the path (five round trips) broadens the flanks only by the arm's repeatability.
//! The points are written to `<base>.csv` and plotted by `report` ([`report::figures::fig5`]).

use super::{StudyError, TestMoveError};
use crate::camera::{DetectionMethod, StereoCameras, StereoConfig};
use crate::report::{self, TestPoint};
use crate::rig::{Rig, RigError, move_to};
use crate::robot::{ArmModel, Joints, MotionLimits};
use crate::safety::{SafetyChecker, SafetyConfig};
use crate::sim::{RapierArm, ServoConfig};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;
use std::path::Path;

/// The test move: from the pose `centre` (rad), the lamp moves along the base frame's y axis
/// (horizontal, across the cameras' view) over `length` (m) in steps of `step` (m), `round_trips`
/// times there and back.
pub fn test_move(
    centre: &Joints,
    length: f64,
    step: f64,
    round_trips: usize,
    seed: u64,
) -> Result<Vec<TestPoint>, TestMoveError> {
    test_move_with(
        StereoConfig::default(),
        centre,
        length,
        step,
        round_trips,
        seed,
    )
}

/// [`test_move`] watched by cameras of one's own (another detector method, say).
pub fn test_move_with(
    cameras: StereoConfig,
    centre: &Joints,
    length: f64,
    step: f64,
    round_trips: usize,
    seed: u64,
) -> Result<Vec<TestPoint>, TestMoveError> {
    let model = ArmModel::puma562()?;
    let cams = StereoCameras::new(cameras).map_err(|e| TestMoveError::Cameras(e.into()))?;
    let mut rig = RapierArm::new(
        model.clone(),
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        ServoConfig::default(),
        *centre,
    )
    .map_err(TestMoveError::Arm)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let p0: Point3<f64> = model.lamp_position(centre);
    let dir = Vector3::y();
    let n = (length / step).round() as usize;
    let mut path: Vec<usize> = Vec::new();
    for _ in 0..round_trips {
        path.extend(0..=n);
        path.extend((0..n).rev());
    }
    let mut q = *centre;
    let mut out = Vec::with_capacity(path.len());
    for k in path {
        let d = k as f64 * step;
        let at_mm = d * 1e3;
        let rig_error = |source: RigError| TestMoveError::Rig { at_mm, source };
        q = model
            .inverse_position(&(p0 + dir * d), &q)
            .ok_or(TestMoveError::NoInverse { at_mm })?;
        move_to(&mut rig, &q).map_err(rig_error)?;
        let lamp = rig.lamp_truth().map_err(rig_error)?;
        let joints = rig.encoders().map_err(rig_error)?;
        let u = cams
            .observe(rig.model(), &joints, &lamp, &mut rng)
            .map_err(|source| TestMoveError::Observe { at_mm, source })?;
        out.push(TestPoint {
            commanded: d,
            displacement: (lamp - p0).dot(&dir),
            u,
        });
    }
    Ok(out)
}

/// The default test pose: the lamp in the middle of the workspace, in front of both cameras.
pub fn default_centre() -> Joints {
    Joints::new(0.0, 30f64.to_radians(), -150f64.to_radians())
}

/// The test move's points as `<base>.csv` (mm and pixels).
fn test_move_csv(pts: &[TestPoint]) -> String {
    let mut csv = String::from("commanded_mm,displacement_mm,u1,u2,u3,u4\n");
    for p in pts {
        let _ = writeln!(
            csv,
            "{:.4},{:.4},{},{},{},{}",
            p.commanded * 1e3,
            p.displacement * 1e3,
            p.u[0],
            p.u[1],
            p.u[2],
            p.u[3]
        );
    }
    csv
}

/// Run the test move with the paper's detector and with the centroid detector (beyond the
/// paper) and write `<base>.csv` and `<base>-centroid.csv`, then (through `report`) both side
/// by side in `<base>.png` and `<base>.svg`. Returns the paper's detector's points.
pub fn figure5(base: &Path) -> Result<Vec<TestPoint>, StudyError> {
    let pts = test_move(&default_centre(), 0.030, 0.0002, 5, 5)?;
    let mut centroid_cams = StereoConfig::default();
    centroid_cams.detector.method = DetectionMethod::Centroid;
    let centroid = test_move_with(centroid_cams, &default_centre(), 0.030, 0.0002, 5, 5)?;
    let name = base
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    for (path, p) in [
        (base.with_extension("csv"), &pts),
        (
            base.with_file_name(format!("{name}-centroid.csv")),
            &centroid,
        ),
    ] {
        std::fs::write(&path, test_move_csv(p))
            .map_err(|source| StudyError::Write { path, source })?;
    }
    report::figures::fig5_methods(base, &pts, &centroid)?;
    Ok(pts)
}
