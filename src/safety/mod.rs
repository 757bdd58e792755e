//! Safety: every commanded motion is checked before any motion, and a watchdog runs every
//! control cycle during a move (paper sections III-A and IV-A-4).
//!
//! # Zones
//! The prohibited zones are axis-aligned boxes in the base frame (z up, the robot faces +x),
//! queried as parry3d [`Cuboid`]s. Built from [`SafetyConfig`]:
//! - `table`: the table and the space above its top up to a safety margin;
//! - `behind_base`: everything behind the robot base (`x < behind_base_x`);
//! - `floor`: everything below `floor_z`;
//! - any `extra_zones` (e.g. camera stands).
//!
//! Every collision shape of every link (gripper, lamp and elongation pieces included) is checked,
//! except the links in `exempt_links` (default: the pedestal `base_link` and the turret `link1`,
//! which stand where they are by construction; the floor zone would otherwise catch the
//! pedestal, whatever the command).
//!
//! # The motion check is continuous
//! [`SafetyChecker::check`] checks the straight joint-space path `q(s) = from + s (to - from)`,
//! `s` in [0, 1], that the setpoint generator ([`Trajectory`]) follows, by conservative
//! advancement: for a step `ds` no point of a shape moves farther than
//! `k = ds * sum_j |dq_j| r_j`, where `r_j` bounds the distance of any point of the shape from
//! joint j's axis over all configurations of the joints in between ([`lever_arms`]). At each
//! checked pose the exact parry3d distance `d` of every shape that can reach a zone during the
//! rest of the motion is measured, and the next pose is taken where that shape may have moved at
//! most `max(d - clearance, resolution)`. So:
//! - every point of every checked link stays at least `clearance - resolution` (defaults
//!   5 mm - 0.5 mm) away from every zone along the whole path, not only at the sampled poses;
//! - far from the zones the steps are long: a 1-rad move from the rest pose costs 4-7 poses and
//!   2-4 microseconds (`benches/safety.rs`); near a zone they shrink, down to `resolution` of
//!   displacement per step. The worst case is a path gliding just outside the clearance: 80 deg
//!   of waist with the lamp 0.3 mm outside it costs about 3400 poses (10 ms).
//!
//! A rejection reports the link, its shape, the zone and the path fraction: where the path
//! enters the zone if it does, else where it first comes closer than the clearance. A motion
//! that starts closer than the clearance to a zone (a servo that settled a little off its
//! target) is accepted if no link comes closer than it started (less `resolution`); one that
//! starts inside a zone (after a watchdog stop) is rejected.
//!
//! The clearance keeps normal servo tracking errors from tripping the watchdog, which tests the
//! zones themselves (no clearance).
//!
//! Joint limits: the target must lie inside them. The path is a straight line and the limits a
//! box, so a path between two poses inside the limits stays inside; a start slightly outside
//! (after an overshoot past a limit) is allowed, so that the arm can move back in.
//!
//! # Workspace and target sampling
//! [`Workspace`] is the sphere segment of section III-C where set-target mode puts the lamp;
//! [`TargetSampler`] draws joint angles uniformly in one posture family and keeps those whose lamp
//! lies in the workspace and whose pose is safe.

use crate::robot::trajectory::Trajectory;
use crate::robot::{
    ArmModel, Joints, LAMP_LINK, LINK_NAMES, LinkShape, MotionLimits, NUM_LINKS, Primitive,
};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d::math::{Pose, Vector};
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Half-size (m) of the "unbounded" zones (behind the base, floor): far beyond the arm's reach.
const FAR: f64 = 5.0;

// ---------------------------------------------------------------------------------------------
// Configuration

/// The table in front of the robot. The zone `table` is the box `x` x `y` x
/// `[floor, top_z + margin]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableConfig {
    /// Height of the table top (m). Default 0.10.
    pub top_z: f64,
    /// Safety margin above the top (m): the zone reaches up to `top_z + margin`. Default 0.03.
    pub margin: f64,
    /// Extent along x (m), `[min, max]`. Default `[0.25, 1.6]`.
    pub x: [f64; 2],
    /// Extent along y (m), `[min, max]`. Default `[-1.0, 1.0]`.
    pub y: [f64; 2],
}

impl Default for TableConfig {
    fn default() -> Self {
        TableConfig {
            top_z: 0.10,
            margin: 0.03,
            x: [0.25, 1.6],
            y: [-1.0, 1.0],
        }
    }
}

/// A named box zone in the base frame (m): `min` and `max` corners.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxZone {
    pub name: String,
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// The workspace of section III-C: a sphere segment around the shoulder, in front of the robot
/// and above the table zone. The lamp of every set-target pose lies inside it.
///
/// With the defaults its volume is about 1.0 m^3 (Monte-Carlo, `tests/safety.rs`), as in the
/// paper ("approximately 1 m^3", radius about 10 cm less than the possible maximum).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorkspaceConfig {
    /// Centre of the sphere (m). Default: the shoulder, `[0, 0, 0.6718]`.
    pub centre: [f64; 3],
    /// Radius (m). Default 0.95: about 10 cm less than the lamp's reach from the shoulder
    /// (1.06 m), away from the elbow singularity.
    pub radius: f64,
    /// Front cut: only `x >= min_x` (m). Default 0.25 (the table's near edge).
    pub min_x: f64,
    /// Bottom cut: only `z >= min_z` (m). Default 0.18: 5 cm above the table zone's top.
    pub min_z: f64,
}

impl Default for WorkspaceConfig {
    fn default() -> Self {
        WorkspaceConfig {
            centre: [0.0, 0.0, 0.6718],
            radius: 0.95,
            min_x: 0.25,
            min_z: 0.18,
        }
    }
}

/// Safety configuration (embedded in scenario files; lengths in metres, angles in radians).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// The table zone. Default: top at 0.10 m, margin 0.03 m, x in [0.25, 1.6], y in [-1, 1].
    pub table: TableConfig,
    /// Zone `behind_base`: everything with `x < behind_base_x` (m). Default -0.25: beyond what
    /// the shoulder hub (0.175 m from the waist axis) and an upright forearm (0.20 m) sweep, so
    /// that turning the waist alone never enters it (at -0.15 the shoulder hub would for
    /// q1 < -30 deg); the arm does when it reaches behind the base.
    pub behind_base_x: f64,
    /// Zone `floor`: everything with `z < floor_z` (m). Default 0.02.
    pub floor_z: f64,
    /// More box zones. Default none.
    pub extra_zones: Vec<BoxZone>,
    /// Links not checked against the zones. Default `["base_link", "link1"]` (pedestal and
    /// turret: fixed, or turning about the vertical axis, where they stand by construction).
    pub exempt_links: Vec<String>,
    /// Distance (m) every commanded motion keeps from every zone, so that servo tracking errors
    /// do not trip the watchdog. Default 0.005.
    pub clearance: f64,
    /// Smallest displacement (m) between checked poses near a zone: the path may come
    /// `resolution` closer than `clearance` between checked poses. Must be below `clearance`.
    /// Default 0.0005.
    pub resolution: f64,
    /// The watchdog stops the arm when a joint is more than this (rad) beyond its limits.
    /// Default 0.02 (about 1.1 deg).
    pub watchdog_joint_tolerance: f64,
    /// The workspace sphere segment used for target sampling.
    pub workspace: WorkspaceConfig,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        SafetyConfig {
            table: TableConfig::default(),
            behind_base_x: -0.25,
            floor_z: 0.02,
            extra_zones: Vec::new(),
            exempt_links: vec!["base_link".into(), "link1".into()],
            clearance: 0.005,
            resolution: 0.0005,
            watchdog_joint_tolerance: 0.02,
            workspace: WorkspaceConfig::default(),
        }
    }
}

fn finite(key: &str, v: f64) -> Result<(), String> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(format!("safety.{key} must be finite, got {v}"))
    }
}

fn range(key: &str, r: [f64; 2]) -> Result<(), String> {
    if r[0].is_finite() && r[1].is_finite() && r[0] < r[1] {
        Ok(())
    } else {
        Err(format!(
            "safety.{key} must be [min, max] with min < max, got {r:?}"
        ))
    }
}

impl SafetyConfig {
    /// Check the configuration; the error names the bad key.
    pub fn validate(&self) -> Result<(), String> {
        let t = &self.table;
        finite("table.top_z", t.top_z)?;
        if !(t.margin.is_finite() && t.margin >= 0.0) {
            return Err(format!(
                "safety.table.margin must be >= 0, got {}",
                t.margin
            ));
        }
        range("table.x", t.x)?;
        range("table.y", t.y)?;
        finite("behind_base_x", self.behind_base_x)?;
        finite("floor_z", self.floor_z)?;
        if self.behind_base_x.abs() >= FAR || self.floor_z.abs() >= FAR {
            return Err(format!(
                "safety.behind_base_x and safety.floor_z must lie within +-{FAR} m"
            ));
        }
        for (i, z) in self.extra_zones.iter().enumerate() {
            if z.name.trim().is_empty() {
                return Err(format!("safety.extra_zones[{i}].name is empty"));
            }
            if ["table", "behind_base", "floor"].contains(&z.name.as_str())
                || self.extra_zones[..i].iter().any(|o| o.name == z.name)
            {
                return Err(format!(
                    "safety.extra_zones[{i}].name `{}` is used twice",
                    z.name
                ));
            }
            for k in 0..3 {
                if !(z.min[k].is_finite() && z.max[k].is_finite() && z.min[k] < z.max[k]) {
                    return Err(format!(
                        "safety.extra_zones[{i}] (`{}`) needs finite min < max, got min {:?} max {:?}",
                        z.name, z.min, z.max
                    ));
                }
            }
        }
        for l in &self.exempt_links {
            if !LINK_NAMES.contains(&l.as_str()) {
                return Err(format!(
                    "safety.exempt_links: unknown link `{l}` (links are {LINK_NAMES:?})"
                ));
            }
        }
        if l_exempt(&self.exempt_links, LAMP_LINK) {
            return Err("safety.exempt_links must not contain the lamp".into());
        }
        if !(self.clearance.is_finite() && self.clearance > 0.0 && self.clearance < 0.5) {
            return Err(format!(
                "safety.clearance must be in (0, 0.5) m, got {}",
                self.clearance
            ));
        }
        if !(self.resolution.is_finite()
            && self.resolution > 0.0
            && self.resolution < self.clearance)
        {
            return Err(format!(
                "safety.resolution must be positive and below safety.clearance ({}), got {}",
                self.clearance, self.resolution
            ));
        }
        if !(self.watchdog_joint_tolerance.is_finite() && self.watchdog_joint_tolerance >= 0.0) {
            return Err(format!(
                "safety.watchdog_joint_tolerance must be >= 0, got {}",
                self.watchdog_joint_tolerance
            ));
        }
        let w = &self.workspace;
        for k in 0..3 {
            finite("workspace.centre", w.centre[k])?;
        }
        if !(w.radius.is_finite() && w.radius > 0.0) {
            return Err(format!(
                "safety.workspace.radius must be positive, got {}",
                w.radius
            ));
        }
        finite("workspace.min_x", w.min_x)?;
        finite("workspace.min_z", w.min_z)?;
        if w.min_x >= w.centre[0] + w.radius || w.min_z >= w.centre[2] + w.radius {
            return Err("safety.workspace: min_x / min_z cut away the whole sphere".into());
        }
        Ok(())
    }

    /// The zones this configuration describes, in checking order.
    pub fn zones(&self) -> Vec<BoxZone> {
        let t = &self.table;
        let mut z = vec![
            BoxZone {
                name: "table".into(),
                min: [t.x[0], t.y[0], -FAR],
                max: [t.x[1], t.y[1], t.top_z + t.margin],
            },
            BoxZone {
                name: "behind_base".into(),
                min: [-FAR, -FAR, -FAR],
                max: [self.behind_base_x, FAR, FAR],
            },
            BoxZone {
                name: "floor".into(),
                min: [-FAR, -FAR, -FAR],
                max: [FAR, FAR, self.floor_z],
            },
        ];
        z.extend(self.extra_zones.iter().cloned());
        z
    }
}

fn l_exempt(names: &[String], link: usize) -> bool {
    names.iter().any(|n| n == LINK_NAMES[link])
}

// ---------------------------------------------------------------------------------------------
// Verdicts

/// A motion that passed the safety check. Only [`SafetyChecker::check`] makes one.
#[derive(Debug, Clone)]
pub struct CheckedMotion {
    trajectory: Trajectory,
    geometry_revision: usize,
}

impl CheckedMotion {
    /// The setpoint trajectory that was checked.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// Number of geometry changes of the model it was checked against.
    pub fn geometry_revision(&self) -> usize {
        self.geometry_revision
    }
}

/// What kind of problem made the check refuse a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectionKind {
    /// A joint angle is not a number.
    InvalidCommand,
    /// The target lies outside the joint limits.
    JointLimit,
    /// A link would enter a zone, or come closer to it than the clearance.
    Zone,
}

/// Why a motion was refused. Nothing moved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct Rejection {
    pub kind: RejectionKind,
    /// Human-readable reason, e.g. "link `gripper` enters zone `table` at 63% of the motion".
    pub reason: String,
    /// The link (a [`LINK_NAMES`] entry) concerned, for zone rejections.
    pub link: Option<String>,
    /// The link's collision shape concerned (its URDF name), for zone rejections.
    pub shape: Option<String>,
    /// The zone concerned, for zone rejections.
    pub zone: Option<String>,
    /// Fraction of the path (0 = start, 1 = end) at which the problem occurs.
    pub at_fraction: f64,
}

impl Rejection {
    /// A rejection for a bad joint command (limits, not a number) without a link or zone.
    pub fn joint_limit(reason: String, at_fraction: f64) -> Self {
        Rejection {
            kind: RejectionKind::JointLimit,
            reason,
            link: None,
            shape: None,
            zone: None,
            at_fraction,
        }
    }
}

/// What kind of fault the watchdog saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// A link is inside a zone.
    Zone,
    /// A joint is beyond its limits by more than the watchdog tolerance.
    JointLimit,
    /// The encoders read something that is not a number.
    InvalidReading,
}

/// A safety violation seen by the watchdog while the arm moved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct Violation {
    pub kind: ViolationKind,
    pub reason: String,
    /// The link concerned, for zone violations.
    pub link: Option<String>,
    /// The link's collision shape concerned, for zone violations.
    pub shape: Option<String>,
    /// The zone concerned, for zone violations.
    pub zone: Option<String>,
    /// The joint angles (rad) at which the watchdog tripped.
    pub joints: Joints,
}

/// What [`SafetyChecker::check_path`] did for an accepted path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathReport {
    /// Poses checked along the path.
    pub poses: usize,
    /// Exact parry3d distance queries made.
    pub exact_queries: usize,
    /// Smallest distance (m) of a checked link to a zone among the exact queries (infinite if
    /// no shape came near enough to need one).
    pub min_distance: f64,
}

/// The closest link-zone pair at a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Proximity {
    /// Distance (m); 0 when touching or inside.
    pub distance: f64,
    pub link: String,
    pub shape: String,
    pub zone: String,
}

// ---------------------------------------------------------------------------------------------
// Geometry

/// A zone prepared for queries.
#[derive(Debug, Clone)]
struct ZoneShape {
    name: String,
    min: Vector3<f64>,
    max: Vector3<f64>,
    pose: Pose,
    cuboid: Cuboid,
}

impl ZoneShape {
    fn new(b: &BoxZone) -> Self {
        let min = Vector3::from(b.min);
        let max = Vector3::from(b.max);
        let c = (min + max) / 2.0;
        let h = (max - min) / 2.0;
        ZoneShape {
            name: b.name.clone(),
            min,
            max,
            pose: Pose::from_translation(Vector::new(c.x as f32, c.y as f32, c.z as f32)),
            cuboid: Cuboid::new(Vector::new(h.x as f32, h.y as f32, h.z as f32)),
        }
    }

    /// Distance from a point to the box (0 inside).
    #[inline]
    fn point_distance(&self, p: &Vector3<f64>) -> f64 {
        let mut d2 = 0.0;
        for k in 0..3 {
            let e = (self.min[k] - p[k]).max(p[k] - self.max[k]).max(0.0);
            d2 += e * e;
        }
        d2.sqrt()
    }
}

/// A link's collision primitive as a parry3d shape, built without allocation.
#[derive(Debug, Clone, Copy)]
enum ParryPrimitive {
    Cuboid(Cuboid),
    Cylinder(Cylinder),
    Capsule(Capsule),
    Ball(Ball),
}

impl ParryPrimitive {
    /// Same shapes as [`Primitive::to_parry`] (to be placed at [`LinkShape::parry_local_pose`]).
    fn new(p: &Primitive) -> Self {
        match *p {
            Primitive::Cuboid { half_extents: h } => ParryPrimitive::Cuboid(Cuboid::new(
                Vector::new(h[0] as f32, h[1] as f32, h[2] as f32),
            )),
            Primitive::Cylinder {
                radius,
                half_length,
            } => ParryPrimitive::Cylinder(Cylinder::new(half_length as f32, radius as f32)),
            Primitive::Capsule {
                radius,
                half_length,
            } => ParryPrimitive::Capsule(Capsule::new_z(half_length as f32, radius as f32)),
            Primitive::Sphere { radius } => ParryPrimitive::Ball(Ball::new(radius as f32)),
        }
    }

    fn shape(&self) -> &dyn Shape {
        match self {
            ParryPrimitive::Cuboid(s) => s,
            ParryPrimitive::Cylinder(s) => s,
            ParryPrimitive::Capsule(s) => s,
            ParryPrimitive::Ball(s) => s,
        }
    }
}

/// One checked shape of the current model.
#[derive(Debug, Clone, Copy)]
struct Prepared {
    /// Index into `model.shapes()`.
    index: usize,
    link: usize,
    local: Isometry3<f64>,
    radius: f64,
    lever: [f64; 3],
    parry: ParryPrimitive,
}

/// Upper bounds `r_j` (m), j = joints 1-3, of the distance of any point of `shape` from joint
/// j's axis, over all angles of the joints between joint j and the shape (the wrist at the
/// model's rigid angles). Rotating joint j by `dq` moves no point of the shape farther than
/// `|dq| r_j`; zero for joints that do not move the shape.
///
/// Recursively, for the shape's centre in each joint's frame: the axial coordinate lies in an
/// interval `[h0, h1]` and the distance from the axis is at most `rho`. One joint up, the centre
/// is `t + h b + R(q) v` with `|v| <= rho` perpendicular to the joint's axis `b`; the distance
/// from the parent axis is convex in `h` and so at most
/// `max(|perp(t + h0 b)|, |perp(t + h1 b)|) + rho`. The shape adds its bounding radius.
pub fn lever_arms(model: &ArmModel, shape: &LinkShape) -> [f64; 3] {
    let origins = model.joint_origins();
    let axes = model.joint_axes();
    let wrist = model.wrist();
    let radius = shape.primitive.bounding_radius();
    let centre = shape.parry_local_pose().translation.vector;
    let l = shape.link;
    let mut lever = [0.0; 3];
    if l == 0 {
        return lever;
    }
    // The centre in the frame of the link moved by the last commanded joint that moves it.
    let (mut k, p) = if l > 3 {
        let mut t = Isometry3::identity();
        for i in 3..l {
            t *= origins[i];
            if i < 6 {
                t *= UnitQuaternion::from_axis_angle(&axes[i], wrist[i - 3]);
            }
        }
        (2usize, t.transform_vector(&centre) + t.translation.vector)
    } else {
        (l - 1, centre)
    };
    let perp = |v: Vector3<f64>, a: &Vector3<f64>| (v - a * v.dot(a)).norm();
    let a = axes[k].into_inner();
    let mut h = [p.dot(&a); 2];
    let mut rho = perp(p, &a);
    lever[k] = rho + radius;
    while k > 0 {
        let o = origins[k];
        let b = o.rotation * axes[k].into_inner();
        let t = o.translation.vector;
        let ap = axes[k - 1].into_inner();
        let e0 = t + b * h[0];
        let e1 = t + b * h[1];
        let sin = (1.0 - b.dot(&ap).powi(2)).max(0.0).sqrt();
        let (c0, c1) = (e0.dot(&ap), e1.dot(&ap));
        h = [c0.min(c1) - rho * sin, c0.max(c1) + rho * sin];
        rho += perp(e0, &ap).max(perp(e1, &ap));
        k -= 1;
        lever[k] = rho + radius;
    }
    lever
}

fn to_pose(iso: &Isometry3<f64>) -> Pose {
    iso.cast::<f32>().into()
}

fn deg(q: &Joints) -> String {
    format!(
        "({:.1}, {:.1}, {:.1}) deg",
        q[0].to_degrees(),
        q[1].to_degrees(),
        q[2].to_degrees()
    )
}

// ---------------------------------------------------------------------------------------------
// The checker

/// Checks motions and watches moves. Cheap to clone; `check` and `watch` have no side effects.
#[derive(Debug, Clone)]
pub struct SafetyChecker {
    config: SafetyConfig,
    zones: Vec<ZoneShape>,
    exempt: [bool; NUM_LINKS],
    workspace: Workspace,
}

impl SafetyChecker {
    /// A checker for `config`. Panics if the configuration is invalid: validate scenario input
    /// with [`SafetyConfig::validate`] or use [`SafetyChecker::try_new`].
    pub fn new(config: SafetyConfig) -> Self {
        match Self::try_new(config) {
            Ok(c) => c,
            Err(e) => panic!("invalid safety configuration: {e}"),
        }
    }

    /// A checker for `config`, or the validation error.
    pub fn try_new(config: SafetyConfig) -> Result<Self, String> {
        config.validate()?;
        let zones = config.zones().iter().map(ZoneShape::new).collect();
        let exempt = std::array::from_fn(|l| l_exempt(&config.exempt_links, l));
        let workspace = Workspace(config.workspace);
        Ok(SafetyChecker {
            config,
            zones,
            exempt,
            workspace,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig {
        &self.config
    }

    /// The zones, in checking order.
    pub fn zones(&self) -> Vec<BoxZone> {
        self.config.zones()
    }

    /// The workspace segment.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// Whether a link is exempt from the zone checks.
    pub fn is_exempt(&self, link: usize) -> bool {
        self.exempt[link]
    }

    /// The checked shapes of the model. Built from the model on every call (no allocation per
    /// shape, a few hundred nanoseconds), so a geometry change or a new wrist angle can never
    /// leave the checker with stale geometry.
    fn prepare(&self, model: &ArmModel) -> Vec<Prepared> {
        model
            .shapes()
            .iter()
            .enumerate()
            .filter(|(_, s)| !self.exempt[s.link])
            .map(|(index, s)| Prepared {
                index,
                link: s.link,
                local: s.parry_local_pose(),
                radius: s.primitive.bounding_radius(),
                lever: lever_arms(model, s),
                parry: ParryPrimitive::new(&s.primitive),
            })
            .collect()
    }

    fn exact_distance(&self, world: &Isometry3<f64>, p: &Prepared, z: &ZoneShape) -> f64 {
        parry3d::query::distance(&to_pose(world), p.parry.shape(), &z.pose, &z.cuboid)
            .map(|d| d.distance as f64)
            .unwrap_or(0.0) // every pair here is supported; treat "unsupported" as touching
    }

    fn zone_rejection(
        &self,
        model: &ArmModel,
        p: &Prepared,
        z: &ZoneShape,
        d: f64,
        s: f64,
    ) -> Rejection {
        let link = LINK_NAMES[p.link];
        let at = if s <= 0.0 {
            "at the start of the motion".to_string()
        } else {
            format!("at {:.0}% of the motion", s * 100.0)
        };
        let reason = if d <= 0.0 {
            format!("link `{link}` enters zone `{}` {at}", z.name)
        } else {
            format!(
                "link `{link}` comes within {:.1} mm of zone `{}` {at} (clearance {:.1} mm)",
                d * 1e3,
                z.name,
                self.config.clearance * 1e3
            )
        };
        Rejection {
            kind: RejectionKind::Zone,
            reason,
            link: Some(link.to_string()),
            shape: Some(model.shapes()[p.index].name.clone()),
            zone: Some(z.name.clone()),
            at_fraction: s,
        }
    }

    fn check_finite(q: &Joints, what: &str, at_fraction: f64) -> Result<(), Rejection> {
        if let Some(k) = (0..3).find(|&k| !q[k].is_finite()) {
            return Err(Rejection {
                kind: RejectionKind::InvalidCommand,
                reason: format!("joint {} {what} is not a number ({})", k + 1, q[k]),
                link: None,
                shape: None,
                zone: None,
                at_fraction,
            });
        }
        Ok(())
    }

    /// Check a whole commanded motion from `from` to `to`: joint limits of the target, and every
    /// checked link along the whole interpolated path against every zone (continuous, see the
    /// module documentation). Pure: no side effects.
    pub fn check(
        &self,
        model: &ArmModel,
        from: &Joints,
        to: &Joints,
        limits: &MotionLimits,
    ) -> Result<CheckedMotion, Rejection> {
        self.check_path(model, from, to)?;
        Ok(CheckedMotion {
            trajectory: Trajectory::new(*from, *to, limits),
            geometry_revision: model.changes().len(),
        })
    }

    /// The path part of [`check`](Self::check), with statistics.
    pub fn check_path(
        &self,
        model: &ArmModel,
        from: &Joints,
        to: &Joints,
    ) -> Result<PathReport, Rejection> {
        Self::check_finite(from, "start angle", 0.0)?;
        Self::check_finite(to, "command", 1.0)?;
        model
            .check_limits(to)
            .map_err(|e| Rejection::joint_limit(e.to_string(), 1.0))?;
        let prepared = self.prepare(model);
        let dq = to - from;
        let adq = dq.abs();
        // Largest displacement (m) of any point of each shape per unit of path progress.
        let rate: Vec<f64> = prepared
            .iter()
            .map(|p| (0..3).map(|j| adq[j] * p.lever[j]).sum())
            .collect();
        let clearance = self.config.clearance;
        let resolution = self.config.resolution;
        let mut report = PathReport {
            poses: 0,
            exact_queries: 0,
            min_distance: f64::INFINITY,
        };
        // Distance each shape-zone pair must keep: the clearance, or for a pair that starts
        // closer (a servo that settled a little off its target) its start distance.
        let nz = self.zones.len();
        let mut required = vec![clearance; prepared.len() * nz];
        let mut s = 0.0f64;
        loop {
            let q = from + dq * s;
            let poses = model.link_poses(&q);
            report.poses += 1;
            let mut ds = f64::INFINITY;
            let remaining = 1.0 - s;
            for (i, (p, &k)) in prepared.iter().zip(&rate).enumerate() {
                let world = poses[p.link] * p.local;
                let c = world.translation.vector;
                // Farthest this shape can move during the rest of the motion.
                let reach = k * remaining;
                for (zi, z) in self.zones.iter().enumerate() {
                    let req = &mut required[i * nz + zi];
                    let lb = z.point_distance(&c) - p.radius;
                    let mut free = lb - *req;
                    if free > reach {
                        continue; // cannot come near this zone before the end
                    }
                    // The bounding sphere allows a step; refine only when it would be short.
                    if free < 0.0 || free < 0.25 * reach {
                        let d = self.exact_distance(&world, p, z);
                        report.exact_queries += 1;
                        report.min_distance = report.min_distance.min(d);
                        if s == 0.0 && d < *req && d >= resolution {
                            *req = d;
                        }
                        if d < *req {
                            // Report where the path enters the zone, if it does, rather than
                            // where it first came too close.
                            let (d, s) = if d > 0.0 {
                                self.entry_along(model, from, &dq, p, k, z, s)
                                    .map_or((d, s), |se| (0.0, se))
                            } else {
                                (d, s)
                            };
                            return Err(self.zone_rejection(model, p, z, d, s));
                        }
                        free = d - *req;
                        if free > reach {
                            continue;
                        }
                    }
                    ds = ds.min(free.max(resolution) / k);
                }
            }
            // Every shape is safe for a displacement that covers [s, s + ds].
            if s + ds >= 1.0 {
                return Ok(report);
            }
            s += ds;
        }
    }

    /// Where (path fraction) shape `p`, moving at most `k` m per unit of path, first touches
    /// zone `z` after `s0`, to within `resolution`; `None` if it never does.
    #[allow(clippy::too_many_arguments)]
    fn entry_along(
        &self,
        model: &ArmModel,
        from: &Joints,
        dq: &Joints,
        p: &Prepared,
        k: f64,
        z: &ZoneShape,
        s0: f64,
    ) -> Option<f64> {
        let mut s = s0;
        loop {
            let world = model.link_poses(&(from + dq * s))[p.link] * p.local;
            let d = self.exact_distance(&world, p, z);
            if d <= 0.0 {
                return Some(s);
            }
            if s >= 1.0 || k <= 0.0 {
                return None;
            }
            s = (s + d.max(self.config.resolution) / k).min(1.0);
        }
    }

    /// Check one pose (joint limits and zones with the clearance), e.g. a sampled target.
    pub fn check_pose(&self, model: &ArmModel, q: &Joints) -> Result<(), Rejection> {
        self.check_path(model, q, q).map(|_| ())
    }

    /// The checked link closest to a zone at pose `q` (exact parry3d distances).
    pub fn proximity(&self, model: &ArmModel, q: &Joints) -> Option<Proximity> {
        let poses = model.link_poses(q);
        let mut best: Option<Proximity> = None;
        for p in self.prepare(model) {
            let world = poses[p.link] * p.local;
            for z in &self.zones {
                let d = self.exact_distance(&world, &p, z);
                if best.as_ref().is_none_or(|b| d < b.distance) {
                    best = Some(Proximity {
                        distance: d,
                        link: LINK_NAMES[p.link].to_string(),
                        shape: model.shapes()[p.index].name.clone(),
                        zone: z.name.clone(),
                    });
                }
            }
        }
        best
    }

    /// The watchdog's test of one pose during a move: a link inside a zone (no clearance), a
    /// joint beyond its limits by more than `watchdog_joint_tolerance`, or an invalid reading.
    // A Violation is returned at most once per stopped move; boxing it would only add an
    // allocation to the API.
    #[allow(clippy::result_large_err)]
    pub fn watch(&self, model: &ArmModel, q: &Joints) -> Result<(), Violation> {
        let fault = |kind, reason: String| Violation {
            kind,
            reason,
            link: None,
            shape: None,
            zone: None,
            joints: *q,
        };
        if let Some(k) = (0..3).find(|&k| !q[k].is_finite()) {
            return Err(fault(
                ViolationKind::InvalidReading,
                format!("joint {} reads {}", k + 1, q[k]),
            ));
        }
        let tol = self.config.watchdog_joint_tolerance;
        for (k, (lo, hi)) in model.joint_limits().into_iter().enumerate() {
            if q[k] < lo - tol || q[k] > hi + tol {
                return Err(fault(
                    ViolationKind::JointLimit,
                    format!(
                        "joint {} at {:.2} deg is beyond its limits [{:.1}, {:.1}] deg",
                        k + 1,
                        q[k].to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                ));
            }
        }
        let poses = model.link_poses(q);
        for s in model.shapes() {
            if self.exempt[s.link] {
                continue;
            }
            let local = s.parry_local_pose();
            let world = poses[s.link] * local;
            let radius = s.primitive.bounding_radius();
            for z in &self.zones {
                if z.point_distance(&world.translation.vector) > radius {
                    continue;
                }
                let parry = ParryPrimitive::new(&s.primitive);
                let hit = parry3d::query::intersection_test(
                    &to_pose(&world),
                    parry.shape(),
                    &z.pose,
                    &z.cuboid,
                )
                .map(|r| r.intersecting)
                .unwrap_or(true);
                if hit {
                    let link = LINK_NAMES[s.link];
                    return Err(Violation {
                        kind: ViolationKind::Zone,
                        reason: format!(
                            "link `{link}` (shape `{}`) entered zone `{}` at {}",
                            s.name,
                            z.name,
                            deg(q)
                        ),
                        link: Some(link.to_string()),
                        shape: Some(s.name.clone()),
                        zone: Some(z.name.clone()),
                        joints: *q,
                    });
                }
            }
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Workspace and target sampling

/// The workspace sphere segment: inside the sphere, `x >= min_x`, `z >= min_z` (an analytic point
/// test; the zones are the parry3d shapes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace(pub WorkspaceConfig);

impl Workspace {
    /// Whether a point (m, base frame) lies in the workspace.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let w = &self.0;
        let c = Point3::from(w.centre);
        p.x >= w.min_x && p.z >= w.min_z && (p - c).norm_squared() <= w.radius * w.radius
    }

    /// Monte-Carlo estimate of the volume (m^3) from `n` points, seeded.
    pub fn volume_monte_carlo(&self, n: usize, seed: u64) -> f64 {
        let w = &self.0;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lo = Vector3::new(
            (w.centre[0] - w.radius).max(w.min_x),
            w.centre[1] - w.radius,
            (w.centre[2] - w.radius).max(w.min_z),
        );
        let hi = Vector3::new(
            w.centre[0] + w.radius,
            w.centre[1] + w.radius,
            w.centre[2] + w.radius,
        );
        if (0..3).any(|k| lo[k] >= hi[k]) {
            return 0.0;
        }
        let inside = (0..n)
            .filter(|_| {
                let p = Point3::new(
                    rng.random_range(lo.x..hi.x),
                    rng.random_range(lo.y..hi.y),
                    rng.random_range(lo.z..hi.z),
                );
                self.contains(&p)
            })
            .count();
        (hi - lo).product() * inside as f64 / n as f64
    }
}

/// Settings of the set-target sampler.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SamplerConfig {
    /// Joint ranges (rad), `[min, max]` per joint, sampled uniformly (section III-C).
    /// Default: the elbow-up posture family in front of the robot, q1 in [-50, 50] deg, q2 in
    /// [-40, 100] deg, q3 in [-225, -95] deg. Uniform sampling over the full joint ranges would
    /// mix inverse-kinematics branches (elbow up and down, shoulder left and right) that put the
    /// lamp at the same image point; averaging the outputs of neighbouring units from different
    /// branches is meaningless and learning stalls.
    pub joint_ranges: [[f64; 2]; 3],
    /// Draws allowed for one sample before giving up (an absurdly low acceptance rate means a
    /// configuration error). Default 2000.
    pub max_draws: usize,
}

impl Default for SamplerConfig {
    fn default() -> Self {
        let r = |a: f64, b: f64| [a.to_radians(), b.to_radians()];
        SamplerConfig {
            joint_ranges: [r(-50.0, 50.0), r(-40.0, 100.0), r(-225.0, -95.0)],
            max_draws: 2000,
        }
    }
}

impl SamplerConfig {
    /// Check the configuration; the error names the bad key.
    pub fn validate(&self) -> Result<(), String> {
        for (k, r) in self.joint_ranges.iter().enumerate() {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                return Err(format!(
                    "sampler.joint_ranges[{k}] must be [min, max] with min < max, got {r:?}"
                ));
            }
        }
        if self.max_draws == 0 {
            return Err("sampler.max_draws must be at least 1".into());
        }
        Ok(())
    }
}

/// The sampler gave up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "no safe target with the lamp in the workspace in {draws} draws (acceptance so far {:.2}% of {total} draws): check sampler.joint_ranges and safety.workspace", 100.0 * *accepted as f64 / (*total).max(1) as f64
)]
pub struct SampleError {
    pub draws: usize,
    pub accepted: u64,
    pub total: u64,
}

/// Set-target mode's sampler: joint angles uniform in the configured ranges, kept if the lamp
/// lies in the workspace and the pose passes [`SafetyChecker::check_pose`]. Seeded and
/// serialisable, so an experiment can resume it bit-identically.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TargetSampler {
    config: SamplerConfig,
    rng: ChaCha8Rng,
    draws: u64,
    accepted: u64,
}

impl TargetSampler {
    pub fn new(config: SamplerConfig, seed: u64) -> Self {
        TargetSampler {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            draws: 0,
            accepted: 0,
        }
    }

    /// Draw one set-target pose.
    pub fn sample(
        &mut self,
        model: &ArmModel,
        checker: &SafetyChecker,
    ) -> Result<Joints, SampleError> {
        let r = self.config.joint_ranges;
        for _ in 0..self.config.max_draws {
            self.draws += 1;
            let q = Joints::from_fn(|k, _| self.rng.random_range(r[k][0]..r[k][1]));
            if checker.workspace().contains(&model.lamp_position(&q))
                && checker.check_pose(model, &q).is_ok()
            {
                self.accepted += 1;
                return Ok(q);
            }
        }
        Err(SampleError {
            draws: self.config.max_draws,
            accepted: self.accepted,
            total: self.draws,
        })
    }

    /// Fraction of draws kept so far.
    pub fn acceptance_rate(&self) -> f64 {
        self.accepted as f64 / self.draws.max(1) as f64
    }

    /// Draws so far.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Samples returned so far.
    pub fn accepted(&self) -> u64 {
        self.accepted
    }

    pub fn config(&self) -> &SamplerConfig {
        &self.config
    }
}
