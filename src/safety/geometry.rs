//! Geometry of the check: the zones as parry3d boxes ([`ZoneShape`]), a link's collision
//! primitive as a parry3d shape ([`ParryPrimitive`]), one checked shape of the current model
//! ([`Prepared`]), and the lever arms that bound how far any point of a shape moves when the
//! joints turn ([`lever_arms`]).

use super::BoxZone;
use crate::robot::{ArmModel, LinkShape, Primitive};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d::math::{Pose, Vector};
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};

/// A zone prepared for queries.
#[derive(Debug, Clone)]
pub(super) struct ZoneShape {
    pub(super) name: String,
    pub(super) min: Vector3<f64>,
    pub(super) max: Vector3<f64>,
    pub(super) pose: Pose,
    pub(super) cuboid: Cuboid,
}

impl ZoneShape {
    pub(super) fn new(b: &BoxZone) -> Self {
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
    pub(super) fn point_distance(&self, p: &Vector3<f64>) -> f64 {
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
pub(super) enum ParryPrimitive {
    Cuboid(Cuboid),
    Cylinder(Cylinder),
    Capsule(Capsule),
    Ball(Ball),
}

impl ParryPrimitive {
    /// Same shapes as [`Primitive::to_parry`] (to be placed at [`LinkShape::parry_local_pose`]).
    pub(super) fn new(p: &Primitive) -> Self {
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

    pub(super) fn shape(&self) -> &dyn Shape {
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
pub(super) struct Prepared {
    /// Index into `model.shapes()`.
    pub(super) index: usize,
    pub(super) link: usize,
    pub(super) local: Isometry3<f64>,
    pub(super) radius: f64,
    pub(super) lever: [f64; 3],
    pub(super) parry: ParryPrimitive,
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

/// A pose in parry3d's single precision.
pub(super) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    iso.cast::<f32>().into()
}
