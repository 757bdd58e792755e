//! The continuous motion check (see the module documentation): conservative advancement along
//! the straight joint-space path `q(s) = from + s (to - from)` that the setpoint generator
//! follows, with exact parry3d distances where a shape comes near a zone.

use super::geometry::{Prepared, ZoneShape};
use super::{CheckedMotion, PathReport, Rejection, RejectionKind, SafetyChecker};
use crate::robot::trajectory::Trajectory;
use crate::robot::{ArmModel, Joints, LINK_NAMES, MotionLimits};

impl SafetyChecker {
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
            .map_err(|reason| Rejection::joint_limit(reason, 1.0))?;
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

    /// Check one pose (joint limits and zones with the clearance), e.g. a sampled target.
    pub fn check_pose(&self, model: &ArmModel, q: &Joints) -> Result<(), Rejection> {
        self.check_path(model, q, q).map(|_| ())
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
}
