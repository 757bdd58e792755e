//! The workspace of section III-C: the sphere segment where set-target mode puts the lamp.

use super::WorkspaceConfig;
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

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
