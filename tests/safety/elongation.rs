//! Geometry changes: an elongated segment is checked, and checks made for the old geometry are
//! refused.

use crate::common::{checker, deg};
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::{ArmModel, MotionLimits, Segment, rest_pose};
use visuomotor::sim::KinematicArm;

#[test]
fn elongation_is_checked_and_old_checks_are_refused() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let lim = MotionLimits::default();
    let low = deg(0.0, 12.0, -170.0); // lamp a few cm above the table zone
    c.check(&model, &rest_pose(), &low, &lim).unwrap();
    let mut arm = KinematicArm::new(model.clone(), c.clone(), lim, rest_pose()).unwrap();
    let stale = c.check(arm.model(), &rest_pose(), &low, &lim).unwrap();
    arm.change_segment(Segment::Tool, 0.1).unwrap();
    // The motion checked for the old geometry is refused by the rig ...
    assert!(matches!(arm.execute(&stale), Err(RigError::StaleCheck(_))));
    // ... and with the lamp 10 cm further out the same command now hits the table.
    let e = move_to(&mut arm, &low).unwrap_err();
    println!("after elongation: {e}");
    match e {
        RigError::Rejected(r) => assert_eq!(r.zone.as_deref(), Some("table")),
        other => panic!("{other}"),
    }
}
