//! A synthetic smooth 3 → 4 "robot and two cameras" world, for tests and benchmarks of the
//! learners (not the PUMA, not our simulator): a 3-joint arm (base yaw, shoulder, elbow) whose
//! end point two pinhole cameras see, with the lamp detector's 0.5-pixel quantisation. The
//! learners must learn its inverse, image coordinates → joint angles, without being told the
//! geometry.

use super::init::InitRanges;
use super::{LearnError, LearnOutcome, Learner, Recall, TrialData};
use nalgebra::{Matrix3, Vector3, Vector4};
use rand::{Rng, RngExt};

/// A pinhole camera; image coordinates in pixels, origin top-left, x right, y down.
#[derive(Debug, Clone, PartialEq)]
pub struct PinholeCamera {
    /// Optical centre (m).
    pub position: Vector3<f64>,
    /// World → camera rotation; rows are the camera's right, down and forward axes.
    pub rotation: Matrix3<f64>,
    /// Focal length (pixels).
    pub focal_px: f64,
    /// Principal point (pixels).
    pub centre: [f64; 2],
}

impl PinholeCamera {
    /// A camera at `position` looking at `target`, with the world's z axis up in the image.
    pub fn look_at(position: Vector3<f64>, target: Vector3<f64>, focal_px: f64) -> Self {
        let forward = (target - position).normalize();
        let right = forward.cross(&Vector3::z()).normalize();
        let down = forward.cross(&right);
        PinholeCamera {
            position,
            rotation: Matrix3::from_rows(&[
                right.transpose(),
                down.transpose(),
                forward.transpose(),
            ]),
            focal_px,
            centre: [280.0, 240.0],
        }
    }

    /// Image coordinates of the world point `p` (which must be in front of the camera).
    pub fn project(&self, p: &Vector3<f64>) -> [f64; 2] {
        let c = self.rotation * (p - self.position);
        [
            self.centre[0] + self.focal_px * c.x / c.z,
            self.centre[1] + self.focal_px * c.y / c.z,
        ]
    }
}

/// The toy world: arm geometry, cameras, the joint box targets are drawn from.
#[derive(Debug, Clone, PartialEq)]
pub struct ToyWorld {
    /// Upper and lower arm lengths (m).
    pub links: [f64; 2],
    /// Height of the shoulder above the ground (m).
    pub shoulder_height: f64,
    /// The two cameras; `u = (u1, u2)` of the first, `(u3, u4)` of the second.
    pub cameras: [PinholeCamera; 2],
    /// Lower corner of the joint box of the targets (rad): yaw, shoulder, elbow.
    pub theta_min: [f64; 3],
    /// Upper corner of that box (rad). The elbow stays bent (away from the singularity at 0).
    pub theta_max: [f64; 3],
    /// Quantisation of observed image coordinates (pixels); 0 for exact projections.
    pub quantum_px: f64,
}

impl Default for ToyWorld {
    /// Links of 0.5 m, a workspace of about 1 m, two 560 × 480 cameras 2.5 m away with a
    /// disparity of 50° (section III-A), 0.5-pixel quantisation (section III-B).
    fn default() -> Self {
        let centre = Vector3::new(0.6, 0.0, 0.7);
        let camera = |angle: f64| {
            let p = centre + Vector3::new(2.5 * angle.cos(), 2.5 * angle.sin(), 0.5);
            PinholeCamera::look_at(p, centre, 750.0)
        };
        let half = 25f64.to_radians();
        ToyWorld {
            links: [0.5, 0.5],
            shoulder_height: 0.6,
            cameras: [camera(half), camera(-half)],
            theta_min: [-0.7, 0.1, -2.0],
            theta_max: [0.7, 1.0, -0.6],
            quantum_px: 0.5,
        }
    }
}

/// Errors of one simulated trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialErrors {
    /// Cartesian distance (m) of the end point from the target after the coarse move (16).
    pub coarse_m: f64,
    /// The same after the first fine move (18).
    pub fine_m: f64,
    /// The learning step's outcome, when the trial learned.
    pub outcome: Option<LearnOutcome>,
}

impl ToyWorld {
    /// Forward kinematics: end point (m) for joint angles `(yaw, shoulder, elbow)` (rad).
    pub fn position(&self, theta: &Vector3<f64>) -> Vector3<f64> {
        let [l1, l2] = self.links;
        let (yaw, shoulder, elbow) = (theta.x, theta.y, theta.z);
        let reach = l1 * shoulder.cos() + l2 * (shoulder + elbow).cos();
        let height = self.shoulder_height + l1 * shoulder.sin() + l2 * (shoulder + elbow).sin();
        Vector3::new(reach * yaw.cos(), reach * yaw.sin(), height)
    }

    /// What the cameras report for the end point at joint angles `theta`: the 4-D image
    /// coordinates, quantised to `quantum_px`.
    pub fn observe(&self, theta: &Vector3<f64>) -> Vector4<f64> {
        let p = self.position(theta);
        let [a, b] = self.cameras[0].project(&p);
        let [c, d] = self.cameras[1].project(&p);
        let q = |x: f64| {
            if self.quantum_px > 0.0 {
                (x / self.quantum_px).round() * self.quantum_px
            } else {
                x
            }
        };
        Vector4::new(q(a), q(b), q(c), q(d))
    }

    /// Joint angles drawn uniformly from the target box.
    pub fn random_angles<R: Rng + ?Sized>(&self, rng: &mut R) -> Vector3<f64> {
        Vector3::from_fn(|i, _| {
            self.theta_min[i] + (self.theta_max[i] - self.theta_min[i]) * rng.random::<f64>()
        })
    }

    /// Initial ranges for a learner of this world: `w` in the images, `θ` in the target box.
    pub fn init_ranges(&self) -> InitRanges {
        InitRanges {
            output_min: Some(self.theta_min),
            output_max: Some(self.theta_max),
            ..InitRanges::default()
        }
    }

    /// One "split brain" trial (section III-C) toward the target at joint angles `target`:
    /// the cameras see `u_target`; coarse move, observe `v0`, one fine move, observe `v1`, and
    /// when `learn` is set, the learning step.
    pub fn trial(
        &self,
        learner: &mut dyn Learner,
        recall: &mut Recall,
        target: &Vector3<f64>,
        learn: bool,
    ) -> Result<TrialErrors, LearnError> {
        let goal = self.position(target);
        let u_target = self.observe(target);
        learner.recall_into(&u_target, recall)?;
        let theta0 = learner.coarse(recall);
        let v0 = self.observe(&theta0);
        let theta1 = learner.fine(recall, &theta0, &v0)?;
        let v1 = self.observe(&theta1);
        let outcome = if learn {
            let trial = TrialData {
                theta0,
                v0,
                theta1,
                v1,
            };
            Some(learner.learn(recall, &trial)?)
        } else {
            None
        };
        Ok(TrialErrors {
            coarse_m: (self.position(&theta0) - goal).norm(),
            fine_m: (self.position(&theta1) - goal).norm(),
            outcome,
        })
    }
}
