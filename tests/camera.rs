//! The cameras and the lamp detector: placement, detection accuracy against the exact
//! projection, consistency tests against reflexes, occlusion, the paper's Fig. 5 plateaus,
//! disturbances, and PNG export.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector2, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::camera::*;
use visuomotor::robot::rest_pose;
use visuomotor::robot::{ArmModel, Joints};

const SHOULDER: Point3<f64> = Point3::new(0.0, 0.0, 0.6718);

/// The workspace of section III-C as used here: the sphere segment of radius 1 m around the
/// shoulder in front of the robot (x >= 0.3 m), above the table (z >= 0.15 m).
fn in_workspace(p: &Point3<f64>, radius: f64) -> bool {
    (p - SHOULDER).norm() <= radius && p.x >= 0.3 && p.z >= 0.15
}

fn cams() -> StereoCameras {
    StereoCameras::new(StereoConfig::default()).unwrap()
}

/// Random joint angles (one posture family) whose lamp lies in the workspace.
fn workspace_pose(model: &ArmModel, rng: &mut ChaCha8Rng) -> Joints {
    loop {
        let q = Joints::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-0.5..2.5),
            rng.random_range(-3.5..0.5),
        );
        if in_workspace(&model.lamp_position(&q), 0.95) {
            return q;
        }
    }
}

/// Joint angles that put the lamp at `target` (Newton on the analytic FK, from `q0`).
fn solve_ik(model: &ArmModel, target: &Point3<f64>, q0: Joints) -> Joints {
    let mut q = q0;
    for _ in 0..50 {
        let e = target - model.lamp_position(&q);
        if e.norm() < 1e-10 {
            break;
        }
        let mut j = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let mut dq = Joints::zeros();
            dq[k] = 1e-7;
            let d = (model.lamp_position(&(q + dq)) - model.lamp_position(&(q - dq))) / 2e-7;
            j.set_column(k, &d);
        }
        q += j.lu().solve(&e).expect("IK Jacobian singular");
    }
    assert!(
        (model.lamp_position(&q) - target).norm() < 1e-8,
        "IK did not converge"
    );
    q
}

#[test]
fn default_config_validates_and_names_bad_keys() {
    let c = StereoConfig::default();
    c.validate().unwrap();
    // Round trip through TOML, and partial files fill in defaults.
    let text = toml::to_string(&c).unwrap();
    assert_eq!(toml::from_str::<StereoConfig>(&text).unwrap(), c);
    let partial: StereoConfig = toml::from_str("[noise]\nsigma = 5.0\n").unwrap();
    assert_eq!(partial.noise.sigma, 5.0);
    assert_eq!(partial.cameras, c.cameras);
    assert!(toml::from_str::<StereoConfig>("[lamp]\nradius = 0.01\ncolour = 3\n").is_err());

    let mut bad = c.clone();
    bad.cameras[1].focal_px = [740.0, -1.0];
    let e = bad.validate().unwrap_err();
    assert_eq!(
        format!("{} {}", e.key, e.reason)
            .split(" (")
            .next()
            .unwrap(),
        "cameras[1].focal_px must be positive"
    );
    let mut bad = c.clone();
    bad.cameras[0].look_at = bad.cameras[0].position;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("cameras[0].look_at")
    );
    let mut bad = c.clone();
    bad.cameras[0].up = [1.0, 0.0, 0.0];
    bad.cameras[0].position = [3.0, 0.0, 0.0];
    bad.cameras[0].look_at = [0.0, 0.0, 0.0];
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("cameras[0].up")
    );
    let mut bad = c.clone();
    bad.detector.max_set_size = 1;
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("detector.max_set_size")
    );
    let mut bad = c.clone();
    bad.noise.sigma = f64::NAN;
    assert!(
        StereoCameras::new(bad)
            .unwrap_err()
            .to_string()
            .starts_with("noise.sigma")
    );
}

#[test]
fn default_cameras_see_the_whole_workspace_50_degrees_apart() {
    let cams = cams();
    let (a, b) = (cams.camera(0), cams.camera(1));
    let angle = a.forward().angle(&b.forward()).to_degrees();
    assert!((angle - 50.0).abs() < 1.0, "disparity {angle:.1} deg");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut n = 0;
    let mut margin = f64::INFINITY;
    while n < 20_000 {
        let p = SHOULDER
            + Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
        if !in_workspace(&p, 1.0) {
            continue;
        }
        n += 1;
        for k in 0..2 {
            let uv = cams
                .project(k, &p)
                .unwrap_or_else(|| panic!("{p} outside camera {k}"));
            let c = cams.camera(k);
            margin = margin
                .min(uv.x + 0.5)
                .min(uv.y + 0.5)
                .min(c.width as f64 - 0.5 - uv.x)
                .min(c.height as f64 - 0.5 - uv.y);
        }
    }
    assert!(margin > 10.0, "workspace margin only {margin:.1} px");
    // About 3.7 mm per pixel at the workspace centre.
    let centre = Point3::new(0.54, 0.0, 0.74);
    let depth = a.to_camera(&centre).z;
    let mm = a.metres_per_pixel(depth) * 1e3;
    assert!((3.4..4.0).contains(&mm), "{mm:.2} mm/px");
}

#[test]
fn projection_follows_pixel_centre_convention() {
    let cams = cams();
    let c = cams.camera(0);
    // The look-at point projects onto the principal point (279.5, 239.5): the image centre,
    // between the four middle pixels 279/280 and 239/240.
    let la = Point3::from(cams.config().cameras[0].look_at);
    let uv = c.project(&la).unwrap();
    assert!((uv - Vector2::new(279.5, 239.5)).norm() < 1e-9);
    // The ray through a pixel centre projects back onto it.
    let px = Vector2::new(17.0, 401.0);
    let p = c.position() + c.ray_direction(&px) * 2.5;
    assert!((c.project(&p).unwrap() - px).norm() < 1e-9);
    // Behind the camera: no projection.
    let behind = c.position() - c.forward();
    assert!(c.project(&behind).is_none());
}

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
            cause: NotVisibleCause::Occluded { link, shape },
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

/// The paper's Fig. 5: a straight transversal horizontal test move of the lamp in small steps,
/// repeated five times (round trip), gives image coordinates that rise in 0.5-pixel plateaus,
/// with flanks only as wide as pixel jitter (our simulated arm repeats exactly).
/// Set VISUOMOTOR_FIG5_CSV=path to write the curves.
#[test]
fn fig5_transversal_move_rises_in_half_pixel_plateaus() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Start near the workspace centre, 2.7 m from the cameras (3.7 mm per pixel).
    let start = Point3::new(0.6, -0.06, 0.74);
    let q0 = solve_ik(&model, &start, rest_pose());
    assert!(in_workspace(&start, 0.95));
    let step = 0.2e-3; // 0.2 mm
    let steps = 60; // 12 mm
    let mut qs = Vec::new();
    let mut q = q0;
    for i in 0..=steps {
        let p = start + Vector3::new(0.0, i as f64 * step, 0.0);
        q = solve_ik(&model, &p, q);
        qs.push((p, q));
    }
    // 5 round trips: rows of (displacement index, u).
    let mut runs: Vec<Vec<(usize, nalgebra::Vector4<f64>)>> = Vec::new();
    for _ in 0..5 {
        for forward in [true, false] {
            let order: Vec<usize> = if forward {
                (0..=steps).collect()
            } else {
                (0..=steps).rev().collect()
            };
            let run = order
                .into_iter()
                .map(|i| {
                    let (p, q) = &qs[i];
                    (i, cams.observe(&model, q, p, &mut rng).unwrap())
                })
                .collect();
            runs.push(run);
        }
    }
    if let Ok(path) = std::env::var("VISUOMOTOR_FIG5_CSV") {
        let mut s = String::from("pass,displacement_mm,u1,u2,u3,u4,exact1,exact2,exact3,exact4\n");
        for (r, run) in runs.iter().enumerate() {
            for (i, u) in run {
                let e = cams.project_stereo(&qs[*i].0).unwrap();
                s += &format!(
                    "{r},{:.2},{},{},{},{},{:.4},{:.4},{:.4},{:.4}\n",
                    *i as f64 * step * 1e3,
                    u[0],
                    u[1],
                    u[2],
                    u[3],
                    e[0],
                    e[1],
                    e[2],
                    e[3]
                );
            }
        }
        std::fs::write(path, s).unwrap();
    }
    let mut table = vec![vec![Vec::new(); steps + 1]; 4];
    for run in &runs {
        for (i, u) in run {
            for c in 0..4 {
                assert_eq!(
                    (u[c] * 2.0).fract(),
                    0.0,
                    "u{} = {} off the 0.5 grid",
                    c + 1,
                    u[c]
                );
                table[c][*i].push(u[c]);
            }
        }
    }
    // The horizontal coordinates u1, u3 rise (+y is to the right in both cameras) by several
    // half-pixel plateaus; each plateau spans many 0.2 mm steps.
    let first = &runs[0];
    for c in [0, 2] {
        let vals: Vec<f64> = first.iter().map(|(_, u)| u[c]).collect();
        let rise = vals[steps] - vals[0];
        let levels = {
            let mut v: Vec<i64> = vals.iter().map(|x| (x * 2.0) as i64).collect();
            v.dedup();
            v.len()
        };
        assert!(rise >= 2.5, "u{} rises only {rise} px over 12 mm", c + 1);
        assert!(levels >= 6, "u{}: only {levels} plateaus", c + 1);
        // Plateaus: consecutive values mostly equal; changes are half-pixel steps.
        let changes: Vec<f64> = vals
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d != 0.0)
            .collect();
        assert!(
            changes.iter().all(|d| d.abs() <= 1.0),
            "u{}: jumps {changes:?}",
            c + 1
        );
        let halves = changes.iter().filter(|d| d.abs() == 0.5).count();
        assert!(
            halves * 10 >= changes.len() * 9,
            "u{}: steps {changes:?}",
            c + 1
        );
        let mean_plateau = (steps + 1) as f64 / changes.len() as f64;
        assert!(
            mean_plateau >= 3.0,
            "u{}: plateaus {mean_plateau:.1} steps long",
            c + 1
        );
        // Narrow flanks: at each displacement, the ten passes agree within one half-pixel step.
        for (i, col) in table[c].iter().enumerate() {
            let (lo, hi) = col
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            assert!(hi - lo <= 0.5, "u{} at step {i}: spread {lo}..{hi}", c + 1);
        }
    }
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

#[test]
fn snapshot_writes_two_pngs_with_the_lamp_where_the_arm_is() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let q = rest_pose();
    let lamp = model.lamp_position(&q);
    let dir = std::env::temp_dir().join(format!("visuomotor-camera-test-{}", std::process::id()));
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let snap = cams.snapshot(&model, &q, &lamp, &dir, &mut rng).unwrap();
    for k in 0..2 {
        let img = image::open(&snap.files[k]).unwrap().to_luma8();
        assert_eq!(img.dimensions(), (560, 480));
        let exact = snap.projections[k].unwrap();
        let det = snap.detections[k].as_ref().unwrap();
        assert!((det.position - Vector2::from(exact)).amax() <= 1.0);
        // The saturated pixels are at the lamp, and the arm is drawn: many pixels well above
        // the background near the lamp.
        let sat: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|p| p.2.0[0] == 255)
            .map(|p| (p.0, p.1))
            .collect();
        assert_eq!(sat.len(), det.set_size);
        let arm = img.pixels().filter(|p| (50..200).contains(&p.0[0])).count();
        assert!(arm > 2000, "arm silhouette covers only {arm} pixels");
    }
    std::fs::remove_dir_all(&dir).unwrap();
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
