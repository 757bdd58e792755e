//! The PUMA 562 model: the URDF in `assets/`, joint limits, and the analytic forward kinematics of
//! every link and of the lamp ("the well-known geometry of the robot", paper section III-D).
//!
//! The chain is read from the URDF (joint origins, axes, limits, collision primitives) and the
//! forward kinematics is the closed-form product of the joint transforms
//! `T_i = Origin_i * Rot(axis_i, q_i)`, which for this URDF equals the standard DH chain of the
//! PUMA 560 (tested against the DH formula in `tests/robot.rs`).
//!
//! SI units throughout: metres, radians.

pub mod trajectory;

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The three commanded joint angles (rad): waist, shoulder, elbow. The wrist is held rigid.
pub type Joints = Vector3<f64>;

/// Rest pose of the arm (rad): upper arm raised 40 deg, elbow bent (elbow-up posture), lamp in
/// front of the robot at about (0.80, -0.15, 0.53) m.
pub fn rest_pose() -> Joints {
    Joints::new(0.0, 40f64.to_radians(), -170f64.to_radians())
}

/// Links of the chain, in order. Index into [`LinkPoses`].
pub const LINK_NAMES: [&str; 9] = [
    "base_link",
    "link1",
    "link2",
    "link3",
    "link4",
    "link5",
    "link6",
    "gripper",
    "lamp",
];
/// Joints of the chain, in order: joint `i` connects link `i` to link `i + 1`.
pub const JOINT_NAMES: [&str; 8] = [
    "joint1",
    "joint2",
    "joint3",
    "joint4",
    "joint5",
    "joint6",
    "flange",
    "lamp_mount",
];
/// Index of the lamp link in [`LINK_NAMES`].
pub const LAMP_LINK: usize = 8;
/// Index of the gripper link in [`LINK_NAMES`].
pub const GRIPPER_LINK: usize = 7;
/// Number of links.
pub const NUM_LINKS: usize = 9;

/// Poses of every link frame in the base frame, indexed as [`LINK_NAMES`].
pub type LinkPoses = [Isometry3<f64>; NUM_LINKS];

/// Errors loading or changing the arm model. Every variant names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("URDF file {path} is not valid URDF: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("URDF file {path}: {problem}")]
    Structure { path: PathBuf, problem: String },
    #[error("invalid geometry change: {0}")]
    Geometry(String),
}

/// A collision primitive in its link's frame. Cylinders and capsules run along local z (URDF).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Primitive {
    Cuboid { half_extents: [f64; 3] },
    Cylinder { radius: f64, half_length: f64 },
    Capsule { radius: f64, half_length: f64 },
    Sphere { radius: f64 },
}

impl Primitive {
    /// The primitive as a parry3d shape (f32, cylinders and capsules rotated to run along z is
    /// the caller's job: see [`LinkShape::parry_local_pose`]).
    pub fn to_parry(&self) -> parry3d::shape::SharedShape {
        use parry3d::shape::SharedShape;
        match *self {
            Primitive::Cuboid { half_extents: h } => {
                SharedShape::cuboid(h[0] as f32, h[1] as f32, h[2] as f32)
            }
            // parry's cylinder runs along y; the local pose rotates it onto z.
            Primitive::Cylinder {
                radius,
                half_length,
            } => SharedShape::cylinder(half_length as f32, radius as f32),
            Primitive::Capsule {
                radius,
                half_length,
            } => SharedShape::capsule_z(half_length as f32, radius as f32),
            Primitive::Sphere { radius } => SharedShape::ball(radius as f32),
        }
    }

    /// Radius of a sphere around the shape's local origin that encloses it.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Primitive::Cuboid { half_extents: h } => {
                (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt()
            }
            Primitive::Cylinder {
                radius,
                half_length,
            } => (radius * radius + half_length * half_length).sqrt(),
            Primitive::Capsule {
                radius,
                half_length,
            } => radius + half_length,
            Primitive::Sphere { radius } => radius,
        }
    }
}

/// One collision primitive of the arm, attached to a link.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkShape {
    /// Index into [`LINK_NAMES`].
    pub link: usize,
    /// The URDF collision element's name (or a generated one).
    pub name: String,
    /// Pose of the primitive in the link frame (URDF convention: cylinders along z).
    pub local: Isometry3<f64>,
    pub primitive: Primitive,
}

impl LinkShape {
    /// The pose to give the parry3d shape from [`Primitive::to_parry`] in the link frame:
    /// parry's cylinders run along y, URDF's along z.
    pub fn parry_local_pose(&self) -> Isometry3<f64> {
        match self.primitive {
            Primitive::Cylinder { .. } => {
                self.local
                    * UnitQuaternion::from_axis_angle(
                        &Vector3::x_axis(),
                        std::f64::consts::FRAC_PI_2,
                    )
            }
            _ => self.local,
        }
    }
}

/// An arm segment whose length can change at run time (the paper's elongation experiment).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Segment {
    /// Shoulder to elbow (a2): moves joint 3 along the upper arm.
    UpperArm,
    /// Elbow to wrist centre (d4): moves joint 5 along the forearm.
    Forearm,
    /// Flange to lamp: moves the lamp along the gripper axis. With the wrist rigid at zero this
    /// axis continues the forearm, so it is "the last arm segment" of the paper's Fig. 7.
    Tool,
}

impl Segment {
    /// Index of the joint (into [`JOINT_NAMES`]) whose origin moves, and the radius of the
    /// extension piece added to the collision geometry when the segment grows.
    fn joint_and_radius(self) -> (usize, f64) {
        match self {
            Segment::UpperArm => (2, 0.05),
            Segment::Forearm => (4, 0.04),
            Segment::Tool => (7, 0.008),
        }
    }
}

/// A geometry change applied to the model, in the form a simulator needs to apply it too.
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryChange {
    pub segment: Segment,
    /// Change of length (m), positive = longer.
    pub delta: f64,
    /// Index into [`JOINT_NAMES`] of the joint whose origin moved.
    pub joint: usize,
    /// The joint's new origin in its parent link's frame.
    pub new_origin: Isometry3<f64>,
    /// Collision geometry added to the parent link to cover the extension (none when shortened).
    pub added_shape: Option<LinkShape>,
}

/// Velocity and acceleration limits of the commanded joints (rad/s, rad/s^2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotionLimits {
    pub max_velocity: [f64; 3],
    pub max_acceleration: [f64; 3],
}

impl Default for MotionLimits {
    /// Half the PUMA's rated joint speeds, and accelerations that reach them in about 0.3 s:
    /// conservative, as RCCL trajectories for learning trials were.
    fn default() -> Self {
        MotionLimits {
            max_velocity: [0.95, 0.75, 1.2],
            max_acceleration: [3.0, 2.5, 4.0],
        }
    }
}

/// The arm's geometry: what the analytic forward kinematics needs, read from the URDF.
#[derive(Debug, Clone)]
pub struct ArmModel {
    source: PathBuf,
    /// Joint origins in the parent link's frame, indexed as [`JOINT_NAMES`].
    origins: [Isometry3<f64>; 8],
    /// Rotation axes (unit, in the joint frame) of the six revolute joints.
    axes: [Unit<Vector3<f64>>; 6],
    /// Joint position limits (rad) of the six revolute joints, from the URDF.
    limits: [(f64, f64); 6],
    /// Effort limits (N m) and velocity limits (rad/s) from the URDF.
    efforts: [f64; 6],
    velocities: [f64; 6],
    /// Angles at which the wrist joints 4-6 are held rigid (rad).
    wrist: [f64; 3],
    shapes: Vec<LinkShape>,
    changes: Vec<GeometryChange>,
}

impl ArmModel {
    /// The bundled PUMA 562 (`assets/puma562.urdf`).
    pub fn puma562() -> Result<Self, RobotError> {
        Self::load(default_urdf_path())
    }

    /// Load and validate a URDF: it must hold the PUMA chain with the links and joints named in
    /// [`LINK_NAMES`] and [`JOINT_NAMES`], revolute joints 1-6 with limits, fixed `flange` and
    /// `lamp_mount`, and primitive collision geometry only.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, RobotError> {
        let path = path.as_ref().to_path_buf();
        let text = std::fs::read_to_string(&path).map_err(|source| RobotError::Io {
            path: path.clone(),
            source,
        })?;
        let robot = urdf_rs::read_from_string(&text).map_err(|e| RobotError::Parse {
            path: path.clone(),
            message: e.to_string(),
        })?;
        Self::from_urdf(&robot, &path)
    }

    fn from_urdf(robot: &urdf_rs::Robot, path: &Path) -> Result<Self, RobotError> {
        let err = |problem: String| RobotError::Structure {
            path: path.to_path_buf(),
            problem,
        };
        let mut origins = [Isometry3::identity(); 8];
        let mut axes = [Vector3::z_axis(); 6];
        let mut limits = [(0.0, 0.0); 6];
        let mut efforts = [0.0; 6];
        let mut velocities = [0.0; 6];
        for (i, name) in JOINT_NAMES.iter().enumerate() {
            let j = robot
                .joints
                .iter()
                .find(|j| j.name == *name)
                .ok_or_else(|| {
                    err(format!(
                        "missing joint `{name}` (expected joints {JOINT_NAMES:?})"
                    ))
                })?;
            if j.parent.link != LINK_NAMES[i] || j.child.link != LINK_NAMES[i + 1] {
                return Err(err(format!(
                    "joint `{name}` connects `{}` -> `{}`, expected `{}` -> `{}`",
                    j.parent.link,
                    j.child.link,
                    LINK_NAMES[i],
                    LINK_NAMES[i + 1]
                )));
            }
            origins[i] = urdf_pose(&j.origin);
            if !origins[i].translation.vector.iter().all(|v| v.is_finite()) {
                return Err(err(format!("joint `{name}` has a non-finite origin")));
            }
            if i < 6 {
                if !matches!(j.joint_type, urdf_rs::JointType::Revolute) {
                    return Err(err(format!(
                        "joint `{name}` must be revolute (with limits)"
                    )));
                }
                let a = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                if !a.iter().all(|v| v.is_finite()) || a.norm() <= 1e-9 {
                    return Err(err(format!("joint `{name}` has a degenerate axis")));
                }
                axes[i] = Unit::new_normalize(a);
                let (lo, hi) = (j.limit.lower, j.limit.upper);
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(err(format!(
                        "joint `{name}` has invalid limits [{lo}, {hi}]"
                    )));
                }
                limits[i] = (lo, hi);
                efforts[i] = j.limit.effort;
                velocities[i] = j.limit.velocity;
            } else if !matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                return Err(err(format!("joint `{name}` must be fixed")));
            }
        }
        let mut shapes = Vec::new();
        for (li, lname) in LINK_NAMES.iter().enumerate() {
            let link = robot
                .links
                .iter()
                .find(|l| l.name == *lname)
                .ok_or_else(|| err(format!("missing link `{lname}`")))?;
            for (ci, c) in link.collision.iter().enumerate() {
                let primitive = match &c.geometry {
                    urdf_rs::Geometry::Box { size } => Primitive::Cuboid {
                        half_extents: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                    },
                    urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
                        radius: *radius,
                        half_length: length / 2.0,
                    },
                    urdf_rs::Geometry::Capsule { radius, length } => Primitive::Capsule {
                        radius: *radius,
                        half_length: length / 2.0,
                    },
                    urdf_rs::Geometry::Sphere { radius } => Primitive::Sphere { radius: *radius },
                    urdf_rs::Geometry::Mesh { filename, .. } => {
                        return Err(err(format!(
                            "link `{lname}` uses mesh `{filename}`; only primitive collision geometry is supported"
                        )));
                    }
                };
                shapes.push(LinkShape {
                    link: li,
                    name: c.name.clone().unwrap_or_else(|| format!("{lname}_{ci}")),
                    local: urdf_pose(&c.origin),
                    primitive,
                });
            }
        }
        if !shapes.iter().any(|s| s.link == LAMP_LINK) {
            return Err(err("link `lamp` has no collision geometry".into()));
        }
        Ok(ArmModel {
            source: path.to_path_buf(),
            origins,
            axes,
            limits,
            efforts,
            velocities,
            wrist: [0.0; 3],
            shapes,
            changes: Vec::new(),
        })
    }

    /// The URDF file this model was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Limits (rad) of the three commanded joints.
    pub fn joint_limits(&self) -> [(f64, f64); 3] {
        [self.limits[0], self.limits[1], self.limits[2]]
    }

    /// Limits (rad) of all six joints.
    pub fn all_joint_limits(&self) -> [(f64, f64); 6] {
        self.limits
    }

    /// Effort limits (N m) of the six joints, as in the URDF.
    pub fn efforts(&self) -> [f64; 6] {
        self.efforts
    }

    /// Velocity limits (rad/s) of the six joints, as in the URDF.
    pub fn velocity_limits(&self) -> [f64; 6] {
        self.velocities
    }

    /// Angles (rad) at which wrist joints 4-6 are held.
    pub fn wrist(&self) -> [f64; 3] {
        self.wrist
    }

    /// Hold the wrist at other angles (rad); they must lie within the joint limits.
    pub fn set_wrist(&mut self, wrist: [f64; 3]) -> Result<(), RobotError> {
        for (k, &a) in wrist.iter().enumerate() {
            let (lo, hi) = self.limits[3 + k];
            if !(a.is_finite() && a >= lo && a <= hi) {
                return Err(RobotError::Geometry(format!(
                    "wrist joint {} angle {a} rad outside [{lo}, {hi}]",
                    k + 4
                )));
            }
        }
        self.wrist = wrist;
        Ok(())
    }

    /// Check that commanded angles are finite and inside the joint limits; the error names the
    /// joint, the value and the limits in degrees.
    pub fn check_limits(&self, q: &Joints) -> Result<(), String> {
        for k in 0..3 {
            let (lo, hi) = self.limits[k];
            if !q[k].is_finite() {
                return Err(format!(
                    "joint {} command is not a number ({})",
                    k + 1,
                    q[k]
                ));
            }
            if q[k] < lo || q[k] > hi {
                return Err(format!(
                    "joint {} command {:.3} deg outside its limits [{:.1}, {:.1}] deg",
                    k + 1,
                    q[k].to_degrees(),
                    lo.to_degrees(),
                    hi.to_degrees()
                ));
            }
        }
        Ok(())
    }

    /// All six joint angles for commanded angles `q` and the rigid wrist.
    pub fn full_angles(&self, q: &Joints) -> [f64; 6] {
        [
            q[0],
            q[1],
            q[2],
            self.wrist[0],
            self.wrist[1],
            self.wrist[2],
        ]
    }

    /// Joint origins in the parent link frames, indexed as [`JOINT_NAMES`].
    pub fn joint_origins(&self) -> &[Isometry3<f64>; 8] {
        &self.origins
    }

    /// Rotation axes of the six revolute joints in their joint frames.
    pub fn joint_axes(&self) -> &[Unit<Vector3<f64>>; 6] {
        &self.axes
    }

    /// Forward kinematics of every link for all six joint angles:
    /// `T_{i+1} = T_i * Origin_i * Rot(axis_i, q_i)`.
    pub fn link_poses_full(&self, q6: &[f64; 6]) -> LinkPoses {
        let mut poses = [Isometry3::identity(); NUM_LINKS];
        for i in 0..8 {
            let mut t = poses[i] * self.origins[i];
            if i < 6 {
                t *= UnitQuaternion::from_axis_angle(&self.axes[i], q6[i]);
            }
            poses[i + 1] = t;
        }
        poses
    }

    /// Forward kinematics of every link for the commanded angles and the rigid wrist.
    pub fn link_poses(&self, q: &Joints) -> LinkPoses {
        self.link_poses_full(&self.full_angles(q))
    }

    /// Position of the lamp (m, base frame).
    pub fn lamp_position(&self, q: &Joints) -> Point3<f64> {
        let p = self.link_poses(q)[LAMP_LINK];
        Point3::from(p.translation.vector)
    }

    /// The collision primitives of all links (including geometry added by elongations).
    pub fn shapes(&self) -> &[LinkShape] {
        &self.shapes
    }

    /// The geometry changes applied so far, in order.
    pub fn changes(&self) -> &[GeometryChange] {
        &self.changes
    }

    /// Current length of a segment (m): the distance from the moving joint's parent joint to it.
    pub fn segment_length(&self, segment: Segment) -> f64 {
        let (j, _) = segment.joint_and_radius();
        self.origins[j].translation.vector.norm()
    }

    /// Lengthen (delta > 0) or shorten a segment by moving the joint at its end along the
    /// segment, and add a collision piece covering the extension. Returns the change so that a
    /// simulator can apply the same one.
    pub fn change_segment(
        &mut self,
        segment: Segment,
        delta: f64,
    ) -> Result<GeometryChange, RobotError> {
        if !delta.is_finite() {
            return Err(RobotError::Geometry(format!(
                "segment change {delta} m is not finite"
            )));
        }
        let (j, radius) = segment.joint_and_radius();
        let old = self.origins[j].translation.vector;
        let len = old.norm();
        if len + delta < 0.02 {
            return Err(RobotError::Geometry(format!(
                "{segment:?} would be {:.1} mm long (minimum 20 mm)",
                (len + delta) * 1e3
            )));
        }
        let dir = old / len;
        let new = old + dir * delta;
        let mut new_origin = self.origins[j];
        new_origin.translation = Translation3::from(new);
        // The extension piece stops short of the lamp bulb (radius 10 mm) so that it never
        // hides the lamp it carries.
        let clearance = if segment == Segment::Tool { 0.015 } else { 0.0 };
        let piece_end = new - dir * clearance;
        let piece = (piece_end - old).dot(&dir);
        let added_shape = (delta > 0.0 && piece > 1e-3).then(|| {
            // A cylinder along the segment from the old end to the new one, on the parent link.
            let mid = (old + piece_end) / 2.0;
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &dir).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
            LinkShape {
                link: j,
                name: format!("{segment:?}_extension_{}", self.changes.len()).to_lowercase(),
                local: Isometry3::from_parts(Translation3::from(mid), rot),
                primitive: Primitive::Cylinder {
                    radius,
                    half_length: delta / 2.0,
                },
            }
        });
        self.origins[j] = new_origin;
        if let Some(s) = &added_shape {
            self.shapes.push(s.clone());
        }
        let change = GeometryChange {
            segment,
            delta,
            joint: j,
            new_origin,
            added_shape,
        };
        self.changes.push(change.clone());
        Ok(change)
    }
}

/// Path of the bundled URDF.
pub fn default_urdf_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets")
        .join("puma562.urdf")
}

/// A URDF `<origin xyz rpy>` as an isometry: `Trans(xyz) * Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn urdf_pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let t = Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]);
    let r = UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Isometry3::from_parts(t, r)
}

/// Standard Denavit-Hartenberg forward kinematics of the PUMA 560 (Corke), the reference the
/// URDF is checked against: `T = prod Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`, then the tool
/// offset along z6.
pub fn dh_wrist_and_tool(q6: &[f64; 6], tool_z: f64) -> Point3<f64> {
    use std::f64::consts::FRAC_PI_2;
    const DH: [(f64, f64, f64); 6] = [
        (0.6718, 0.0, FRAC_PI_2),
        (0.0, 0.4318, 0.0),
        (0.15005, 0.0203, -FRAC_PI_2),
        (0.4318, 0.0, FRAC_PI_2),
        (0.0, 0.0, -FRAC_PI_2),
        (0.0, 0.0, 0.0),
    ];
    let mut t = Isometry3::identity();
    for (i, &(d, a, alpha)) in DH.iter().enumerate() {
        t = t
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q6[i])
            * Translation3::new(a, 0.0, d)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    }
    t * Point3::new(0.0, 0.0, tool_z)
}

impl ArmModel {
    /// Joint angles that put the lamp at `p` (m), by damped Newton iterations on the analytic
    /// kinematics from `start`, so the solution stays in `start`'s posture family. `None` if
    /// it does not converge to 1 micrometre or leaves the joint limits.
    pub fn inverse_position(&self, p: &Point3<f64>, start: &Joints) -> Option<Joints> {
        let mut q = *start;
        for _ in 0..100 {
            let r = p - self.lamp_position(&q);
            if r.norm() < 1e-6 {
                return self.check_limits(&q).is_ok().then_some(q);
            }
            let h = 1e-6;
            let mut j = nalgebra::Matrix3::zeros();
            for k in 0..3 {
                let mut a = q;
                a[k] += h;
                j.set_column(k, &((self.lamp_position(&a) - self.lamp_position(&q)) / h));
            }
            let jt = j.transpose();
            let step = (jt * j + nalgebra::Matrix3::identity() * 1e-8).try_inverse()? * jt * r;
            let m = step.amax();
            q += if m > 0.2 { step * (0.2 / m) } else { step };
        }
        None
    }
}
