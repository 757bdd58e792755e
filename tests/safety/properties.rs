//! Property tests: random commands, many deliberately bad, on the kinematic and the rapier arm
//! execute no motion that enters a zone.

use super::oracle::Oracle;
use super::support::random_command;
use crate::common::checker;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::{ArmModel, MotionLimits, rest_pose};
use visuomotor::safety::RejectionKind;
use visuomotor::sim::{KinematicArm, RapierArm, ServoConfig};

#[test]
fn property_10000_random_commands_on_the_kinematic_arm_execute_no_unsafe_motion() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let oracle = Oracle::new(&model, &c);
    let mut arm = KinematicArm::new(
        model.clone(),
        c.clone(),
        MotionLimits::default(),
        rest_pose(),
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let n = 10_000;
    let (mut executed, mut unsafe_executed) = (0usize, 0usize);
    let mut kinds = std::collections::BTreeMap::<String, usize>::new();
    let (mut zone_rejections_tested, mut truly_hitting) = (0, 0);
    for _ in 0..n {
        let from = arm.encoders().unwrap();
        let to = random_command(&model, &from, &mut rng);
        match move_to(&mut arm, &to) {
            Ok(report) => {
                executed += 1;
                assert!((report.joints - to).amax() < 1e-12);
                // Sample the executed motion every 3 mm of displacement.
                if oracle.hit_along(&model, &from, &to, 0.003).is_some() {
                    unsafe_executed += 1;
                }
            }
            Err(RigError::Rejected(r)) => {
                assert_eq!(
                    arm.encoders().unwrap(),
                    from,
                    "a rejected command moved the arm"
                );
                let key = match (&r.kind, &r.zone) {
                    (RejectionKind::Zone, Some(z)) => format!("zone {z}"),
                    (k, _) => format!("{k:?}"),
                };
                *kinds.entry(key).or_default() += 1;
                // The oracle confirms most zone rejections are real collisions, not just
                // clearance violations (a sanity check of the oracle itself).
                if r.kind == RejectionKind::Zone && zone_rejections_tested < 500 {
                    zone_rejections_tested += 1;
                    if oracle.hit_along(&model, &from, &to, 0.003).is_some() {
                        truly_hitting += 1;
                    }
                }
            }
            Err(e) => panic!("unexpected {e}"),
        }
    }
    let rejected = n - executed;
    println!(
        "kinematic arm: {n} commands, {executed} executed, {rejected} rejected ({:.1}%): {kinds:?}",
        100.0 * rejected as f64 / n as f64
    );
    println!(
        "oracle: {truly_hitting} of {zone_rejections_tested} zone-rejected paths would intersect a zone"
    );
    assert_eq!(unsafe_executed, 0, "executed motions intersecting a zone");
    assert!(rejected > n / 5, "many commands are deliberately bad");
    assert!(truly_hitting > zone_rejections_tested / 2);
}

#[test]
fn property_random_commands_on_the_rapier_arm_execute_no_unsafe_motion() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let oracle = Oracle::new(&model, &c);
    let mut arm = RapierArm::new(
        model.clone(),
        c.clone(),
        MotionLimits::default(),
        ServoConfig::default(),
        rest_pose(),
    )
    .unwrap();
    arm.record_trace(true);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = 300;
    let (mut executed, mut rejected, mut samples) = (0, 0, 0usize);
    for _ in 0..n {
        let from = arm.encoders().unwrap();
        let to = random_command(&model, &from, &mut rng);
        arm.take_trace();
        match move_to(&mut arm, &to) {
            Ok(_) => {
                executed += 1;
                // Every physics step of the executed motion (2.5 ms apart).
                let trace = arm.take_trace();
                samples += trace.len();
                for q in &trace {
                    if let Some(hit) = oracle.hit(&model, q) {
                        panic!("executed motion {from:?} -> {to:?} hit {hit:?} at {q:?}");
                    }
                }
            }
            Err(RigError::Rejected(_)) => {
                rejected += 1;
                assert!(
                    arm.take_trace().is_empty(),
                    "a rejected command moved the arm"
                );
            }
            Err(e) => panic!("unexpected {e}"),
        }
    }
    println!(
        "rapier arm: {n} commands, {executed} executed ({samples} physics steps sampled), {rejected} rejected ({:.1}%)",
        100.0 * rejected as f64 / n as f64
    );
    assert!(executed > 50 && rejected > 50);
}
