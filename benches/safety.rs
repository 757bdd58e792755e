//! Cost of the safety check (README figure): one full 1-rad motion, the watchdog's per-cycle
//! test, and the worst case of a path gliding just outside the clearance.
//! `cargo bench --bench safety`

#[allow(dead_code)] // the bench uses a part of the tests' helpers
#[path = "../tests/common/mod.rs"]
mod common;

use common::{checker, deg};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visuomotor::robot::{ArmModel, Joints, rest_pose};

fn bench(c: &mut Criterion) {
    let model = ArmModel::puma562().unwrap();
    let checker = checker();
    let rest = rest_pose();
    let cases = [
        // 1 rad of waist from the rest pose (lamp sweeps ~0.8 m over the table).
        ("check_1rad_waist", rest, rest + Joints::new(1.0, 0.0, 0.0)),
        // 1 rad (Euclidean) shared by the three joints, lowering towards the table.
        (
            "check_1rad_all_joints",
            rest,
            rest + Joints::new(0.577, -0.577, 0.577),
        ),
        // 1 rad of shoulder, raising the arm.
        (
            "check_1rad_shoulder",
            rest,
            rest + Joints::new(0.0, 1.0, 0.0),
        ),
        // Worst case: 80 deg of waist with the lamp 0.3 mm outside the clearance all the way.
        (
            "check_grazing_table_80deg",
            deg(-40.0, 9.6, -170.0),
            deg(40.0, 9.6, -170.0),
        ),
    ];
    for (name, from, to) in cases {
        let r = checker.check_path(&model, &from, &to).unwrap();
        println!(
            "{name}: {} poses, {} exact distance queries",
            r.poses, r.exact_queries
        );
        c.bench_function(name, |b| {
            b.iter(|| checker.check_path(black_box(&model), black_box(&from), black_box(&to)))
        });
    }
    c.bench_function("watch_one_pose", |b| {
        b.iter(|| checker.watch(black_box(&model), black_box(&rest)).is_ok())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
