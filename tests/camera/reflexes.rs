//! Spurious reflexes: rejected by the on/off test rather than reported as the lamp, and masked
//! when the detector is told to.

use super::support::cams;
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::{DetectError, Reflex, StereoCameras, StereoConfig};
use visuomotor::robot::{ArmModel, rest_pose};

#[test]
fn brighter_reflex_is_rejected_not_reported_as_the_lamp() {
    let model = ArmModel::puma562().unwrap();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut cams = cams();
    let peak = cams.lamp_peak(1, &lamp).unwrap();
    // A glint twice as bright as the lamp, 80 px away in camera 1.
    let at = cams.project(1, &lamp).unwrap() + Vector2::new(-80.0, 40.0);
    cams.add_reflex(1, at, 2.0 * peak).unwrap();
    // Camera 0 is unaffected; camera 1 rejects the frame as a spurious reflex.
    assert!(cams.observe_camera(0, &model, &q, &lamp, &mut rng).is_ok());
    for _ in 0..20 {
        match cams.observe(&model, &q, &lamp, &mut rng) {
            Err(DetectError::SpuriousReflex {
                camera: 1,
                brightness: 255,
                response,
                ..
            }) => assert!(response < 50.0),
            other => panic!("expected a spurious reflex in camera 1, got {other:?}"),
        }
    }
    // A reflex dimmer than the lamp's saturated core does not disturb the detection.
    cams.clear_reflexes();
    cams.add_reflex(1, at, 150.0).unwrap();
    let exact = cams.project(1, &lamp).unwrap();
    let d = cams.observe_camera(1, &model, &q, &lamp, &mut rng).unwrap();
    assert!((d.position - exact).amax() <= 1.0);
    assert_eq!(
        d.on_off_response, None,
        "a clean lamp needs no lamp-off frame"
    );

    // With the lamp dimmed below saturation, a brighter (unsaturated) lamp-sized reflex is the
    // brightest set and passes the shape tests; the unsaturated maximum is dubious, and the
    // on/off test exposes it.
    cams.clear_reflexes();
    cams.set_lamp_dimming(0.2).unwrap();
    let dim = cams.lamp_peak(1, &lamp).unwrap();
    assert!(dim + 30.0 < 200.0, "dimmed lamp still saturates ({dim})");
    cams.add_reflex_spot(
        1,
        Reflex {
            position: [at.x, at.y],
            intensity: 210.0,
            sigma_px: 0.8,
        },
    )
    .unwrap();
    match cams.observe_camera(1, &model, &q, &lamp, &mut rng) {
        Err(DetectError::SpuriousReflex { camera: 1, .. }) => {}
        other => panic!("expected a spurious reflex, got {other:?}"),
    }
}

#[test]
fn masking_reflexes_finds_the_lamp_beside_a_saturated_or_brighter_reflex() {
    let model = ArmModel::puma562().unwrap();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut config = StereoConfig::default();
    config.detector.mask_reflexes = true;
    let mut masked = StereoCameras::new(config).unwrap();
    let mut paper = cams();
    let clean = paper
        .observe_camera(1, &model, &q, &lamp, &mut rng)
        .unwrap();
    let peak = paper.lamp_peak(1, &lamp).unwrap();
    let at = paper.project(1, &lamp).unwrap() + Vector2::new(-80.0, 40.0);

    // 1. A saturating glint 80 px away: it joins the lamp's saturated core in the brightest
    //    set. The paper's detector fails; the masking one reports the lamp where it was.
    for c in [&mut paper, &mut masked] {
        c.add_reflex(1, at, 2.0 * peak).unwrap();
    }
    for _ in 0..10 {
        assert!(matches!(
            paper.observe_camera(1, &model, &q, &lamp, &mut rng),
            Err(DetectError::SpuriousReflex { camera: 1, .. })
        ));
        let d = masked
            .observe_camera(1, &model, &q, &lamp, &mut rng)
            .unwrap();
        assert_eq!(d.position, clean.position, "{d:?}");
        assert_eq!(d.brightness, 255);
        assert!(d.on_off_response.unwrap() >= 50.0);
    }

    // 2. The lamp dimmed below saturation and an unsaturated lamp-sized reflex brighter than it:
    //    the reflex is the brightest set and passes the shape test, the on/off test exposes it;
    //    masked, the reflex is masked and what is left is the dimmed lamp: found, or, as an
    //    unsaturated lamp's brightest set is mostly a single pixel (sensor noise), reported
    //    ambiguous, as the paper's detector reports it without any reflex. Never the reflex.
    for c in [&mut paper, &mut masked] {
        c.clear_reflexes();
        c.set_lamp_dimming(0.2).unwrap();
        c.add_reflex_spot(
            1,
            Reflex {
                position: [at.x, at.y],
                intensity: 210.0,
                sigma_px: 0.8,
            },
        )
        .unwrap();
    }
    let exact = paper.project(1, &lamp).unwrap();
    for _ in 0..20 {
        assert!(matches!(
            paper.observe_camera(1, &model, &q, &lamp, &mut rng),
            Err(DetectError::SpuriousReflex { camera: 1, .. })
        ));
        match masked.observe_camera(1, &model, &q, &lamp, &mut rng) {
            Ok(d) => {
                assert!((d.position - exact).amax() <= 1.0, "{d:?} vs {exact}");
                assert!(d.brightness < 255 && d.on_off_response.unwrap() >= 50.0);
            }
            Err(DetectError::Ambiguous { camera: 1, .. }) => {}
            other => panic!("expected the lamp or an ambiguous image, got {other:?}"),
        }
    }

    // 3. No lamp to speak of (dimmed to nothing): nothing responds, the reflex is still
    //    reported as what it is.
    masked.set_lamp_dimming(0.0).unwrap();
    assert!(matches!(
        masked.observe_camera(1, &model, &q, &lamp, &mut rng),
        Err(DetectError::SpuriousReflex { camera: 1, .. })
    ));
}
