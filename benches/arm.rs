//! One point-to-point move of 1 rad on joints 1-3 with settling, on the rapier arm and on the
//! kinematic arm (issue 2's figure: target under 5 ms per move on the rapier arm).

#[allow(dead_code)] // the bench uses a part of the tests' helpers
#[path = "../tests/common/mod.rs"]
mod common;

use common::{kinematic_arm, rapier_arm};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visuomotor::rig::move_to;
use visuomotor::robot::{ArmModel, Joints, rest_pose};

fn moves(c: &mut Criterion) {
    let model = ArmModel::puma562().unwrap();
    let a = rest_pose();
    // 1 rad on each of joints 1-3, elbow-up posture kept (q2 40 -> 97 deg, q3 -170 -> -113 deg:
    // the arm raised, the lamp at 1.7 m). The earlier target (q2 -> -17 deg) put the lamp into
    // the table's safety margin, so every move was refused.
    let b = a + Joints::new(1.0, 1.0, 1.0);
    let mut g = c.benchmark_group("move_1rad");
    g.sample_size(30);
    let mut arm = rapier_arm(model.clone());
    let mut flip = false;
    g.bench_function("rapier", |bench| {
        bench.iter(|| {
            let t = if flip { a } else { b };
            flip = !flip;
            black_box(move_to(&mut arm, &t).unwrap());
        })
    });
    let mut kin = kinematic_arm(model);
    g.bench_function("kinematic", |bench| {
        bench.iter(|| {
            let t = if flip { a } else { b };
            flip = !flip;
            black_box(move_to(&mut kin, &t).unwrap());
        })
    });
    g.finish();
}

criterion_group!(benches, moves);
criterion_main!(benches);
