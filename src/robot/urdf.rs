//! Reading the arm model from a URDF: the chain of [`LINK_NAMES`] and [`JOINT_NAMES`], the
//! joints' origins, axes and limits, and the links' primitive collision geometry.

use super::{ArmModel, JOINT_NAMES, LAMP_LINK, LINK_NAMES, LinkShape, Primitive, RobotError};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};

/// What the URDF's joints give the model, indexed as [`JOINT_NAMES`] (the six revolute joints
/// for axes and limits).
struct ChainJoints {
    origins: [Isometry3<f64>; 8],
    axes: [Unit<Vector3<f64>>; 6],
    limits: [(f64, f64); 6],
    efforts: [f64; 6],
    velocities: [f64; 6],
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
        let joints = read_joints(robot, path)?;
        let shapes = read_shapes(robot, path)?;
        Ok(ArmModel {
            source: path.to_path_buf(),
            origins: joints.origins,
            axes: joints.axes,
            limits: joints.limits,
            efforts: joints.efforts,
            velocities: joints.velocities,
            wrist: [0.0; 3],
            shapes,
            changes: Vec::new(),
        })
    }
}

/// A structural problem of the URDF at `path`.
fn structure(path: &Path, problem: String) -> RobotError {
    RobotError::Structure {
        path: path.to_path_buf(),
        problem,
    }
}

/// The joints of the chain, in the order of [`JOINT_NAMES`], checked: each connects the links
/// it should, has a finite origin, and is revolute with a proper axis and limits (joints 1-6) or
/// fixed (`flange`, `lamp_mount`).
fn read_joints(robot: &urdf_rs::Robot, path: &Path) -> Result<ChainJoints, RobotError> {
    let err = |problem: String| structure(path, problem);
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
    Ok(ChainJoints {
        origins,
        axes,
        limits,
        efforts,
        velocities,
    })
}

/// The collision primitives of every link of [`LINK_NAMES`], in link order and in the order of
/// each link's `<collision>` elements; the lamp must have some.
fn read_shapes(robot: &urdf_rs::Robot, path: &Path) -> Result<Vec<LinkShape>, RobotError> {
    let err = |problem: String| structure(path, problem);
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
    Ok(shapes)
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
