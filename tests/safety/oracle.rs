//! An independent oracle for the safety tests: the zones and link shapes straight from parry3d.

use parry3d::math::{Pose, Vector};
use parry3d::shape::{Cuboid, SharedShape};
use visuomotor::robot::{ArmModel, Joints, LINK_NAMES, LinkShape};
use visuomotor::safety::SafetyChecker;

/// A zone as the oracle keeps it: name, pose, box, and its lower and upper corners.
type OracleZone = (String, Pose, Cuboid, [f64; 3], [f64; 3]);

/// An independent oracle: every non-exempt shape as the model's own parry shape
/// (`Primitive::to_parry`), tested with `intersection_test` against the zone boxes.
pub struct Oracle {
    zones: Vec<OracleZone>,
    shapes: Vec<(LinkShape, SharedShape)>,
}

impl Oracle {
    pub fn new(model: &ArmModel, checker: &SafetyChecker) -> Self {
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
    pub fn hit(&self, model: &ArmModel, q: &Joints) -> Option<(String, String)> {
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
    pub fn pair_distance(&self, model: &ArmModel, q: &Joints, link: &str, zone: &str) -> f64 {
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
    pub fn hit_along(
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
