//! The zones: ordinary poses are clear, bad commands are rejected naming link and zone, and a
//! rejection points at a pose where the named link is too close to the named zone.

use super::oracle::Oracle;
use super::support::random_command;
use crate::common::{checker, deg};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::{ArmModel, Joints, MotionLimits, rest_pose};
use visuomotor::safety::RejectionKind;
use visuomotor::sim::KinematicArm;

#[test]
fn rest_pose_and_ordinary_poses_are_clear_and_the_lamp_zone_is_below_the_workspace() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    for q in [
        rest_pose(),
        Joints::new(0.5, 0.3, -1.2),
        Joints::new(-0.4, -0.2, -2.0),
        Joints::new(0.0, 0.8, -0.9),
        Joints::new(0.3, 0.2, -1.4),
        Joints::zeros(),
    ] {
        c.check_pose(&model, &q).unwrap();
        c.watch(&model, &q).unwrap();
    }
    // The shoulder never enters `behind_base`, whatever the waist angle.
    for i in 0..=64 {
        let q1 = (-159.0 + i as f64 * 318.0 / 64.0f64).to_radians();
        let q = Joints::new(q1, 90f64.to_radians(), -90f64.to_radians()); // arm straight up
        c.check_pose(&model, &q)
            .unwrap_or_else(|e| panic!("q1 {q1}: {e}"));
    }
    let ws = c.config().workspace;
    let t = c.config().table;
    assert!(
        ws.min_z > t.top_z + t.margin + 0.01,
        "workspace above the table zone"
    );
}

#[test]
fn known_bad_commands_are_rejected_naming_link_and_zone() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let lim = MotionLimits::default();
    let mut arm = KinematicArm::new(model.clone(), c.clone(), lim, rest_pose()).unwrap();

    // Lowering the arm into the table in front of the robot.
    let into_table = deg(0.0, -5.0, -170.0);
    let e = c
        .check(&model, &rest_pose(), &into_table, &lim)
        .unwrap_err();
    println!("into the table: {e}");
    assert_eq!(e.kind, RejectionKind::Zone);
    assert_eq!(e.zone.as_deref(), Some("table"));
    assert!(
        ["lamp", "gripper"].contains(&e.link.as_deref().unwrap()),
        "{e}"
    );
    assert!(e.reason.contains("enters zone `table`") && e.reason.contains("of the motion"));
    assert!(e.at_fraction > 0.5 && e.at_fraction < 1.0, "{e}");

    // Through the table: both ends clear (the lamp hangs low beside the table), but the waist
    // sweep passes over the front, where the table is. Only a check of the whole path sees it.
    let left = deg(100.0, 0.0, -170.0);
    let right = deg(-70.0, 0.0, -170.0);
    c.check_pose(&model, &left).unwrap();
    c.check_pose(&model, &right).unwrap();
    let e = c.check(&model, &left, &right, &lim).unwrap_err();
    println!("through the table: {e}");
    assert_eq!(e.zone.as_deref(), Some("table"));
    assert!(e.at_fraction > 0.02 && e.at_fraction < 0.98, "{e}");
    assert!(
        e.reason
            .contains(&format!("link `{}`", e.link.as_deref().unwrap()))
    );

    // Reaching behind the base: the upper arm swung back over the shoulder.
    let behind = deg(0.0, 150.0, -120.0);
    let e = c.check(&model, &rest_pose(), &behind, &lim).unwrap_err();
    println!("behind the base: {e}");
    assert_eq!(e.zone.as_deref(), Some("behind_base"));
    assert!(e.reason.contains("zone `behind_base`"));
    // Turning the waist round to face backwards.
    let e = c
        .check(&model, &rest_pose(), &deg(150.0, 40.0, -170.0), &lim)
        .unwrap_err();
    println!("waist backwards: {e}");
    assert_eq!(e.zone.as_deref(), Some("behind_base"));

    // Into the floor beside the table (lowering the arm from `left`).
    let e = c
        .check(&model, &left, &deg(100.0, -30.0, -170.0), &lim)
        .unwrap_err();
    println!("floor: {e}");
    assert_eq!(e.zone.as_deref(), Some("floor"));

    // Joint limits and invalid numbers.
    let e = c
        .check(&model, &rest_pose(), &Joints::new(3.0, 0.5, -2.0), &lim)
        .unwrap_err();
    assert_eq!(e.kind, RejectionKind::JointLimit);
    assert!(e.reason.contains("joint 1"));
    let e = c
        .check(
            &model,
            &rest_pose(),
            &Joints::new(0.0, f64::NAN, -2.0),
            &lim,
        )
        .unwrap_err();
    assert_eq!(e.kind, RejectionKind::InvalidCommand);

    // A rejected command produces no motion at all.
    let q0 = arm.encoders().unwrap();
    let t0 = arm.elapsed();
    for bad in [into_table, behind, deg(150.0, 40.0, -170.0)] {
        match move_to(&mut arm, &bad) {
            Err(RigError::Rejected(r)) => assert!(r.link.is_some() && r.zone.is_some()),
            other => panic!("{other:?}"),
        }
    }
    assert_eq!(arm.encoders().unwrap(), q0);
    assert_eq!(arm.elapsed(), t0);
}

#[test]
fn rejections_point_at_a_pose_where_the_named_link_is_too_close_to_the_named_zone() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let oracle = Oracle::new(&model, &c);
    let mut n = 0;
    let mut q = rest_pose();
    while n < 300 {
        let to = random_command(&model, &q, &mut rng);
        match c.check_path(&model, &q, &to) {
            Err(r) if r.kind == RejectionKind::Zone => {
                n += 1;
                let at = q + (to - q) * r.at_fraction;
                let p = c.proximity(&model, &at).unwrap();
                assert!(p.distance < c.config().clearance + 1e-6, "{r}: {p:?}");
                // The named link is within the clearance of the named zone there.
                let d = oracle.pair_distance(
                    &model,
                    &at,
                    r.link.as_deref().unwrap(),
                    r.zone.as_deref().unwrap(),
                );
                assert!(
                    d < c.config().clearance + 1e-6,
                    "{r}: named pair {d} m apart"
                );
            }
            Ok(_) => q = to,
            Err(_) => {}
        }
    }
}
