//! Safety: zones, the continuous motion check, the watchdog, the workspace and the target
//! sampler (issue 4). Run `cargo test --release --test safety -- --nocapture` for the figures.

use parry3d::math::{Pose, Vector};
use parry3d::shape::{Cuboid, SharedShape};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use visuomotor::rig::{Rig, RigError, move_to};
use visuomotor::robot::{
    ArmModel, Joints, LINK_NAMES, LinkShape, MotionLimits, Primitive, Segment,
};
use visuomotor::safety::*;
use visuomotor::robot::rest_pose;
use visuomotor::sim::{KinematicArm, RapierArm, ServoConfig};

fn deg(a: f64, b: f64, c: f64) -> Joints {
    Joints::new(a.to_radians(), b.to_radians(), c.to_radians())
}

fn checker() -> SafetyChecker {
    SafetyChecker::new(SafetyConfig::default())
}

/// A zone as the oracle keeps it: name, pose, box, and its lower and upper corners.
type OracleZone = (String, Pose, Cuboid, [f64; 3], [f64; 3]);

/// An independent oracle: every non-exempt shape as the model's own parry shape
/// (`Primitive::to_parry`), tested with `intersection_test` against the zone boxes.
struct Oracle {
    zones: Vec<OracleZone>,
    shapes: Vec<(LinkShape, SharedShape)>,
}

impl Oracle {
    fn new(model: &ArmModel, checker: &SafetyChecker) -> Self {
        let zones = checker
            .zones()
            .into_iter()
            .map(|z| {
                let c: [f32; 3] = std::array::from_fn(|k| ((z.min[k] + z.max[k]) / 2.0) as f32);
                let h: [f32; 3] = std::array::from_fn(|k| ((z.max[k] - z.min[k]) / 2.0) as f32);
                (
                    z.name,
                    Pose::from_translation(Vector::from(c)),
                    Cuboid::new(Vector::from(h)),
                    z.min,
                    z.max,
                )
            })
            .collect();
        let shapes = model
            .shapes()
            .iter()
            .filter(|s| !checker.is_exempt(s.link))
            .map(|s| (s.clone(), s.primitive.to_parry()))
            .collect();
        Oracle { zones, shapes }
    }

    /// The first (link, zone) pair that intersects at `q`.
    fn hit(&self, model: &ArmModel, q: &Joints) -> Option<(String, String)> {
        let poses = model.link_poses(q);
        for (s, shape) in &self.shapes {
            let w = poses[s.link] * s.parry_local_pose();
            let c = w.translation.vector;
            let r = s.primitive.bounding_radius();
            for (name, zp, zc, lo, hi) in &self.zones {
                // Cheap reject: the bounding sphere misses the box.
                if (0..3).any(|k| c[k] + r < lo[k] || c[k] - r > hi[k]) {
                    continue;
                }
                let p: Pose = w.cast::<f32>().into();
                if parry3d::query::intersection_test(&p, shape.as_ref(), zp, zc)
                    .unwrap()
                    .intersecting
                {
                    return Some((LINK_NAMES[s.link].to_string(), name.clone()));
                }
            }
        }
        None
    }

    /// Distance (m) between a link's shapes and a zone at `q`.
    fn pair_distance(&self, model: &ArmModel, q: &Joints, link: &str, zone: &str) -> f64 {
        let poses = model.link_poses(q);
        let (_, zp, zc, _, _) = self.zones.iter().find(|z| z.0 == zone).unwrap();
        self.shapes
            .iter()
            .filter(|(s, _)| LINK_NAMES[s.link] == link)
            .map(|(s, shape)| {
                let p: Pose = (poses[s.link] * s.parry_local_pose()).cast::<f32>().into();
                parry3d::query::distance(&p, shape.as_ref(), zp, zc)
                    .unwrap()
                    .distance as f64
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The first intersection along the straight joint-space path, sampled so that no point
    /// moves more than `step` m between samples (1.3 m per rad bounds every lever arm).
    fn hit_along(
        &self,
        model: &ArmModel,
        from: &Joints,
        to: &Joints,
        step: f64,
    ) -> Option<(f64, String, String)> {
        let n = (((to - from).abs().sum() * 1.3) / step).ceil().max(1.0) as usize;
        (0..=n).find_map(|i| {
            let s = i as f64 / n as f64;
            self.hit(model, &(from + (to - from) * s))
                .map(|(l, z)| (s, l, z))
        })
    }
}

/// Random joint commands, many deliberately bad: uniform over the full joint ranges (other IK
/// branches, behind the base, into the floor), the elbow-up family, low poses over the table,
/// small steps near the current pose, and invalid commands.
fn random_command(model: &ArmModel, current: &Joints, rng: &mut ChaCha8Rng) -> Joints {
    let lim = model.joint_limits();
    let fam = SamplerConfig::default().joint_ranges;
    let u = |rng: &mut ChaCha8Rng, r: [f64; 2]| rng.random_range(r[0]..r[1]);
    match rng.random_range(0..100) {
        0..35 => Joints::from_fn(|k, _| u(rng, [lim[k].0, lim[k].1])),
        35..70 => Joints::from_fn(|k, _| u(rng, fam[k])),
        70..82 => Joints::new(
            u(rng, fam[0]),
            u(rng, [-45f64.to_radians(), 20f64.to_radians()]),
            u(rng, fam[2]),
        ),
        82..96 => current + Joints::from_fn(|_, _| u(rng, [-0.3, 0.3])),
        96..98 => Joints::new(u(rng, [-4.0, 4.0]), 0.0, -1.5),
        _ => Joints::new(0.1, f64::NAN, -1.5),
    }
}

#[test]
fn defaults_validate_round_trip_through_toml_and_bad_keys_are_named() {
    let d = SafetyConfig::default();
    d.validate().unwrap();
    SamplerConfig::default().validate().unwrap();
    let text = toml::to_string(&d).unwrap();
    assert_eq!(toml::from_str::<SafetyConfig>(&text).unwrap(), d);
    // Partial files take the defaults for the rest.
    let c: SafetyConfig = toml::from_str("clearance = 0.01\n[table]\ntop_z = 0.2\n").unwrap();
    assert_eq!(c.clearance, 0.01);
    assert_eq!(c.table.top_z, 0.2);
    assert_eq!(c.table.margin, d.table.margin);
    assert_eq!(c.floor_z, d.floor_z);
    // Unknown keys are errors.
    assert!(toml::from_str::<SafetyConfig>("tabel = 1").is_err());
    assert!(toml::from_str::<SafetyConfig>("[table]\nhieght = 1").is_err());
    // Validation names the key.
    for (c, key) in [
        (
            SafetyConfig {
                resolution: 0.01,
                ..d.clone()
            },
            "safety.resolution",
        ),
        (
            SafetyConfig {
                clearance: -1.0,
                ..d.clone()
            },
            "safety.clearance",
        ),
        (
            SafetyConfig {
                table: TableConfig {
                    x: [1.0, 0.5],
                    ..d.table
                },
                ..d.clone()
            },
            "safety.table.x",
        ),
        (
            SafetyConfig {
                exempt_links: vec!["link9".into()],
                ..d.clone()
            },
            "safety.exempt_links",
        ),
        (
            SafetyConfig {
                floor_z: f64::NAN,
                ..d.clone()
            },
            "safety.floor_z",
        ),
        (
            SafetyConfig {
                extra_zones: vec![BoxZone {
                    name: "table".into(),
                    min: [0.0; 3],
                    max: [1.0; 3],
                }],
                ..d.clone()
            },
            "safety.extra_zones[0]",
        ),
        (
            SafetyConfig {
                workspace: WorkspaceConfig {
                    radius: 0.0,
                    ..d.workspace
                },
                ..d.clone()
            },
            "safety.workspace.radius",
        ),
    ] {
        let e = c.validate().unwrap_err().under("safety").to_string();
        assert!(e.contains(key), "{e} should name {key}");
        assert!(SafetyChecker::try_new(c).is_err());
    }
    let bad = SamplerConfig {
        joint_ranges: [[1.0, 0.0]; 3],
        ..Default::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("sampler")
            .to_string()
            .contains("sampler.joint_ranges[0]")
    );
}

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

#[test]
fn watchdog_stops_a_soft_servo_that_sags_into_the_table() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    // A waist sweep over the table with the lamp 5.3 mm above the table zone: clear by the
    // check's clearance, as the stiff servo executes it.
    let from = deg(-40.0, 9.6, -170.0);
    let to = deg(40.0, 9.6, -170.0);
    let rep = c.check_path(&model, &from, &to).unwrap();
    assert!(rep.min_distance < 0.006, "{rep:?}");
    let new_arm = || {
        let mut a = RapierArm::new(
            model.clone(),
            c.clone(),
            MotionLimits::default(),
            ServoConfig::default(),
            from,
        )
        .unwrap();
        a.record_trace(true);
        a
    };
    let mut stiff = new_arm();
    move_to(&mut stiff, &to).expect("the stiff servo tracks within the clearance");
    assert!(
        stiff
            .take_trace()
            .iter()
            .all(|q| c.watch(&model, q).is_ok())
    );

    // The same command with a shoulder servo made 20 times softer: the arm sags.
    let mut soft = new_arm();
    let k = soft.servo().stiffness;
    soft.set_stiffness([k[0], k[1] / 20.0, k[2]], 1.0);
    let t0 = soft.elapsed();
    let err = move_to(&mut soft, &to).unwrap_err();
    println!("soft servo: {err}");
    let v = match err {
        RigError::Watchdog(v) => v,
        other => panic!("expected the watchdog, got {other}"),
    };
    assert_eq!(v.kind, ViolationKind::Zone);
    assert_eq!(v.zone.as_deref(), Some("table"));
    assert!(v.link.is_some() && v.reason.contains("zone `table`"));
    // The reported pose really is in the zone, and the command never was.
    assert!(c.watch(&model, &v.joints).is_err());
    assert!(c.proximity(&model, &v.joints).unwrap().distance == 0.0);
    // It stopped early in the sweep and held there, instead of carrying on to the target.
    let trace = soft.take_trace();
    let at = trace
        .iter()
        .position(|q| (q - v.joints).amax() < 1e-9)
        .unwrap_or(0);
    let stop = *trace.last().unwrap();
    assert!(
        (stop - to).amax() > 60f64.to_radians(),
        "stopped at {stop:?}"
    );
    let drift = trace[at..]
        .iter()
        .map(|q| (q - v.joints).amax())
        .fold(0.0, f64::max);
    println!(
        "stopped after {:.2} s at q1 = {:.1} deg (target 40); drift while holding {:.2} deg",
        soft.elapsed() - t0,
        v.joints[0].to_degrees(),
        drift.to_degrees()
    );
    assert!(drift < 1f64.to_radians());
    assert!(soft.elapsed() - t0 < 0.5 * (stiff.elapsed()));
}

#[test]
fn watchdog_flags_joint_overshoot_and_bad_readings() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let (lo, _) = model.joint_limits()[1];
    let mut q = rest_pose();
    q[1] = lo - 0.01; // within the tolerance
    assert!(
        c.watch(&model, &q).is_ok() || c.watch(&model, &q).unwrap_err().kind == ViolationKind::Zone
    );
    q = rest_pose();
    q[2] = model.joint_limits()[2].1 + 0.05;
    let v = c.watch(&model, &q).unwrap_err();
    assert_eq!(v.kind, ViolationKind::JointLimit);
    assert!(v.reason.contains("joint 3"));
    let v = c
        .watch(&model, &Joints::new(f64::NAN, 0.0, 0.0))
        .unwrap_err();
    assert_eq!(v.kind, ViolationKind::InvalidReading);
}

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

#[test]
fn workspace_volume_is_about_one_cubic_metre() {
    let ws = *checker().workspace();
    let v = ws.volume_monte_carlo(400_000, 1);
    println!("workspace volume {v:.3} m^3");
    assert!((0.85..1.15).contains(&v), "{v}");
    let c = ws.0.centre;
    assert!(ws.contains(&nalgebra::Point3::new(0.7, 0.0, 0.5)));
    assert!(
        !ws.contains(&nalgebra::Point3::new(0.1, 0.0, 0.5)),
        "behind the front cut"
    );
    assert!(
        !ws.contains(&nalgebra::Point3::new(0.7, 0.0, 0.1)),
        "below the bottom cut"
    );
    assert!(
        !ws.contains(&nalgebra::Point3::new(c[0] + 0.96, c[1], c[2])),
        "outside the sphere"
    );
}

#[test]
fn sampler_is_seeded_and_keeps_safe_targets_in_the_workspace() {
    let model = ArmModel::puma562().unwrap();
    let c = checker();
    let cfg = SamplerConfig::default();
    let mut a = TargetSampler::new(cfg, 42);
    let mut b = TargetSampler::new(cfg, 42);
    let mut lamp_min = [f64::INFINITY; 3];
    let mut lamp_max = [f64::NEG_INFINITY; 3];
    for _ in 0..2000 {
        let q = a.sample(&model, &c).unwrap();
        assert_eq!(q, b.sample(&model, &c).unwrap());
        for k in 0..3 {
            assert!(q[k] >= cfg.joint_ranges[k][0] && q[k] < cfg.joint_ranges[k][1]);
        }
        let p = model.lamp_position(&q);
        assert!(c.workspace().contains(&p));
        c.check_pose(&model, &q).unwrap();
        for k in 0..3 {
            lamp_min[k] = lamp_min[k].min(p[k]);
            lamp_max[k] = lamp_max[k].max(p[k]);
        }
    }
    println!(
        "sampler acceptance {:.1}% ({} draws for {} targets); lamp spans {lamp_min:.2?} .. {lamp_max:.2?}",
        100.0 * a.acceptance_rate(),
        a.draws(),
        a.accepted()
    );
    assert!(a.acceptance_rate() > 0.1);
    // The state survives serialisation (bit-identical resume).
    let saved = serde_json::to_string(&a).unwrap();
    let mut resumed: TargetSampler = serde_json::from_str(&saved).unwrap();
    assert_eq!(
        resumed.sample(&model, &c).unwrap(),
        a.sample(&model, &c).unwrap()
    );
    // Another seed, other targets.
    let mut d = TargetSampler::new(cfg, 43);
    assert_ne!(
        d.sample(&model, &c).unwrap(),
        TargetSampler::new(cfg, 42).sample(&model, &c).unwrap()
    );
    // An impossible configuration fails with an error instead of looping.
    let mut none = TargetSampler::new(
        SamplerConfig {
            joint_ranges: [[2.9, 3.0], [0.0, 0.5], [-2.0, -1.5]], // waist beyond its limits
            max_draws: 200,
        },
        1,
    );
    let e = none.sample(&model, &c).unwrap_err();
    assert!(e.to_string().contains("200 draws"), "{e}");
}
