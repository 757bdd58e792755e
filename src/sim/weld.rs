//! The links beyond link 3 welded into one rigid body for rapier.
//!
//! Of the arm's nine links only link 1-3 move relative to each other: the wrist joints 4-6 are
//! held rigid at the model's wrist angles and the `flange` and `lamp_mount` joints are fixed, so
//! links 3-6, the gripper and the lamp are one rigid body. Given to rapier as six multibody links
//! joined by locked joints, that body costs each physics step six links' worth of mass-matrix,
//! Coriolis, kinematics and mass-property work (docs/performance.md). Here it is one link: link 3
//! carries the combined mass, centre of mass and inertia of links 3-8, computed in f64 from the
//! URDF's inertials (parallel-axis theorem), and each carried link's frame is a fixed offset in
//! link 3's frame. It is the same rigid-body system; only the f32 rounding inside rapier differs.
//!
//! The rapier world has no colliders (see `load_urdf` in `rapier_arm.rs`: the safety zones and
//! the cameras' occlusion use the model's collision shapes outside the physics), so there are
//! no collision shapes to move onto the carrier.

use crate::robot::{ArmModel, JOINT_NAMES, LINK_NAMES, NUM_LINKS, RobotError, urdf_pose};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::{MassProperties, Pose, Vector};
use std::path::Path;

/// Index (into [`LINK_NAMES`]) of the link that carries the welded links: the forearm.
pub(super) const CARRIER: usize = 3;
/// Number of links welded to the carrier: links 4-6, gripper and lamp.
const CARRIED: usize = NUM_LINKS - CARRIER - 1;

/// Mass (kg), centre of mass (m) and inertia tensor about the centre of mass (kg m^2), both in
/// one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Inertia {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub tensor: Matrix3<f64>,
}

impl Inertia {
    /// A URDF `<inertial>` in its link's frame (the tensor is given in the `<origin>`'s axes).
    fn from_urdf(inertial: &urdf_rs::Inertial) -> Self {
        let origin = urdf_pose(&inertial.origin);
        let i = &inertial.inertia;
        let local = Matrix3::new(
            i.ixx, i.ixy, i.ixz, //
            i.ixy, i.iyy, i.iyz, //
            i.ixz, i.iyz, i.izz,
        );
        let r = origin.rotation.to_rotation_matrix();
        Inertia {
            mass: inertial.mass.value,
            com: origin.translation.vector,
            tensor: r * local * r.transpose(),
        }
    }

    /// The same body expressed in the frame in which `frame` is this body's frame.
    fn moved(&self, frame: &Isometry3<f64>) -> Self {
        let r = frame.rotation.to_rotation_matrix();
        Inertia {
            mass: self.mass,
            com: frame.transform_vector(&self.com) + frame.translation.vector,
            tensor: r * self.tensor * r.transpose(),
        }
    }

    /// Several bodies (all in one frame) joined rigidly: total mass, mass-weighted centre of
    /// mass, and each tensor shifted to the joint centre of mass by the parallel-axis theorem,
    /// `I = sum_k I_k + m_k (|d_k|^2 E - d_k d_k^T)` with `d_k = c_k - c`.
    fn combined(parts: &[Inertia]) -> Self {
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        let com = parts
            .iter()
            .fold(Vector3::zeros(), |acc, p| acc + p.com * p.mass)
            / mass;
        let tensor = parts.iter().fold(Matrix3::zeros(), |acc, p| {
            let d = p.com - com;
            acc + p.tensor + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
        });
        Inertia { mass, com, tensor }
    }

    /// Rapier's mass properties of this body: principal inertias and their axes found in f64,
    /// then rounded to rapier's f32.
    pub fn mass_properties(&self) -> MassProperties {
        let eigen = self.tensor.symmetric_eigen();
        let mut axes = eigen.eigenvectors;
        if axes.determinant() < 0.0 {
            axes.column_mut(2).neg_mut();
        }
        let frame = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
        let frame: Pose =
            Isometry3::from_parts(Translation3::identity(), frame.cast::<f32>()).into();
        let p = eigen.eigenvalues;
        MassProperties::with_principal_inertia_frame(
            Vector::new(self.com.x as f32, self.com.y as f32, self.com.z as f32),
            self.mass as f32,
            Vector::new(p.x as f32, p.y as f32, p.z as f32),
            frame.rotation,
        )
    }
}

/// Link 3 with links 4-6, the gripper and the lamp welded to it.
pub(super) struct Weld {
    /// The URDF inertial of link 3 and of each carried link, each in its own link frame.
    parts: [Inertia; CARRIED + 1],
    /// Frame of each carried link (links 4..=8) in link 3's frame.
    offsets: [Isometry3<f64>; CARRIED],
    /// The welded body in link 3's frame.
    body: Inertia,
}

impl Weld {
    /// The weld of the URDF `robot` (read from `path`) with the model's wrist angles and
    /// geometry changes; a carried link missing from the URDF is a structural error of `path`.
    pub fn new(robot: &urdf_rs::Robot, model: &ArmModel, path: &Path) -> Result<Self, RobotError> {
        let mut parts = [Inertia {
            mass: 0.0,
            com: Vector3::zeros(),
            tensor: Matrix3::zeros(),
        }; CARRIED + 1];
        for (k, part) in parts.iter_mut().enumerate() {
            let name = LINK_NAMES[CARRIER + k];
            let link = robot.links.iter().find(|l| l.name == name).ok_or_else(|| {
                RobotError::Structure {
                    path: path.to_path_buf(),
                    problem: format!("link `{name}` missing"),
                }
            })?;
            *part = Inertia::from_urdf(&link.inertial);
        }
        let mut weld = Weld {
            parts,
            offsets: [Isometry3::identity(); CARRIED],
            body: parts[0],
        };
        weld.update(model);
        Ok(weld)
    }

    /// Recompute the carried links' offsets and the welded body from the model's joint origins
    /// (after a geometry change of a segment beyond link 3) and its wrist angles: the forward
    /// kinematics of [`ArmModel::link_poses_full`] from link 3 on.
    pub fn update(&mut self, model: &ArmModel) {
        let origins = model.joint_origins();
        let axes = model.joint_axes();
        let wrist = model.wrist();
        let mut t = Isometry3::identity();
        for (k, offset) in self.offsets.iter_mut().enumerate() {
            let j = CARRIER + k;
            t *= origins[j];
            if j < 6 {
                t *= UnitQuaternion::from_axis_angle(&axes[j], wrist[j - 3]);
            }
            *offset = t;
        }
        let mut moved = self.parts;
        for (k, part) in moved.iter_mut().enumerate().skip(1) {
            *part = part.moved(&self.offsets[k - 1]);
        }
        self.body = Inertia::combined(&moved);
    }

    /// The welded body (link 3's frame).
    pub fn body(&self) -> &Inertia {
        &self.body
    }

    /// Frame of link `link` (index into [`LINK_NAMES`], beyond [`CARRIER`]) in link 3's frame.
    pub fn offset(&self, link: usize) -> &Isometry3<f64> {
        &self.offsets[link - CARRIER - 1]
    }
}

/// Whether joint `joint` (index into [`JOINT_NAMES`]) lies inside the weld.
pub(super) fn welded_joint(joint: usize) -> bool {
    joint >= CARRIER
}

/// The URDF `robot` without the carried links and the joints that held them: what rapier gets.
pub(super) fn cut(robot: &urdf_rs::Robot) -> urdf_rs::Robot {
    let mut cut = robot.clone();
    cut.links
        .retain(|l| !LINK_NAMES[CARRIER + 1..].contains(&l.name.as_str()));
    cut.joints
        .retain(|j| !JOINT_NAMES[CARRIER..].contains(&j.name.as_str()));
    cut
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(mass: f64, x: f64, y: f64, z: f64) -> Inertia {
        Inertia {
            mass,
            com: Vector3::new(x, y, z),
            tensor: Matrix3::zeros(),
        }
    }

    #[test]
    fn two_point_masses_make_a_dumbbell() {
        // 1 kg at x = 0 and 3 kg at x = 1: centre at 0.75, I_yy = I_zz = 1 * 0.75^2 + 3 * 0.25^2.
        let b = Inertia::combined(&[point(1.0, 0.0, 0.0, 0.0), point(3.0, 1.0, 0.0, 0.0)]);
        assert_eq!(b.mass, 4.0);
        assert!((b.com - Vector3::new(0.75, 0.0, 0.0)).norm() < 1e-15);
        let i = 0.75f64.powi(2) + 3.0 * 0.25f64.powi(2);
        let want = Matrix3::from_diagonal(&Vector3::new(0.0, i, i));
        assert!((b.tensor - want).norm() < 1e-15, "{}", b.tensor);
    }

    #[test]
    fn off_axis_masses_give_products_of_inertia() {
        // Two unit masses at (1, 1, 0) and (-1, -1, 0): I_xy = -sum m x y = -2.
        let b = Inertia::combined(&[point(1.0, 1.0, 1.0, 0.0), point(1.0, -1.0, -1.0, 0.0)]);
        assert!((b.tensor[(0, 1)] + 2.0).abs() < 1e-15);
        assert!((b.tensor[(2, 2)] - 4.0).abs() < 1e-15);
        // Its principal inertias: 0 along (1, 1, 0), 4 across it in the plane, 4 about z.
        let mp = b.mass_properties();
        let mut p = [
            mp.principal_inertia().x,
            mp.principal_inertia().y,
            mp.principal_inertia().z,
        ];
        p.sort_by(f32::total_cmp);
        assert!(
            (p[0] - 0.0).abs() < 1e-6 && (p[1] - 4.0).abs() < 1e-6 && (p[2] - 4.0).abs() < 1e-6
        );
    }

    #[test]
    fn moving_a_body_rotates_its_tensor() {
        // A rod along x (I_yy = I_zz = 1) turned 90 degrees about z lies along y.
        let rod = Inertia {
            mass: 1.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            tensor: Matrix3::from_diagonal(&Vector3::new(0.0, 1.0, 1.0)),
        };
        let turn = Isometry3::rotation(Vector3::z() * std::f64::consts::FRAC_PI_2);
        let m = rod.moved(&turn);
        assert!((m.com - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        let want = Matrix3::from_diagonal(&Vector3::new(1.0, 0.0, 1.0));
        assert!((m.tensor - want).norm() < 1e-15, "{}", m.tensor);
    }

    #[test]
    fn the_puma_weld_carries_links_3_to_8() {
        let model = ArmModel::puma562().unwrap();
        let text = std::fs::read_to_string(model.source()).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        let weld = Weld::new(&robot, &model, model.source()).unwrap();
        // 4.8 + 0.82 + 0.34 + 0.09 + 0.5 + 0.02 kg (MuJoCo's fused link 3: 6.57 kg).
        assert!((weld.body().mass - 6.57).abs() < 1e-12);
        // Each carried link's offset is the model's forward kinematics from link 3.
        let q = crate::robot::Joints::new(0.3, 0.5, -1.0);
        let poses = model.link_poses(&q);
        for l in CARRIER + 1..NUM_LINKS {
            let p = poses[CARRIER] * weld.offset(l);
            assert!((p.translation.vector - poses[l].translation.vector).norm() < 1e-12);
            assert!(p.rotation.angle_to(&poses[l].rotation) < 1e-12);
        }
        // Lengthening the tool by 100 mm moves the lamp's 20 g with it: the centre of mass moves
        // 0.02 * 0.1 / 6.57 m along the tool axis (z of the lamp's frame in link 3's).
        let mut longer = model.clone();
        longer
            .change_segment(crate::robot::Segment::Tool, 0.1)
            .unwrap();
        let mut moved = Weld::new(&robot, &model, model.source()).unwrap();
        moved.update(&longer);
        let axis = weld.offset(NUM_LINKS - 1).rotation * Vector3::z();
        let shift = moved.body().com - weld.body().com;
        assert!(
            (shift - axis * (0.02 * 0.1 / 6.57)).norm() < 1e-12,
            "{shift}"
        );
        assert!(
            (moved.offset(NUM_LINKS - 1).translation.vector
                - weld.offset(NUM_LINKS - 1).translation.vector
                - axis * 0.1)
                .norm()
                < 1e-12
        );
        // The rapier URDF keeps links 0-3 and joints 1-3.
        let cut = cut(&robot);
        assert_eq!(cut.links.len(), CARRIER + 1);
        assert_eq!(cut.joints.len(), CARRIER);
    }
}
