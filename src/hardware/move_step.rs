//! One step of a move, per fresh feedback: the safety watchdog on the encoders, the next
//! setpoint of the trajectory, the settle test once all setpoints are applied.
//!
//! A setpoint the controller did not apply (its command was lost or late) is sent again rather
//! than skipped, so a lossy link slows a move down but never makes the setpoints jump.

use super::control::{Answer, ControlTask};
use super::error::LinkError;
use super::protocol::{Mode, tick_delta};
use super::reading::Reading;
use super::shared::{Job, MoveJob};
use super::stats::LinkStats;
use crate::rig::{MoveReport, RigError};
use crate::robot::Joints;

impl ControlTask {
    /// Advance a move by one feedback: watchdog, next setpoint, settle test.
    pub(super) fn step_move(
        &self,
        mut m: MoveJob,
        r: &Reading,
        stats: &mut LinkStats,
    ) -> (Job, Answer) {
        let scale = &self.info.scale;
        let limits = &self.info.limits_counts;
        // Holding where the arm is: the measured position clamped into the controller's limits
        // (an arm at rest one count beyond a limit must not be commanded beyond it).
        let hold_here = |q: &Joints| {
            scale.to_counts(q).map_or((Mode::Hold, [0; 3]), |c| {
                (
                    Mode::Setpoint,
                    std::array::from_fn(|k| c[k].clamp(limits[k][0], limits[k][1])),
                )
            })
        };
        let start = *m.start_tick.get_or_insert(r.tick);
        if let Some((idx, t)) = m.in_flight {
            if r.applied_tick == t {
                m.applied = idx;
            } else {
                stats.resent += 1;
            }
        }
        if let Err(v) = self.safety.watch(&self.model, &r.joints) {
            return (
                Job::Done(Err(RigError::Watchdog(Box::new(v)))),
                hold_here(&r.joints),
            );
        }
        let idx = if m.applied < m.n {
            m.applied + 1
        } else if let Some(done) = self.settle(&mut m, r, start) {
            return done;
        } else {
            m.n
        };
        m.prev = Some((r.tick, r.joints));
        let q = m
            .traj
            .at(idx as f64 * self.info.cycle * self.config.speed_scale);
        let Some(counts) = scale.to_counts(&q).and_then(|c| clamp_near(c, limits)) else {
            return (
                Job::Done(Err(LinkError::LimitViolation {
                    joint: 0,
                    reason: format!("setpoint {q:?} rad outside the controller's limits"),
                }
                .into())),
                (Mode::Hold, [0; 3]),
            );
        };
        m.in_flight = Some((idx, r.tick));
        (Job::Move(m), (Mode::Setpoint, counts))
    }

    /// All setpoints applied: the move is done when the arm is close to the target and still,
    /// failed when it has not settled within the settle timeout; `None` while it settles.
    fn settle(&self, m: &mut MoveJob, r: &Reading, start: u32) -> Option<(Job, Answer)> {
        let err = (r.joints - m.traj.to).amax();
        let speed = m.prev.map_or(f64::INFINITY, |(t, q)| {
            (r.joints - q).amax() / (tick_delta(t, r.tick).max(1) as f64 * self.info.cycle)
        });
        if err < self.config.settle_tolerance && speed < self.config.settle_speed {
            let ticks = tick_delta(start, r.tick).max(0) as usize;
            let report = MoveReport {
                joints: r.joints,
                duration: ticks as f64 * self.info.cycle,
                cycles: ticks,
            };
            return Some((Job::Done(Ok(report)), (Mode::Hold, [0; 3])));
        }
        m.settle_ticks += 1;
        if m.settle_ticks as f64 * self.info.cycle > self.config.settle_timeout {
            return Some((
                Job::Done(Err(RigError::Timeout {
                    timeout_s: self.config.settle_timeout,
                    error_rad: err,
                    speed_rad_s: speed,
                })),
                (Mode::Hold, [0; 3]),
            ));
        }
        None
    }
}

/// Counts within [`LIMIT_SLACK`] counts of the limits, clamped into them; `None` if further
/// out. A move from an arm at rest one count beyond a limit starts with setpoints a count beyond
/// it; the controller would refuse them (fault 4), so they are clamped. Anything further out is
/// an error of the plan, not of rounding.
fn clamp_near(c: [i32; 3], limits: &[[i32; 2]; 3]) -> Option<[i32; 3]> {
    let mut out = c;
    for k in 0..3 {
        let [lo, hi] = limits[k];
        if c[k] < lo.saturating_sub(LIMIT_SLACK) || c[k] > hi.saturating_add(LIMIT_SLACK) {
            return None;
        }
        out[k] = c[k].clamp(lo, hi);
    }
    Some(out)
}

/// Counts beyond a limit that a setpoint is clamped from rather than refused.
const LIMIT_SLACK: i32 = 2;

#[cfg(test)]
mod tests {
    use super::clamp_near;

    #[test]
    fn setpoints_just_beyond_a_limit_are_clamped_further_ones_refused() {
        let limits = [[-100, 100], [-50, 50], [0, 10]];
        assert_eq!(clamp_near([101, 0, 5], &limits), Some([100, 0, 5]));
        assert_eq!(clamp_near([0, -52, 12], &limits), Some([0, -50, 10]));
        assert_eq!(clamp_near([103, 0, 5], &limits), None);
        assert_eq!(clamp_near([0, 0, -3], &limits), None);
        assert_eq!(clamp_near([7, 8, 9], &limits), Some([7, 8, 9]));
    }
}
