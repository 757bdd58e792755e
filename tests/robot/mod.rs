//! The arm: URDF loading, analytic kinematics against the rapier multibody and against the DH
//! formula, servo settling, joint limits, geometry changes, and broken URDFs.

use crate::common::{self, bin, kinematic_arm, rapier_arm};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::{ArmModel, Joints, LAMP_LINK, MotionLimits, Segment, dh_wrist_and_tool};

fn random_pose(model: &ArmModel, rng: &mut ChaCha8Rng) -> Joints {
    let lim = model.joint_limits();
    Joints::from_fn(|k, _| rng.random_range(lim[k].0..lim[k].1))
}

#[test]
fn urdf_kinematics_equals_standard_dh() {
    let model = ArmModel::puma562().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Lamp: 0.05625 m flange + 0.14 m = 0.19625 m beyond the wrist centre along z6.
    for _ in 0..500 {
        let q = random_pose(&model, &mut rng);
        let a = model.lamp_position(&q);
        let b = dh_wrist_and_tool(&model.full_angles(&q), 0.19625);
        assert!((a - b).norm() < 1e-9, "URDF FK {a} vs DH {b}");
    }
}

/// Why a link's `<inertial>` cannot belong to a rigid body, or None if it can: the mass must be
/// positive and finite, and the principal inertias (eigenvalues of the tensor at the centre of
/// mass) positive, each at most the sum of the other two (the triangle inequality: the second
/// moments sum(m x^2) = (Iyy + Izz - Ixx) / 2 etc. of a real body are not negative).
fn inertial_fault(i: &urdf_rs::Inertial) -> Option<String> {
    let m = i.mass.value;
    if !(m.is_finite() && m > 0.0) {
        return Some(format!("mass {m} kg"));
    }
    let t = &i.inertia;
    let tensor = nalgebra::Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    if !tensor.iter().all(|v| v.is_finite()) {
        return Some(format!("non-finite inertia {tensor:?}"));
    }
    let p = tensor.symmetric_eigenvalues();
    if let Some(k) = (0..3).find(|&k| p[k] <= 0.0) {
        return Some(format!(
            "principal inertia {:.3e} kg m^2 is not positive",
            p[k]
        ));
    }
    for k in 0..3 {
        let others = p[(k + 1) % 3] + p[(k + 2) % 3];
        if p[k] > others * (1.0 + 1e-12) {
            return Some(format!(
                "principal inertias {:.4e}, {:.4e}, {:.4e} kg m^2: {:.4e} exceeds the sum of the \
                 other two ({others:.4e})",
                p[0], p[1], p[2], p[k]
            ));
        }
    }
    None
}

#[test]
fn every_link_is_a_physical_rigid_body() {
    let path = visuomotor::robot::default_urdf_path();
    let robot = urdf_rs::read_file(&path).unwrap();
    assert!(robot.links.len() >= 9, "{} links", robot.links.len());
    let faults: Vec<String> = robot
        .links
        .iter()
        .filter_map(|l| inertial_fault(&l.inertial).map(|f| format!("{}: {f}", l.name)))
        .collect();
    assert!(faults.is_empty(), "{}: {faults:#?}", path.display());
    // The check itself can fail: the inertias this file had before (link 1's transverse 0.001
    // against 0.35 axial, link 3's 0.066 + 0.0125 < 0.086), a negative one and no mass.
    let inertial = |m: f64, ixx: f64, iyy: f64, izz: f64| urdf_rs::Inertial {
        mass: urdf_rs::Mass { value: m },
        inertia: urdf_rs::Inertia {
            ixx,
            iyy,
            izz,
            ..Default::default()
        },
        ..Default::default()
    };
    for bad in [
        inertial(10.0, 0.001, 0.001, 0.35),
        inertial(4.8, 0.066, 0.0125, 0.086),
        inertial(1.0, 0.01, -0.001, 0.01),
        inertial(0.0, 0.01, 0.01, 0.01),
    ] {
        assert!(inertial_fault(&bad).is_some(), "{bad:?} accepted");
    }
    // A rotated tensor is checked by its principal values, not its diagonal: principal
    // (0.02, 0.1, 0.13) is no body (0.13 > 0.02 + 0.1), yet turned 45 degrees about y its
    // diagonal (0.075, 0.1, 0.075) passes the triangle test; (0.02, 0.1, 0.11) is a body.
    for (big, ok) in [(0.13, false), (0.11, true)] {
        let mut t = inertial(1.0, (0.02 + big) / 2.0, 0.1, (0.02 + big) / 2.0);
        t.inertia.ixz = (big - 0.02) / 2.0;
        assert_eq!(inertial_fault(&t).is_none(), ok, "{t:?}");
    }
}

#[test]
fn forward_kinematics_agrees_with_multibody_in_200_poses() {
    let model = ArmModel::puma562().unwrap();
    let mut arm = rapier_arm(model.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut worst: f64 = 0.0;
    for _ in 0..250 {
        let q = random_pose(&model, &mut rng);
        let sim = arm.static_lamp_position(&q);
        let fk = model.lamp_position(&q);
        worst = worst.max((sim - fk).norm());
        // Every link frame, not only the lamp.
        let poses = model.link_poses(&q);
        for (l, p) in poses.iter().enumerate() {
            let s = arm.link_position(l);
            assert!(
                (s - nalgebra::Point3::from(p.translation.vector)).norm() < 1e-4,
                "link {l} at {q:?}"
            );
        }
    }
    assert!(
        worst < 1e-4,
        "worst lamp disagreement {:.4} mm",
        worst * 1e3
    );
    let _ = LAMP_LINK;
}

#[test]
fn servo_settles_on_commanded_angles() {
    let model = ArmModel::puma562().unwrap();
    let mut arm = rapier_arm(model);
    for target in [
        Joints::new(0.5, 0.3, -1.2),
        Joints::new(-0.4, -0.2, -2.0),
        Joints::new(0.0, 0.8, -0.9),
    ] {
        let report = move_to(&mut arm, &target).expect("move");
        let err = (report.joints - target).amax();
        assert!(err < 1e-3, "settled {err:.2e} rad from the target");
        // And it stays there.
        let q = arm.encoders().unwrap();
        assert!((q - target).amax() < 1e-3);
        assert!(report.duration > 0.0 && report.cycles > 0);
    }
}

/// The URDF's joint stops are in the physics: the servo driving joint 1 (waist) 0.3 rad past
/// its upper limit (`RapierArm::cycle` has no safety check, as a runaway controller would) is
/// held at the stop. rapier's limit constraint takes part only while the joint is past it
/// (`gate_limit` in src/sim/rapier_arm.rs): this is the case where it must act.
#[test]
fn a_joint_driven_past_its_stop_is_held_at_it() {
    let model = ArmModel::puma562().unwrap();
    let hi = model.joint_limits()[0].1;
    let mut arm = rapier_arm(model);
    let start = arm.state().0;
    let mut setpoint = start;
    let (mut max_q, mut q) = (f64::NEG_INFINITY, start[0]);
    // Ramp the setpoint at 1 rad/s to 0.3 rad beyond the stop, then hold it there 2 s.
    for c in 0..400 {
        setpoint[0] = (start[0] + 0.02 * c as f64).min(hi + 0.3);
        arm.cycle(&setpoint);
        q = arm.state().0[0];
        max_q = max_q.max(q);
    }
    assert!(setpoint[0] > hi + 0.29, "the setpoint went past the stop");
    assert!(
        max_q < hi + 0.01,
        "joint 1 reached {max_q:.4} rad, {:.4} rad past its stop at {hi:.4}",
        max_q - hi
    );
    assert!(
        (q - hi).abs() < 0.01,
        "joint 1 ended at {q:.4} rad, not against its stop at {hi:.4}"
    );
}

/// The kinematic arm hands out the link poses it computed since its last change
/// (`Rig::link_poses`, and its lamp's truth from them): after a move, a segment change and a
/// restored state they are the model's forward kinematics at the angles and geometry then, bit
/// for bit (each check first fills the arm's copy, so a change that left it stale would fail).
#[test]
fn the_kinematic_arms_poses_follow_its_moves_segment_changes_and_restored_states() {
    let mut arm = kinematic_arm(ArmModel::puma562().unwrap());
    let check = |arm: &mut dyn Rig, what: &str| {
        let q = arm.encoders().unwrap();
        let poses = arm.link_poses().unwrap();
        assert_eq!(poses, arm.model().link_poses(&q), "poses {what}");
        let lamp = arm.lamp_truth().unwrap();
        assert_eq!(lamp, arm.model().lamp_position(&q), "lamp {what}");
    };
    check(&mut arm, "at the start");
    move_to(&mut arm, &Joints::new(0.3, 0.2, -1.4)).unwrap();
    check(&mut arm, "after a move");
    arm.change_segment(Segment::Tool, 0.100).unwrap();
    check(&mut arm, "after a segment change");
    let saved = arm.save_state().unwrap();
    move_to(&mut arm, &Joints::new(-0.2, 0.1, -1.0)).unwrap();
    check(&mut arm, "after a second move");
    arm.restore_state(&saved).unwrap();
    check(&mut arm, "after a restored state");
}

#[test]
fn command_outside_the_limits_is_rejected_without_motion() {
    let model = ArmModel::puma562().unwrap();
    for mut arm in [
        Box::new(rapier_arm(model.clone())) as Box<dyn Rig>,
        Box::new(kinematic_arm(model.clone())),
    ] {
        let before = arm.encoders().unwrap();
        let lamp_before = arm.lamp_truth().unwrap();
        let t_before = arm.elapsed();
        let bad = Joints::new(3.0, 0.0, -1.0); // joint 1 limit is +-160 deg
        let err = move_to(arm.as_mut(), &bad).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, RigError::Rejected(_)), "{msg}");
        assert!(msg.contains("joint 1") && msg.contains("limits"), "{msg}");
        assert_eq!(arm.encoders().unwrap(), before);
        assert_eq!(arm.lamp_truth().unwrap(), lamp_before);
        assert_eq!(arm.elapsed(), t_before);
        let nan = Joints::new(f64::NAN, 0.0, -1.0);
        assert!(matches!(
            move_to(arm.as_mut(), &nan),
            Err(RigError::Rejected(_))
        ));
    }
}

#[test]
fn elongation_moves_the_lamp_100mm_along_the_segment() {
    let model = ArmModel::puma562().unwrap();
    let q = Joints::new(0.3, 0.2, -1.4);
    // Kinematic model: exact.
    let mut m2 = model.clone();
    let before = m2.lamp_position(&q);
    let poses = m2.link_poses(&q);
    let axis = poses[LAMP_LINK - 1].rotation * nalgebra::Vector3::z();
    let ch = m2.change_segment(Segment::Tool, 0.100).unwrap();
    assert!(ch.added_shape.is_some());
    let after = m2.lamp_position(&q);
    let d = after - before;
    assert!(
        (d.norm() - 0.100).abs() < 1e-4,
        "moved {:.4} mm",
        d.norm() * 1e3
    );
    assert!((d.normalize() - axis).norm() < 1e-6);

    // Rapier multibody: the joint frame and collider changed, the lamp moved.
    let mut arm = rapier_arm(model.clone());
    move_to(&mut arm, &q).unwrap();
    let b = arm.lamp_truth().unwrap();
    let q_before = arm.encoders().unwrap();
    arm.change_segment(Segment::Tool, 0.100).unwrap();
    let a = arm.lamp_truth().unwrap();
    let q_after = arm.encoders().unwrap();
    // Compare at the same joint angles: FK of the new model at the new encoder readings.
    let expect = m2.lamp_position(&q_after);
    assert!(
        (a - expect).norm() < 1e-4,
        "rapier lamp {:.4} mm from the new geometry",
        (a - expect).norm() * 1e3
    );
    let moved = (a - b).norm();
    assert!(
        (moved - 0.100).abs() < 1e-4 + (q_after - q_before).amax() * 1.2,
        "moved {:.4} mm",
        moved * 1e3
    );
    assert_eq!(arm.model().changes().len(), 1);
    // A motion checked before the change is stale now.
    let other = ArmModel::puma562().unwrap();
    let motion = arm
        .safety()
        .check(
            &other,
            &q_after,
            &Joints::new(0.0, 0.0, -1.5),
            &MotionLimits::default(),
        )
        .unwrap();
    assert!(matches!(arm.execute(&motion), Err(RigError::StaleCheck(_))));
}

#[test]
fn forearm_elongation_moves_the_lamp_along_the_forearm() {
    let mut model = ArmModel::puma562().unwrap();
    let q = Joints::new(-0.2, 0.4, -1.0);
    let before = model.lamp_position(&q);
    let p = model.link_poses(&q);
    let axis = p[4].rotation * nalgebra::Vector3::z();
    model.change_segment(Segment::Forearm, 0.05).unwrap();
    let d = model.lamp_position(&q) - before;
    assert!((d - axis * 0.05).norm() < 1e-9);
    assert!(model.change_segment(Segment::Tool, f64::NAN).is_err());
    assert!(model.change_segment(Segment::Tool, -1.0).is_err());
}

#[test]
fn broken_urdfs_give_errors_naming_file_and_problem() {
    let dir = common::temp_path("visuomotor-urdf", "");
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("nope.urdf");
    let e = ArmModel::load(&missing).unwrap_err().to_string();
    assert!(e.contains("nope.urdf") && e.contains("cannot read"), "{e}");

    let garbage = dir.join("garbage.urdf");
    std::fs::write(&garbage, "<robot name='x'><link name=").unwrap();
    let e = ArmModel::load(&garbage).unwrap_err().to_string();
    assert!(
        e.contains("garbage.urdf") && e.contains("not valid URDF"),
        "{e}"
    );

    let good = std::fs::read_to_string(visuomotor::robot::default_urdf_path()).unwrap();
    let no_elbow = dir.join("no_elbow.urdf");
    std::fs::write(&no_elbow, good.replace("name=\"joint3\"", "name=\"elbow\"")).unwrap();
    let e = ArmModel::load(&no_elbow).unwrap_err().to_string();
    assert!(
        e.contains("no_elbow.urdf") && e.contains("missing joint `joint3`"),
        "{e}"
    );

    let fixed = dir.join("fixed.urdf");
    std::fs::write(
        &fixed,
        good.replacen(
            "name=\"joint2\" type=\"revolute\"",
            "name=\"joint2\" type=\"fixed\"",
            1,
        ),
    )
    .unwrap();
    let e = ArmModel::load(&fixed).unwrap_err().to_string();
    assert!(e.contains("fixed.urdf") && e.contains("joint2"), "{e}");

    // The CLI says the same and exits with 2.
    let out = bin()
        .args(["pose", "--joints", "0,0,-90", "--urdf"])
        .arg(&no_elbow)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing joint `joint3`"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn pose_command_prints_json() {
    let out = bin()
        .args(["pose", "--joints", "20,10,-80", "--dynamics", "kinematic"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let j = v["joints_rad"].as_array().unwrap();
    assert!((j[0].as_f64().unwrap() - 20f64.to_radians()).abs() < 1e-9);
    assert_eq!(v["lamp_m"].as_array().unwrap().len(), 3);
    assert!(v["move_time_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn inverse_position_recovers_poses_of_the_same_posture() {
    let model = ArmModel::puma562().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..50 {
        let q = Joints::new(
            rng.random_range(-0.8..0.8),
            rng.random_range(-0.5..1.5),
            rng.random_range(-3.5..-1.9),
        );
        let p = model.lamp_position(&q);
        let start = q + Joints::new(0.1, -0.1, 0.1);
        let s = model.inverse_position(&p, &start).expect("converges");
        assert!((model.lamp_position(&s) - p).norm() < 1e-5);
        assert!((s - q).amax() < 1e-4, "{s:?} vs {q:?}");
    }
}
