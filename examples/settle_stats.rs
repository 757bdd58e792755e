//! Settle statistics of the rapier arm: 400 seeded moves between random poses in front of the
//! robot (the first 200 as built, the other 200 after the tool segment is lengthened by 100 mm
//! as in Fig. 7), with the default `[servo]` and `[motion]` settings. Prints, per half, the mean
//! number of 20 ms control cycles a move spends settling after its last setpoint (the settle
//! rule of `RapierArm::settle`), the mean cycles per move in all, the final joint error and the
//! sum of the final joint angles (a fingerprint: equal sums, to the last digit, mean equal runs).
//! Used to compare two builds of the rapier arm (docs/performance.md).
//!
//! `cargo run --release --example settle_stats`
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::rig::{Rig, RigError};
use visuomotor::robot::{ArmModel, Joints, MotionLimits, Segment, rest_pose};
use visuomotor::safety::{SafetyChecker, SafetyConfig};
use visuomotor::sim::{RapierArm, ServoConfig};

fn main() {
    let mut arm = RapierArm::new(
        ArmModel::puma562().unwrap(),
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        ServoConfig::default(),
        rest_pose(),
    )
    .expect("rapier arm");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for half in ["as built", "tool +100 mm"] {
        if half != "as built" {
            arm.change_segment(Segment::Tool, 0.1).expect("elongation");
        }
        let (mut moves, mut settle, mut total, mut worst, mut rejected) = (0, 0, 0, 0.0f64, 0);
        let mut sum = 0.0f64;
        while moves < 200 {
            let target = Joints::new(
                rng.random_range(-60f64..60.0).to_radians(),
                rng.random_range(0f64..80.0).to_radians(),
                rng.random_range(-200f64..-100.0).to_radians(),
            );
            let from = arm.encoders().unwrap();
            let motion = match arm
                .safety()
                .check(arm.model(), &from, &target, &arm.motion_limits())
            {
                Ok(m) => m,
                Err(_) => {
                    rejected += 1;
                    continue;
                }
            };
            let n = motion.trajectory().cycles();
            match arm.execute(&motion) {
                Ok(r) => {
                    moves += 1;
                    settle += r.cycles - n;
                    total += r.cycles;
                    worst = worst.max((r.joints - target).amax());
                    sum += r.joints.sum();
                }
                Err(RigError::Rejected(_)) => rejected += 1,
                Err(e) => panic!("move to {target:?}: {e}"),
            }
        }
        println!(
            "{half}: {moves} moves ({rejected} rejected targets skipped), settle cycles per move \
             {:.3}, cycles per move {:.3}, worst final error {:.6e} rad, sum of final joints {:.17e} rad",
            settle as f64 / moves as f64,
            total as f64 / moves as f64,
            worst,
            sum
        );
    }
}
