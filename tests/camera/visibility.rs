//! Occlusion by the arm and a lamp outside the image: a lamp the forearm hides is not found in
//! the image, and the failure names the forearm; a lamp outside the image is not visible from
//! geometry, before any image is searched; the geometric query of the ray to the lamp's centre.
//! (Partly covered lamps, and what a reflex does beside a hidden one: `occlusion.rs`.)

use super::support::{cams, workspace_pose};
use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::{DetectError, NotVisibleCause};
use visuomotor::robot::{ArmModel, Joints, rest_pose};

#[test]
fn forearm_hiding_the_lamp_is_not_visible_in_that_camera() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // The arm reaches back over its shoulder (upper arm vertical, forearm horizontal, turned
    // 30 degrees): camera 0 looks along the forearm at the lamp behind it, camera 1 sees it.
    let q = Joints::new(30f64.to_radians(), 90f64.to_radians(), 0.0);
    let lamp = model.lamp_position(&q);
    assert!(
        cams.project(0, &lamp).is_some(),
        "lamp projects into camera 0"
    );
    match cams.observe(&model, &q, &lamp, &mut rng) {
        Err(DetectError::NotVisible {
            camera: 0,
            cause: NotVisibleCause::Occluded { link, shape, .. },
        }) => {
            assert_eq!(link, "link3");
            assert_eq!(shape, "forearm");
        }
        other => panic!("expected camera 0 occluded by the forearm, got {other:?}"),
    }
    let d = cams.observe_camera(1, &model, &q, &lamp, &mut rng).unwrap();
    assert!((d.position - cams.project(1, &lamp).unwrap()).amax() <= 1.0);
    // The full-frame render of camera 0 shows no lamp: nothing is saturated.
    let f = cams.render_full(0, &model, &q, &lamp, true, &mut rng);
    assert!(f.data.iter().all(|&v| v < 200));
    // In the rest pose both cameras see the lamp; in the front workspace it is never hidden.
    let r = rest_pose();
    let lr = model.lamp_position(&r);
    assert!(cams.visibility(0, &model, &r, &lr).is_ok());
    assert!(cams.visibility(1, &model, &r, &lr).is_ok());
    for _ in 0..300 {
        let q = workspace_pose(&model, &mut rng);
        let p = model.lamp_position(&q);
        for k in 0..2 {
            assert!(
                cams.visibility(k, &model, &q, &p).is_ok(),
                "{q} hidden from {k}"
            );
        }
    }
}

#[test]
fn lamp_outside_the_image_is_not_visible() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let q = rest_pose();
    // A point far to the side of camera 1's view, and one behind camera 0.
    let side = Point3::new(0.5, 4.0, 0.8);
    assert!(matches!(
        cams.observe_camera(1, &model, &q, &side, &mut rng),
        Err(DetectError::NotVisible {
            camera: 1,
            cause: NotVisibleCause::OutOfImage
        })
    ));
    let behind = cams.camera(0).position() - cams.camera(0).forward() * 0.5;
    assert!(matches!(
        cams.observe(&model, &q, &behind, &mut rng),
        Err(DetectError::NotVisible {
            camera: 0,
            cause: NotVisibleCause::OutOfImage
        })
    ));
}
