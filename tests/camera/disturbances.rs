//! Run-time disturbances: lamp dimming, sensor noise, calibration drift, and their save and
//! restore.

use super::support::cams;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::{DetectError, PinholeCamera, StereoCameras};
use visuomotor::robot::{ArmModel, rest_pose};

#[test]
fn lamp_dimming_degrades_then_fails_and_noise_jitters() {
    let model = ArmModel::puma562().unwrap();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut cams = cams();
    let exact = cams.project_stereo(&lamp).unwrap();
    // Mildly dimmed: still saturated, a smaller set, same accuracy.
    cams.set_lamp_dimming(0.6).unwrap();
    let d = cams.observe_detailed(&model, &q, &lamp, &mut rng).unwrap();
    assert!(d[0].set_size <= 4 && d[0].brightness == 255, "{d:?}");
    // Dimmed below saturation: the brightest set shrinks to a single noisy pixel. The on/off
    // test confirms the lamp, but the size test fails: ambiguous. A detector that accepts
    // single pixels finds the lamp to within whole pixels.
    cams.set_lamp_dimming(0.25).unwrap();
    for _ in 0..10 {
        match cams.observe(&model, &q, &lamp, &mut rng) {
            Err(DetectError::Ambiguous { set_size: 1, .. }) => {}
            other => panic!("expected ambiguous, got {other:?}"),
        }
    }
    let mut lenient = cams.config().clone();
    lenient.detector.min_set_size = 1;
    let mut lenient = StereoCameras::new(lenient).unwrap();
    lenient.set_lamp_dimming(0.25).unwrap();
    for _ in 0..10 {
        let d = lenient
            .observe_detailed(&model, &q, &lamp, &mut rng)
            .unwrap();
        for (k, d) in d.iter().enumerate() {
            assert!(d.brightness < 255 && d.on_off_response.unwrap() > 50.0);
            assert!((d.position - exact.fixed_rows::<2>(2 * k)).amax() <= 1.5);
        }
    }
    // Almost dark: the full frame is searched; the lamp is lost among the arm and the noise.
    cams.set_lamp_dimming(0.02).unwrap();
    let e = cams.observe(&model, &q, &lamp, &mut rng).unwrap_err();
    assert!(
        matches!(
            e,
            DetectError::SpuriousReflex { .. } | DetectError::Ambiguous { .. }
        ),
        "{e}"
    );
    assert!(cams.set_lamp_dimming(-1.0).is_err());
    // Strong intensity noise: detections still near the projection, more jitter.
    cams.reset_disturbances();
    cams.set_noise_sigma(12.0).unwrap();
    let mut worst = 0f64;
    for _ in 0..50 {
        if let Ok(u) = cams.observe(&model, &q, &lamp, &mut rng) {
            worst = worst.max((u - exact).amax());
        }
    }
    assert!(worst <= 2.0, "worst {worst}");
}

#[test]
fn calibration_drift_moves_the_image_and_keeps_the_nominal_calibration() {
    let model = ArmModel::puma562().unwrap();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut cams = cams();
    cams.set_noise_sigma(0.0).unwrap();
    let nominal = cams.project_stereo(&lamp).unwrap();
    // Camera 1's mount turns 0.2 degrees about its vertical axis and slides 5 mm to the right;
    // camera 0's zoom drifts by 1%.
    let offset = Isometry3::from_parts(
        Translation3::new(0.005, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.2f64.to_radians()),
    );
    cams.set_camera_pose_offset(1, offset).unwrap();
    cams.set_focal_scale(0, 1.01).unwrap();
    let drifted = cams.project_stereo(&lamp).unwrap();
    assert!(
        (drifted - nominal).amax() > 1.0,
        "drift moved the image by {}",
        drifted - nominal
    );
    let u = cams.observe(&model, &q, &lamp, &mut rng).unwrap();
    assert!(
        (u - drifted).amax() <= 0.5,
        "detection follows the actual cameras"
    );
    for k in 0..2 {
        let p = cams.project_nominal(k, &lamp).unwrap();
        assert!((p - nominal.fixed_rows::<2>(2 * k)).norm() < 1e-12);
        assert_eq!(
            cams.nominal_camera(k),
            &PinholeCamera::from_config(&cams.config().cameras[k])
        );
    }
    // Disturbances serialise (an experiment saves them with its state) and reset.
    let saved = serde_json::to_string(cams.disturbances()).unwrap();
    cams.reset_disturbances();
    assert!((cams.project_stereo(&lamp).unwrap() - nominal).amax() < 1e-12);
    cams.set_disturbances(serde_json::from_str(&saved).unwrap())
        .unwrap();
    assert!((cams.project_stereo(&lamp).unwrap() - drifted).amax() < 1e-12);
    assert!(cams.set_focal_scale(0, 0.0).is_err());
    assert!(cams.set_focal_scale(2, 1.0).is_err());
}
