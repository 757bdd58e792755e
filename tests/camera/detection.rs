//! The paper's lamp detector (section III-B) against the exact projection, the region render
//! against the full frame, and frames it cannot use.

use super::support::{cams, workspace_pose};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::{
    CameraError, DetectError, DetectionMethod, Detector, DetectorConfig, Frame, StereoCameras,
    StereoConfig,
};
use visuomotor::robot::{ArmModel, Joints};

#[test]
fn detection_agrees_with_projection_within_half_pixel() {
    let model = ArmModel::puma562().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Noise-free: the rectangle centre is within 0.5 px of the exact projection, always.
    let mut quiet = cams();
    quiet.set_noise_sigma(0.0).unwrap();
    let noisy = cams();
    let (mut n, mut within, mut worst, mut sizes) = (0usize, 0usize, 0f64, Vec::new());
    for _ in 0..400 {
        let q = workspace_pose(&model, &mut rng);
        let lamp = model.lamp_position(&q);
        let exact = quiet.project_stereo(&lamp).unwrap();
        let u = quiet.observe(&model, &q, &lamp, &mut rng).unwrap();
        for i in 0..4 {
            assert!((u[i] * 2.0).fract() == 0.0, "{u} not on the 0.5 grid");
            assert!(
                (u[i] - exact[i]).abs() <= 0.5,
                "noise-free u{} = {} vs exact {}",
                i + 1,
                u[i],
                exact[i]
            );
        }
        // With the default sensor noise (sigma 2 gray levels) a pixel at the saturation edge
        // may flicker in or out of the set, moving an edge of the rectangle by one pixel and
        // the centre by 0.5 px: rarely beyond 0.5 px, never beyond 1 px.
        let d = noisy.observe_detailed(&model, &q, &lamp, &mut rng).unwrap();
        for (k, det) in d.iter().enumerate() {
            sizes.push(det.set_size as f64);
            for i in 0..2 {
                let e = (det.position[i] - exact[2 * k + i]).abs();
                worst = worst.max(e);
                n += 1;
                if e <= 0.5 {
                    within += 1;
                }
            }
        }
    }
    let frac = within as f64 / n as f64;
    assert!(worst <= 1.0, "worst error {worst} px");
    assert!(frac >= 0.97, "only {:.1}% within 0.5 px", 100.0 * frac);
    let mean_size = sizes.iter().sum::<f64>() / sizes.len() as f64;
    assert!(
        (3.5..=7.0).contains(&mean_size),
        "brightest set holds {mean_size:.1} pixels on average (paper: about 5)"
    );
}

#[test]
fn full_frame_and_region_renders_give_the_same_detection() {
    let model = ArmModel::puma562().unwrap();
    let mut cams = cams();
    cams.set_noise_sigma(0.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // The arm stretched towards camera 0: the gripper behind the lamp brightens the spot's rim,
    // so the brightest set grows (the region render must shade those pixels too).
    let front = Joints::new(25f64.to_radians(), 10f64.to_radians(), -100f64.to_radians());
    let lamp = model.lamp_position(&front);
    let mut c = cams.config().clone();
    c.noise.arm_contrast = 0.0;
    let mut no_arm = StereoCameras::new(c).unwrap();
    no_arm.set_noise_sigma(0.0).unwrap();
    let with = cams
        .observe_camera(0, &model, &front, &lamp, &mut rng)
        .unwrap();
    let without = no_arm
        .observe_camera(0, &model, &front, &lamp, &mut rng)
        .unwrap();
    assert!(with.set_size > without.set_size, "{with:?} vs {without:?}");
    let mut poses = vec![front];
    poses.extend((0..10).map(|_| workspace_pose(&model, &mut rng)));
    for q in poses {
        let lamp = model.lamp_position(&q);
        for k in 0..2 {
            let fast = cams.observe_camera(k, &model, &q, &lamp, &mut rng).unwrap();
            let full = cams.render_full(k, &model, &q, &lamp, true, &mut rng);
            assert_eq!((full.width, full.height), (560, 480));
            let mut off_called = false;
            let slow = cams
                .detector()
                .detect(k, &[full], || {
                    off_called = true;
                    Err(CameraError::FrameSource("not needed".into()))
                })
                .unwrap();
            assert!(!off_called, "a clean lamp must not need the lamp-off frame");
            assert_eq!(fast, slow);
        }
    }
    // Dubious cases agree too: an unsaturated (dimmed) lamp in front of the gripper, checked
    // by the on/off test, and a reflex that joins the brightest set.
    let full_detect = |cams: &StereoCameras, rng: &mut ChaCha8Rng| {
        let on = cams.render_full(0, &model, &front, &lamp, true, rng);
        let off = cams.render_full(0, &model, &front, &lamp, false, rng);
        cams.detector().detect(0, &[on], || Ok(vec![off]))
    };
    let peak = cams.lamp_peak(0, &lamp).unwrap();
    cams.set_lamp_dimming(180.0 / peak).unwrap();
    let fast = cams.observe_camera(0, &model, &front, &lamp, &mut rng);
    // Passed the on/off test: accepted, or the lamp with a single brightest pixel.
    assert!(
        matches!(&fast, Ok(d) if d.brightness < 255 && d.on_off_response.is_some())
            || matches!(fast, Err(DetectError::Ambiguous { .. })),
        "{fast:?}"
    );
    assert_eq!(fast, full_detect(&cams, &mut rng));
    cams.set_lamp_dimming(1.0).unwrap();
    let at = cams.project(0, &lamp).unwrap() + Vector2::new(30.0, -20.0);
    cams.add_reflex(0, at, 900.0).unwrap();
    let fast = cams.observe_camera(0, &model, &front, &lamp, &mut rng);
    assert!(
        matches!(fast, Err(DetectError::SpuriousReflex { .. })),
        "{fast:?}"
    );
    assert_eq!(fast, full_detect(&cams, &mut rng));
}

#[test]
fn detector_handles_bad_frames() {
    let det = Detector::new(DetectorConfig::default());
    let e = det.detect(0, &[], || Ok(vec![])).unwrap_err();
    assert!(matches!(e, DetectError::BadFrame { camera: 0, .. }));
    let broken = Frame {
        x0: 0,
        y0: 0,
        width: 4,
        height: 4,
        data: vec![0; 3],
    };
    assert!(det.detect(1, &[broken], || Ok(vec![])).is_err());
    // A big bright blob: shape test fails, lamp-off frame cannot be had.
    let mut f = Frame::filled(10, 20, 8, 8, 30);
    for v in f.data.iter_mut().take(40) {
        *v = 255;
    }
    let e = det
        .detect(1, &[f], || {
            Err(CameraError::FrameSource("grabber timeout".into()))
        })
        .unwrap_err();
    assert!(e.to_string().contains("grabber timeout"), "{e}");
}

/// RMS (px) of the 2-D error against the exact projection, largest error, and how many of the
/// visible lamps were not found, over `poses` for camera rigs `cams` (both cameras).
fn error_against_projection(
    cams: &StereoCameras,
    model: &ArmModel,
    poses: &[Joints],
    rng: &mut ChaCha8Rng,
) -> (f64, f64, usize, usize) {
    let (mut sq, mut worst, mut n, mut lost) = (0.0, 0f64, 0usize, 0usize);
    for q in poses {
        let lamp = model.lamp_position(q);
        for k in 0..2 {
            let exact = cams.project(k, &lamp).unwrap();
            match cams.observe_camera(k, model, q, &lamp, rng) {
                Ok(d) => {
                    let e = (d.position - exact).norm();
                    assert!(e.is_finite(), "{d:?}");
                    sq += e * e;
                    worst = worst.max(e);
                    n += 1;
                }
                Err(DetectError::NotVisible { .. }) => {}
                Err(_) => lost += 1,
            }
        }
    }
    ((sq / n.max(1) as f64).sqrt(), worst, lost, n + lost)
}

fn with_method(method: DetectionMethod) -> StereoCameras {
    let mut c = StereoConfig::default();
    c.detector.method = method;
    StereoCameras::new(c).unwrap()
}

/// Beyond the paper: the centroid detector is sub-pixel (docs/detector.md over 10,000 poses:
/// RMS 0.08-0.10 px against 0.25-0.27 px for the rectangle centre, largest 0.26 against 0.67),
/// and finds a lamp dimmed to 0.3 that no longer saturates, which the paper's detector loses
/// (one-pixel brightest set: "ambiguous").
#[test]
fn centroid_detector_is_sub_pixel_and_finds_a_dimmed_lamp() {
    let model = ArmModel::puma562().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let poses: Vec<Joints> = (0..300).map(|_| workspace_pose(&model, &mut rng)).collect();
    let mut rect = with_method(DetectionMethod::Rectangle);
    let mut cent = with_method(DetectionMethod::Centroid);
    let (rms_r, worst_r, lost_r, _) = error_against_projection(&rect, &model, &poses, &mut rng);
    let (rms_c, worst_c, lost_c, _) = error_against_projection(&cent, &model, &poses, &mut rng);
    eprintln!(
        "rectangle RMS {rms_r:.3} px (worst {worst_r:.3}), centroid {rms_c:.3} (worst {worst_c:.3})"
    );
    assert_eq!((lost_r, lost_c), (0, 0));
    // The paper's detector: within half a pixel of rounding, and no better than exact rounding
    // to 0.5 px (RMS 0.204 px).
    assert!((0.2..0.35).contains(&rms_r), "rectangle RMS {rms_r}");
    assert!(
        rms_c < 0.12 && worst_c < 0.4,
        "centroid RMS {rms_c}, worst {worst_c}"
    );
    for cams in [&mut rect, &mut cent] {
        cams.set_lamp_dimming(0.3).unwrap();
    }
    let (_, _, lost_r, n_r) = error_against_projection(&rect, &model, &poses, &mut rng);
    let (rms_c, worst_c, lost_c, n_c) = error_against_projection(&cent, &model, &poses, &mut rng);
    eprintln!(
        "dimmed to 0.3: rectangle lost {lost_r} of {n_r}, centroid lost {lost_c} of {n_c} (RMS {rms_c:.3} px)"
    );
    assert!(
        lost_r * 2 > n_r,
        "the paper's detector found a dimmed lamp: lost {lost_r} of {n_r}"
    );
    assert!(lost_c * 100 <= n_c, "centroid lost {lost_c} of {n_c}");
    assert!(
        rms_c < 0.12 && worst_c < 0.4,
        "dimmed: centroid RMS {rms_c}, worst {worst_c}"
    );
}

/// The centroid detector gives the same position on the region render as on the full frame
/// (its background ring and the arm behind the lamp included), and still refuses a reflex.
#[test]
fn centroid_full_frame_and_region_renders_agree() {
    let model = ArmModel::puma562().unwrap();
    let mut cams = with_method(DetectionMethod::Centroid);
    cams.set_noise_sigma(0.0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let front = Joints::new(25f64.to_radians(), 10f64.to_radians(), -100f64.to_radians());
    let mut poses = vec![front];
    poses.extend((0..20).map(|_| workspace_pose(&model, &mut rng)));
    for q in &poses {
        let lamp = model.lamp_position(q);
        for k in 0..2 {
            let fast = cams.observe_camera(k, &model, q, &lamp, &mut rng).unwrap();
            let full = cams.render_full(k, &model, q, &lamp, true, &mut rng);
            let slow = cams
                .detector()
                .detect(k, &[full], || {
                    Err(CameraError::FrameSource("not needed".into()))
                })
                .unwrap();
            assert!(
                (fast.position - slow.position).norm() < 0.02
                    && fast.set_size.abs_diff(slow.set_size) <= 1,
                "region {fast:?} vs full frame {slow:?}"
            );
        }
    }
    let lamp = model.lamp_position(&front);
    let at = cams.project(0, &lamp).unwrap() + Vector2::new(30.0, -20.0);
    cams.add_reflex(0, at, 900.0).unwrap();
    let r = cams.observe_camera(0, &model, &front, &lamp, &mut rng);
    assert!(
        matches!(r, Err(DetectError::SpuriousReflex { .. })),
        "{r:?}"
    );
}
