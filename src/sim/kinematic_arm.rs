//! The kinematic arm: a fast [`Rig`] whose moves reach the commanded angles exactly and
//! instantaneously in wall time (their simulated duration is the trajectory's).

use crate::rig::{MoveReport, Rig, RigError, RigState, verify_fresh};
use crate::robot::{ArmModel, GeometryChange, Joints, LinkPoses, MotionLimits, Segment};
use crate::safety::{CheckedMotion, SafetyChecker};
use nalgebra::Point3;

/// The kinematic arm: the commanded angles are reached exactly. The watchdog still runs on
/// every 20 ms setpoint of the move ([`SafetyChecker::watch_move`]: the zone test skipped
/// where it provably passes, the same stops as testing each setpoint).
pub struct KinematicArm {
    model: ArmModel,
    safety: SafetyChecker,
    limits: MotionLimits,
    q: Joints,
    /// The model's link poses at `q`, once computed: cleared whenever `q` or the model
    /// changes, so the observation and the lamp's truth after a move share one forward
    /// kinematics (the same values as computing them anew).
    poses: Option<LinkPoses>,
    lamp: bool,
    elapsed: f64,
}

impl KinematicArm {
    pub fn new(
        model: ArmModel,
        safety: SafetyChecker,
        limits: MotionLimits,
        start: Joints,
    ) -> Result<Self, RigError> {
        model.check_limits(&start).map_err(|e| {
            RigError::Rejected(crate::safety::Rejection::joint_limit(e.to_string(), 0.0))
        })?;
        Ok(KinematicArm {
            model,
            safety,
            limits,
            q: start,
            poses: None,
            lamp: true,
            elapsed: 0.0,
        })
    }
}

impl KinematicArm {
    /// The link poses at the current angles (computed at most once per pose).
    fn posed(&mut self) -> &LinkPoses {
        let (model, q) = (&self.model, &self.q);
        self.poses.get_or_insert_with(|| model.link_poses(q))
    }
}

impl Rig for KinematicArm {
    fn name(&self) -> &'static str {
        "kinematic"
    }
    fn model(&self) -> &ArmModel {
        &self.model
    }
    fn motion_limits(&self) -> MotionLimits {
        self.limits
    }
    fn safety(&self) -> &SafetyChecker {
        &self.safety
    }
    fn encoders(&mut self) -> Result<Joints, RigError> {
        Ok(self.q)
    }
    fn execute(&mut self, motion: &CheckedMotion) -> Result<MoveReport, RigError> {
        verify_fresh(&self.model, &self.q, motion)?;
        self.poses = None;
        let tr = motion.trajectory();
        let cycles = tr.cycles();
        // The watchdog at every setpoint k = 1..=cycles, the zones tested only where they
        // could stop the arm (same answer: `SafetyChecker::watch_move`).
        if let Err((k, v)) = self.safety.watch_move(&self.model, tr) {
            // Hold at the last safe setpoint.
            self.q = tr.setpoint(k - 1);
            self.elapsed += (k as f64) * crate::robot::trajectory::CONTROL_CYCLE;
            return Err(RigError::Watchdog(Box::new(v)));
        }
        self.q = tr.to;
        self.elapsed += tr.duration();
        Ok(MoveReport {
            joints: self.q,
            duration: tr.duration(),
            cycles,
        })
    }
    fn link_poses(&mut self) -> Result<LinkPoses, RigError> {
        Ok(*self.posed())
    }
    /// [`ArmModel::lamp_position`] at the current angles, from the poses at hand.
    fn lamp_truth(&mut self) -> Result<Point3<f64>, RigError> {
        Ok(ArmModel::lamp_of(self.posed()))
    }
    fn set_lamp(&mut self, on: bool) -> Result<(), RigError> {
        self.lamp = on;
        Ok(())
    }
    fn lamp_on(&self) -> bool {
        self.lamp
    }
    fn change_segment(&mut self, segment: Segment, delta: f64) -> Result<GeometryChange, RigError> {
        self.poses = None;
        Ok(self.model.change_segment(segment, delta)?)
    }
    fn elapsed(&self) -> f64 {
        self.elapsed
    }
    /// The joint angles, the lamp and the time in moves: all there is (exact).
    fn save_state(&self) -> Option<RigState> {
        let mut s = RigState::new(self.name(), self.lamp);
        s.put("q", self.q.as_slice());
        s.put("elapsed", &[self.elapsed]);
        Some(s)
    }
    fn restore_state(&mut self, state: &RigState) -> Result<(), RigError> {
        state.expect_rig(self.name())?;
        let q = Joints::from_column_slice(&state.get("q", 3)?);
        let elapsed = state.get("elapsed", 1)?[0];
        self.q = q;
        self.poses = None;
        self.elapsed = elapsed;
        self.lamp = state.lamp;
        Ok(())
    }
}
