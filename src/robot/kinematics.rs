//! Forward kinematics of every link and of the lamp ("the well-known geometry of the robot",
//! paper section III-D), its numerical inverse for positions, and the standard DH chain of the
//! PUMA 560 that the URDF is checked against.

use super::{ArmModel, Joints, LAMP_LINK, LinkPoses, NUM_LINKS};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

impl ArmModel {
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
        Self::lamp_of(&self.link_poses(q))
    }

    /// The lamp's position (m, base frame) in links already posed ([`Self::link_poses`]).
    pub fn lamp_of(poses: &LinkPoses) -> Point3<f64> {
        Point3::from(poses[LAMP_LINK].translation.vector)
    }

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
