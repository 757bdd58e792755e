//! Occlusion decided in the image (issue 26, "Visibility from geometry"): a lamp partly behind a
//! link loses the light of its covered part, and its image moves toward the part still seen; a
//! lamp wholly hidden leaves the detector to decide on what the image holds, so a lamp-like
//! reflex fools the paper's detector unless its on/off test is asked.
//!
//! The poses: the arm reaching back over its shoulder (upper arm vertical, forearm horizontal)
//! puts the lamp behind the forearm for camera 0 at a waist angle of 30 degrees; at 16.2
//! degrees camera 1 sees the lamp at the forearm's edge, about half of its disk covered (the
//! ray to its centre just clear).

use super::support::{cams, workspace_pose};
use nalgebra::{Point3, Vector2, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::{
    DetectError, Detection, DetectionMethod, Frame, NotVisibleCause, StereoCameras, StereoConfig,
};
use visuomotor::robot::{ArmModel, Joints};

/// The arm reaching back over its shoulder, turned `waist_deg`.
fn over_the_shoulder(waist_deg: f64) -> Joints {
    Joints::new(waist_deg.to_radians(), 90f64.to_radians(), 0.0)
}

/// The lamp's disk as camera `k` sees it, sampled on a 16 x 16 grid: points in the plane through
/// the lamp's centre across the line of sight (along the image's x and y axes), with their
/// offsets in units of the disk's radius.
fn disk_points(
    cams: &StereoCameras,
    k: usize,
    lamp: &Point3<f64>,
) -> Vec<(Point3<f64>, Vector2<f64>)> {
    let cam = cams.camera(k);
    let r = cams.config().lamp.radius;
    let e = (lamp - cam.position()).normalize();
    let uv = cam.project_unbounded(lamp).unwrap();
    let axis = |d: Vector2<f64>| {
        let v: Vector3<f64> = cam.ray_direction(&(uv + d)) - cam.ray_direction(&uv);
        (v - e * v.dot(&e)).normalize()
    };
    let (a, b) = (axis(Vector2::new(1.0, 0.0)), axis(Vector2::new(0.0, 1.0)));
    let n = 16;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let s = Vector2::new(i as f64 + 0.5, j as f64 + 0.5) * (2.0 / n as f64)
                - Vector2::new(1.0, 1.0);
            if s.norm() <= 1.0 {
                out.push((lamp + r * (a * s.x + b * s.y), s));
            }
        }
    }
    out
}

/// The covered fraction of the lamp's disk in camera `k` (each sample point tested by the
/// geometric ray of [`StereoCameras::visibility`]) and the centroid of the part still seen, in
/// units of the disk's radius along the image axes.
fn coverage(cams: &StereoCameras, model: &ArmModel, q: &Joints, k: usize) -> (f64, Vector2<f64>) {
    let lamp = model.lamp_position(q);
    let pts = disk_points(cams, k, &lamp);
    let (mut covered, mut open, mut n_open) = (0usize, Vector2::zeros(), 0usize);
    for (p, s) in &pts {
        if matches!(
            cams.visibility(k, model, q, p),
            Err(NotVisibleCause::Occluded { .. })
        ) {
            covered += 1;
        } else {
            open += s;
            n_open += 1;
        }
    }
    (
        covered as f64 / pts.len() as f64,
        open / n_open.max(1) as f64,
    )
}

/// The lamp's light in camera `k`'s full frame (gray levels summed over the frame, lamp on minus
/// lamp off, no noise), divided by `rho^2` (rho the disk's radius in pixels at the lamp's depth),
/// so that poses at different depths compare. The lamp is dimmed so that nothing saturates.
fn light_per_area(cams: &StereoCameras, model: &ArmModel, q: &Joints, k: usize) -> f64 {
    let lamp = model.lamp_position(q);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let on: Frame = cams.render_full(k, model, q, &lamp, true, &mut rng);
    let off: Frame = cams.render_full(k, model, q, &lamp, false, &mut rng);
    let light: f64 = on
        .data
        .iter()
        .zip(&off.data)
        .map(|(a, b)| *a as f64 - *b as f64)
        .sum();
    let cam = cams.camera(k);
    let rho = cam.fx * cams.config().lamp.radius / cam.to_camera(&lamp).z;
    light / (rho * rho)
}

fn rig(method: DetectionMethod, sigma: f64) -> StereoCameras {
    let mut c = StereoConfig::default();
    c.detector.method = method;
    c.noise.sigma = sigma;
    StereoCameras::new(c).unwrap()
}

#[test]
fn a_half_covered_lamp_loses_the_light_of_its_covered_part() {
    let model = ArmModel::puma562().unwrap();
    let k = 1;
    let half = over_the_shoulder(16.2);
    let open = over_the_shoulder(24.0);
    let mut cams = rig(DetectionMethod::Centroid, 0.0);
    let (covered, _) = coverage(&cams, &model, &half, k);
    assert!(
        (0.4..=0.6).contains(&covered),
        "the pose covers {covered:.2} of the disk"
    );
    assert_eq!(coverage(&cams, &model, &open, k).0, 0.0);
    assert!(
        cams.visibility(k, &model, &half, &model.lamp_position(&half))
            .is_ok(),
        "the ray to the lamp's centre is clear"
    );
    // The light reaching the camera: the covered part's is missing.
    let peak = cams.lamp_peak(k, &model.lamp_position(&open)).unwrap();
    cams.set_lamp_dimming(150.0 / peak).unwrap();
    let ratio = light_per_area(&cams, &model, &half, k) / light_per_area(&cams, &model, &open, k);
    eprintln!("covered {covered:.3}: light {ratio:.3} of the uncovered lamp's");
    assert!(
        (ratio - (1.0 - covered)).abs() < 0.15,
        "a lamp {:.0}% covered sends {:.0}% of its light to the camera",
        100.0 * covered,
        100.0 * ratio
    );
}

#[test]
fn a_half_covered_lamps_centroid_moves_to_the_part_seen() {
    let model = ArmModel::puma562().unwrap();
    let k = 1;
    let half = over_the_shoulder(16.2);
    let cams = rig(DetectionMethod::Centroid, 0.0);
    let (covered, seen) = coverage(&cams, &model, &half, k);
    assert!((0.4..=0.6).contains(&covered), "covers {covered:.2}");
    // The sub-pixel centroid follows the part seen (a half disk's centroid lies 4/(3 pi) = 0.42
    // radii from the centre) or the detector's shape tests reject the image.
    let lamp = model.lamp_position(&half);
    let exact = cams.project(k, &lamp).unwrap();
    let cam = cams.camera(k);
    let rho = cam.fx * cams.config().lamp.radius / cam.to_camera(&lamp).z;
    let expected = seen * rho;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    match cams.observe_camera(k, &model, &half, &lamp, &mut rng) {
        Ok(d) => {
            let moved = (d.position - exact).dot(&expected.normalize());
            eprintln!(
                "centroid moved {moved:.3} px toward the part seen (its centroid {:.3} px away)",
                expected.norm()
            );
            assert!(
                moved > 0.5 * expected.norm(),
                "half-covered lamp detected at {:?}, {:.3} px from its centre's projection toward the part seen, whose centroid is {:.3} px away: {d:?}",
                d.position,
                moved,
                expected.norm()
            );
        }
        Err(e) => assert!(
            e.to_string().contains("ambiguous"),
            "only the shape tests may reject a half-covered lamp: {e}"
        ),
    }
}

#[test]
fn a_hidden_lamp_beside_a_lamp_like_reflex_gives_a_false_detection() {
    let model = ArmModel::puma562().unwrap();
    let q = over_the_shoulder(30.0);
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let base = cams();
    assert_eq!(
        coverage(&base, &model, &q, 0).0,
        1.0,
        "camera 0 sees none of the lamp"
    );
    // Hidden and alone: nothing in the image is the lamp, the detector says so.
    match base.observe_camera(0, &model, &q, &lamp, &mut rng) {
        Err(e) => assert!(e.to_string().contains("forearm"), "{e}"),
        Ok(d) => panic!("a hidden lamp was found: {d:?}"),
    }
    // A glint as bright and as large as a lamp, 40 px away: the image holds a saturated spot of
    // a lamp's shape. The paper's detector checks on/off only in dubious cases, so it takes the
    // glint for the lamp, as would the sub-pixel centroid.
    let at = base.project(0, &lamp).unwrap() + Vector2::new(40.0, -10.0);
    for method in [DetectionMethod::Rectangle, DetectionMethod::Centroid] {
        let mut cams = rig(method, 2.0);
        cams.add_reflex(0, at, 800.0).unwrap();
        match cams.observe_camera(0, &model, &q, &lamp, &mut rng) {
            Ok(d) => assert!(
                (d.position - at).norm() <= 0.5,
                "{method:?}: a false detection at the glint expected, got {d:?}"
            ),
            Err(e) => panic!(
                "{method:?}: a hidden lamp beside a lamp-like glint gives a false detection at the glint ({at:?}), got: {e}"
            ),
        }
    }
}

#[test]
fn a_hidden_lamps_lamp_like_reflex_is_rejected_by_the_on_off_test() {
    let model = ArmModel::puma562().unwrap();
    let q = over_the_shoulder(30.0);
    let lamp = model.lamp_position(&q);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let at = cams().project(0, &lamp).unwrap() + Vector2::new(40.0, -10.0);
    for method in [DetectionMethod::Rectangle, DetectionMethod::Centroid] {
        // Asked to check on/off always, the detector sees that the glint does not respond.
        let mut c = rig(method, 2.0).config().clone();
        c.detector.always_check_on_off = true;
        let mut checking = StereoCameras::new(c).unwrap();
        checking.add_reflex(0, at, 800.0).unwrap();
        match checking.observe_camera(0, &model, &q, &lamp, &mut rng) {
            Err(e) => assert!(
                e.to_string().contains("spurious reflex"),
                "{method:?}: the on/off test must reject the glint: {e}"
            ),
            Ok(d) => panic!("{method:?}: the on/off test let the glint pass: {d:?}"),
        }
    }
}

/// The detector's own verdict: an observation's failure on a wholly covered lamp is told as
/// occluded with the detector's report inside.
fn verdict(r: Result<Detection, DetectError>) -> Result<Detection, DetectError> {
    match r {
        Err(DetectError::NotVisible {
            cause: NotVisibleCause::Occluded {
                detector: Some(d), ..
            },
            ..
        }) => Err(*d),
        other => other,
    }
}

/// The region render with its fast path (shapes far from the line of sight are not cast
/// against) gives the detections of the full frame, rendered with every ray cast: the same
/// result, the same rectangle, the same centroid (within 0.02 px and a pixel of the set, as in
/// `detection.rs`: the two renders add the arm's shade in another order), on poses that sweep
/// the lamp from behind the forearm into the open (partly covered views among them), poses
/// that hide it, and workspace poses; the lamp as it is and dimmed; without noise, so that
/// both renders hold the same image.
#[test]
fn full_frames_and_the_region_render_agree_on_partly_covered_lamps() {
    let model = ArmModel::puma562().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // Camera 1 sees the lamp come out from behind the forearm between 12.6 and 20.6 degrees;
    // camera 0 has it hidden there.
    let mut poses: Vec<Joints> = (0..=18)
        .map(|i| over_the_shoulder(12.0 + 0.5 * i as f64))
        .collect();
    poses.extend((0..4).map(|_| workspace_pose(&model, &mut rng)));
    let (mut partly, mut hidden) = (0usize, 0usize);
    for method in [DetectionMethod::Rectangle, DetectionMethod::Centroid] {
        for dimming in [1.0, 0.5] {
            let mut cams = rig(method, 0.0);
            cams.set_lamp_dimming(dimming).unwrap();
            for q in &poses {
                let lamp = model.lamp_position(q);
                for k in 0..2 {
                    let c = coverage(&cams, &model, q, k).0;
                    if method == DetectionMethod::Rectangle && dimming == 1.0 {
                        partly += (c > 0.0 && c < 1.0) as usize;
                        hidden += (c == 1.0) as usize;
                    }
                    let fast = verdict(cams.observe_camera(k, &model, q, &lamp, &mut rng));
                    let on = cams.render_full(k, &model, q, &lamp, true, &mut rng);
                    let slow = cams.detector().detect(k, &[on], || {
                        Ok(vec![cams.render_full(k, &model, q, &lamp, false, &mut rng)])
                    });
                    let what =
                        format!("{method:?}, dimmed {dimming}, {q}, camera {k}, covered {c:.2}");
                    match (&fast, &slow, method) {
                        (Ok(a), Ok(b), DetectionMethod::Centroid) => assert!(
                            (a.position - b.position).norm() < 0.02
                                && a.set_size.abs_diff(b.set_size) <= 1,
                            "{what}: region {a:?} vs full frame {b:?}"
                        ),
                        _ => assert_eq!(fast, slow, "{what}"),
                    }
                }
            }
        }
    }
    eprintln!("{partly} partly covered views, {hidden} wholly covered");
    assert!(
        partly >= 15 && hidden >= 5,
        "{partly} partly, {hidden} wholly covered views"
    );
}

/// Same seeds, same images and the same detections, on a partly covered lamp with the sensor
/// noise on: the disk's rays draw no random numbers, the noise is drawn region by region in a
/// fixed order, and the stream ends where it ended before.
#[test]
fn partly_covered_observations_are_deterministic() {
    let model = ArmModel::puma562().unwrap();
    let cams = rig(DetectionMethod::Centroid, 2.0);
    let q = over_the_shoulder(16.2);
    let lamp = model.lamp_position(&q);
    let run = || {
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let d = cams.observe_camera(1, &model, &q, &lamp, &mut rng);
        let f = cams.render_full(1, &model, &q, &lamp, true, &mut rng);
        (d, f.data, rng.random::<u64>())
    };
    let (a, b) = (run(), run());
    assert!(a.0.is_ok(), "{:?}", a.0);
    assert_eq!(a, b);
}
