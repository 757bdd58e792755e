//! The arm's collision geometry: primitives attached to links, as read from the URDF (and added
//! by segment elongations).

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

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
    /// Index into [`LINK_NAMES`](super::LINK_NAMES).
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
