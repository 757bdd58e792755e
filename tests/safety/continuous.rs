//! The continuous motion check: the lever arms bound every point's displacement, and accepted
//! paths keep the clearance between the checked poses.

use super::oracle::Oracle;
use super::support::random_command;
use crate::common::checker;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::robot::{ArmModel, Joints, Primitive, Segment, rest_pose};
use visuomotor::safety::{SafetyChecker, SafetyConfig, TableConfig, lever_arms};

#[test]
fn lever_arms_bound_how_far_any_point_of_a_shape_moves() {
    let mut model = ArmModel::puma562().unwrap();
    model.change_segment(Segment::Tool, 0.1).unwrap();
    model.change_segment(Segment::UpperArm, 0.05).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let lim = model.joint_limits();
    // Points on each primitive's surface, in its parry frame (cylinders along y there).
    let points = |p: &Primitive| -> Vec<nalgebra::Vector3<f64>> {
        let mut v = Vec::new();
        match *p {
            Primitive::Cuboid { half_extents: h } => {
                for i in 0..8 {
                    let s = |b: usize| if i >> b & 1 == 1 { 1.0 } else { -1.0 };
                    v.push(nalgebra::Vector3::new(
                        s(0) * h[0],
                        s(1) * h[1],
                        s(2) * h[2],
                    ));
                }
            }
            Primitive::Cylinder {
                radius,
                half_length,
            } => {
                for i in 0..16 {
                    let a = i as f64 * std::f64::consts::PI / 8.0;
                    for y in [-half_length, half_length] {
                        v.push(nalgebra::Vector3::new(
                            radius * a.cos(),
                            y,
                            radius * a.sin(),
                        ));
                    }
                }
            }
            Primitive::Capsule {
                radius,
                half_length,
            } => {
                for z in [-half_length - radius, half_length + radius] {
                    v.push(nalgebra::Vector3::new(0.0, 0.0, z));
                }
                for i in 0..8 {
                    let a = i as f64 * std::f64::consts::PI / 4.0;
                    v.push(nalgebra::Vector3::new(
                        radius * a.cos(),
                        radius * a.sin(),
                        0.0,
                    ));
                }
            }
            Primitive::Sphere { radius } => {
                for k in 0..3 {
                    let mut e = nalgebra::Vector3::zeros();
                    e[k] = radius;
                    v.push(e);
                    v.push(-e);
                }
            }
        }
        v
    };
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        let q0 = Joints::from_fn(|k, _| rng.random_range(lim[k].0..lim[k].1));
        let dq = Joints::from_fn(|_, _| rng.random_range(-0.02..0.02));
        let (a, b) = (model.link_poses(&q0), model.link_poses(&(q0 + dq)));
        for s in model.shapes() {
            let r = lever_arms(&model, s);
            let bound: f64 = (0..3).map(|j| dq[j].abs() * r[j]).sum();
            for p in points(&s.primitive) {
                let pl = s.parry_local_pose() * nalgebra::Point3::from(p);
                let moved = (b[s.link] * pl - a[s.link] * pl).norm();
                assert!(moved <= bound + 1e-12, "{} moved {moved} > {bound}", s.name);
                if bound > 1e-4 {
                    worst = worst.max(moved / bound);
                }
            }
        }
    }
    println!("largest displacement / bound: {worst:.3}");
    assert!(worst > 0.5, "the bound is not absurdly loose ({worst})");
}

#[test]
fn accepted_paths_keep_the_clearance_between_checked_poses() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    // The same zones inflated by (clearance - resolution): no pose of an accepted path may touch
    // them, sampled every 0.5 mm of displacement.
    let cfg = c.config().clone();
    let m = cfg.clearance - cfg.resolution - 1e-5;
    let inflated = SafetyChecker::new(SafetyConfig {
        table: TableConfig {
            top_z: cfg.table.top_z,
            margin: cfg.table.margin + m,
            x: [cfg.table.x[0] - m, cfg.table.x[1] + m],
            y: [cfg.table.y[0] - m, cfg.table.y[1] + m],
        },
        behind_base_x: cfg.behind_base_x + m,
        floor_z: cfg.floor_z + m,
        ..cfg.clone()
    });
    let oracle = Oracle::new(&model, &inflated);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (mut accepted, mut close) = (0, 0);
    let mut q = rest_pose();
    for _ in 0..600 {
        let to = random_command(&model, &q, &mut rng);
        if let Ok(rep) = c.check_path(&model, &q, &to) {
            accepted += 1;
            if rep.min_distance < 0.05 {
                close += 1;
            }
            if let Some(hit) = oracle.hit_along(&model, &q, &to, 0.0005) {
                panic!("accepted path {q:?} -> {to:?} comes too close: {hit:?}");
            }
            q = to;
        }
    }
    println!("{accepted} accepted paths, {close} of them within 5 cm of a zone");
    assert!(accepted > 100 && close > 20);
}
