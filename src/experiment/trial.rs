//! One trial of the split-brain loop (section III-C): set-target mode, the coarse move, the fine
//! moves and the learning step, measured against the rig's truth (section III-D).

use super::observe::observe;
use super::output::{Executed, MovePose, Stage, TrialRecord, TrialStatus};
use super::policy::{FirstLook, Next, Policy, Truth};
use super::rest::go_to_rest;
use crate::camera::StereoCameras;
use crate::learn::TrialData;
use crate::rig::{Rig, RigError, move_to};
use crate::robot::Joints;
use crate::safety::{CheckedMotion, RejectionKind, TargetSampler};
use crate::scenario::{OnRejected, Scenario};
use nalgebra::{Point3, Vector3, Vector4};
use rand_chacha::ChaCha8Rng;

/// A failed trial: its status (the record holds the detail and what was measured before).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub(super) struct Failed(pub TrialStatus);

/// The status of a failed move of `stage`, from the kind of the rig's error.
fn rig_status(stage: Stage, e: &RigError) -> TrialStatus {
    match e {
        RigError::Rejected(r) => TrialStatus::Rejected {
            stage,
            zone: r.zone.clone(),
        },
        RigError::Timeout { .. } => TrialStatus::Timeout(stage),
        RigError::Watchdog(_) => TrialStatus::Watchdog(stage),
        _ => TrialStatus::Fault(stage),
    }
}

/// The rig failed at `stage`: the error's text as the detail, the status from its kind.
fn rig_failure(stage: Stage, e: &RigError, rec: &mut TrialRecord) -> Failed {
    rec.detail = e.to_string();
    Failed(rig_status(stage, e))
}

/// What a failure of a policy or of an observation leaves: its text as the detail, `status`.
fn with_detail(status: TrialStatus, e: impl std::fmt::Display, rec: &mut TrialRecord) -> Failed {
    rec.detail = e.to_string();
    Failed(status)
}

/// Everything one trial works with, borrowed from the run.
pub(super) struct TrialContext<'a> {
    pub rig: &'a mut dyn Rig,
    /// The cameras, with this trial's disturbances.
    pub cams: &'a StereoCameras,
    pub sampler: &'a mut TargetSampler,
    /// The cameras' random stream (sensor noise).
    pub cam_rng: &'a mut ChaCha8Rng,
    pub policy: &'a mut dyn Policy,
    pub scn: &'a Scenario,
    pub rest: &'a Joints,
    /// This trial's encoder offset (encoder drift).
    pub offset: &'a Vector3<f64>,
    /// A target pose given in advance (the held-out evaluation's, drawn safe from the rest
    /// pose), instead of a draw of `sampler`, which is then not used.
    pub fixed_target: Option<Joints>,
}

impl TrialContext<'_> {
    /// One trial; `Err` for a failed one (the record holds what was measured before).
    pub(super) fn run(&mut self, rec: &mut TrialRecord) -> Result<(), Failed> {
        let (p_target, u_target) = self.set_target(rec)?;
        // Retrieve mode: only u_target crosses over (and, for a policy that asks, where the
        // lamp is seen before the first move).
        let look = self.first_look(rec)?;
        let (theta0, v0) = self.coarse_move(&u_target, look.as_ref(), p_target, rec)?;
        match self.fine_moves(theta0, v0, p_target, rec)? {
            Some((theta1, v1)) => self.learning_step(
                &TrialData {
                    theta0,
                    v0,
                    theta1,
                    v1,
                },
                rec,
            ),
            // The policy ended the moves before fine move 1: nothing to learn from.
            None => {
                rec.status = TrialStatus::Ok;
                Ok(())
            }
        }
    }

    /// Where the cameras see the lamp before the first move, for a policy that asks: the arm
    /// where it is (the rest pose with `return_to_rest`), its joints in command units.
    fn first_look(&mut self, rec: &mut TrialRecord) -> Result<Option<FirstLook>, Failed> {
        if !self.policy.wants_first_look() {
            return Ok(None);
        }
        let here = self
            .rig
            .encoders()
            .map_err(|e| rig_failure(Stage::Rest, &e, rec))?;
        let v = observe(self.rig, self.cams, self.cam_rng).ok();
        Ok(Some(FirstLook {
            joints: here + self.offset,
            v,
        }))
    }

    /// Set-target mode: the arm at a random target pose, the lamp's true position there and
    /// what the cameras see of it, `u_target`; then back to rest if the scenario says so.
    pub(super) fn set_target(
        &mut self,
        rec: &mut TrialRecord,
    ) -> Result<(Point3<f64>, Vector4<f64>), Failed> {
        let motion = self.target_motion(rec)?;
        let at_target = self
            .rig
            .execute(&motion)
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        let p_target = self
            .rig
            .lamp_truth()
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        rec.target = Some(p_target);
        rec.moves.push(MovePose {
            stage: Stage::Target,
            joints: at_target.joints,
            lamp: p_target,
        });
        let u_target = observe(self.rig, self.cams, self.cam_rng)
            .map_err(|e| with_detail(TrialStatus::TargetNotSeen, e, rec))?;
        rec.u_target = Some(u_target);
        if self.scn.return_to_rest {
            go_to_rest(self.rig, self.rest).map_err(|e| rig_failure(Stage::Rest, &e, rec))?;
        }
        Ok((p_target, u_target))
    }

    /// The checked motion to a new target pose. The target pose is drawn independently of where
    /// the arm is, so the learner and the oracle see the same targets. If the straight
    /// joint-space path from where the last trial ended to the target is unsafe (e.g. the arm
    /// ended just above the table), the arm first goes back to its rest pose; targets whose path
    /// from the rest pose is unsafe too are drawn again.
    fn target_motion(&mut self, rec: &mut TrialRecord) -> Result<CheckedMotion, Failed> {
        if let Some(q) = self.fixed_target {
            return self.fixed_target_motion(&q, rec);
        }
        let mut target_q = self.draw_target(rec)?;
        let limits = self.rig.motion_limits();
        let here = self
            .rig
            .encoders()
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        // The accepted check is the motion that is executed: each path is checked once.
        if let Ok(m) = self
            .rig
            .safety()
            .check(self.rig.model(), &here, &target_q, &limits)
        {
            return Ok(m);
        }
        go_to_rest(self.rig, self.rest).map_err(|e| rig_failure(Stage::Rest, &e, rec))?;
        let here = self
            .rig
            .encoders()
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        let mut redraws = 0;
        loop {
            if let Ok(m) = self
                .rig
                .safety()
                .check(self.rig.model(), &here, &target_q, &limits)
            {
                return Ok(m);
            }
            redraws += 1;
            if redraws > 1000 {
                rec.detail = "no target with a safe path from the rest pose in 1000 draws".into();
                return Err(Failed(TrialStatus::SamplerFailed));
            }
            target_q = self.draw_target(rec)?;
        }
    }

    /// The checked motion to a target pose given in advance: from where the arm is, or else
    /// from the rest pose (the evaluation's targets are drawn safe from there).
    fn fixed_target_motion(
        &mut self,
        target_q: &Joints,
        rec: &mut TrialRecord,
    ) -> Result<CheckedMotion, Failed> {
        let limits = self.rig.motion_limits();
        let here = self
            .rig
            .encoders()
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        if let Ok(m) = self
            .rig
            .safety()
            .check(self.rig.model(), &here, target_q, &limits)
        {
            return Ok(m);
        }
        go_to_rest(self.rig, self.rest).map_err(|e| rig_failure(Stage::Rest, &e, rec))?;
        let here = self
            .rig
            .encoders()
            .map_err(|e| rig_failure(Stage::Target, &e, rec))?;
        self.rig
            .safety()
            .check(self.rig.model(), &here, target_q, &limits)
            .map_err(|r| rig_failure(Stage::Target, &RigError::Rejected(r), rec))
    }

    /// One draw of the target sampler.
    fn draw_target(&mut self, rec: &mut TrialRecord) -> Result<Joints, Failed> {
        self.sampler
            .sample(self.rig.model(), self.rig.safety())
            .map_err(|e| with_detail(TrialStatus::SamplerFailed, e, rec))
    }

    /// Command `q` (encoder units): it puts the arm at `q - offset` (encoder drift).
    fn command(
        &mut self,
        q: &Joints,
        stage: Stage,
        rec: &mut TrialRecord,
    ) -> Result<Joints, Failed> {
        move_to(self.rig, &(q - self.offset))
            .map(|r| r.joints)
            .map_err(|e| rig_failure(stage, &e, rec))
    }

    /// Command `q` for a move the learning step uses (the coarse move, fine move 1): as
    /// [`command`](Self::command) with `on_rejected = "skip"`; with `"nearest_safe"`, a refused
    /// command is replaced by the nearest one the checker accepts (clamped into the joint
    /// limits; a path into a zone stopped at its last safe point). Returns where the arm went
    /// and the command executed (encoder units), which the learning step then uses.
    fn command_for_learning(
        &mut self,
        q: &Joints,
        stage: Stage,
        rec: &mut TrialRecord,
    ) -> Result<(Joints, Joints), Failed> {
        if self.scn.learner.on_rejected == OnRejected::Skip {
            return Ok((self.command(q, stage, rec)?, *q));
        }
        let (motion, how) = self
            .nearest_safe(&(q - self.offset))
            .map_err(|e| rig_failure(stage, &e, rec))?;
        let executed = motion.trajectory().to + self.offset;
        let joints = self
            .rig
            .execute(&motion)
            .map(|r| r.joints)
            .map_err(|e| rig_failure(stage, &e, rec))?;
        if rec.executed == Executed::AsCommanded {
            rec.executed = how;
        }
        Ok((joints, executed))
    }

    /// The checked motion to the nearest pose to `target` (arm units) that the safety checker
    /// accepts from where the arm is: `target` clamped into the joint limits, then, while the
    /// straight path enters a zone, cut back to just before the point where it does (the path
    /// is a prefix of the refused one, so it is safe up to there). The original refusal when
    /// nothing of the path is safe or the command is not a number.
    fn nearest_safe(&mut self, target: &Joints) -> Result<(CheckedMotion, Executed), RigError> {
        /// Path fraction given up before the point where a path enters a zone.
        const BACK_OFF: f64 = 0.02;
        let from = self.rig.encoders()?;
        let rig = &*self.rig;
        let (model, limits) = (rig.model(), rig.motion_limits());
        let mut how = Executed::AsCommanded;
        let mut to = *target;
        if to.iter().all(|x| x.is_finite()) {
            for (k, (lo, hi)) in model.joint_limits().into_iter().enumerate() {
                if to[k] < lo || to[k] > hi {
                    to[k] = to[k].clamp(lo, hi);
                    how = Executed::Clamped;
                }
            }
        }
        let mut refused = None;
        for _ in 0..20 {
            match rig.safety().check(model, &from, &to, &limits) {
                Ok(m) => return Ok((m, how)),
                Err(r) if r.kind == RejectionKind::Zone && r.at_fraction > BACK_OFF => {
                    to = from + (to - from) * (r.at_fraction - BACK_OFF);
                    how = Executed::StoppedShort;
                    refused.get_or_insert(r);
                }
                Err(r) => return Err(RigError::Rejected(refused.unwrap_or(r))),
            }
        }
        Err(RigError::Rejected(refused.expect("a zone refusal")))
    }

    /// The coarse move `θ0` (16) for `u_target`, its error and where the cameras see the lamp
    /// after it, `v0`.
    fn coarse_move(
        &mut self,
        u_target: &Vector4<f64>,
        look: Option<&FirstLook>,
        p_target: Point3<f64>,
        rec: &mut TrialRecord,
    ) -> Result<(Joints, Vector4<f64>), Failed> {
        let theta0 = {
            let truth = Truth::new(&*self.rig, self.cams);
            self.policy.coarse(u_target, look, &truth)
        }
        .map_err(|e| with_detail(TrialStatus::CoarseOutputInvalid, e, rec))?;
        let (joints, theta0) = self.command_for_learning(&theta0, Stage::Coarse, rec)?;
        let lamp = self
            .rig
            .lamp_truth()
            .map_err(|e| rig_failure(Stage::Coarse, &e, rec))?;
        rec.moves.push(MovePose {
            stage: Stage::Coarse,
            joints,
            lamp,
        });
        rec.coarse_mm = Some((lamp - p_target).norm() * 1e3);
        let v0 = observe(self.rig, self.cams, self.cam_rng)
            .map_err(|e| with_detail(TrialStatus::CoarseNotSeen, e, rec))?;
        Ok((theta0, v0))
    }

    /// The fine moves (18) and their errors; the first one's command and observation `(θ1, v1)`
    /// for the learning step (`None` if the policy ended the moves before it). Later fine moves
    /// are for measurement only: when one fails, the trial still learns (the reason goes into
    /// the note).
    fn fine_moves(
        &mut self,
        theta0: Joints,
        v0: Vector4<f64>,
        p_target: Point3<f64>,
        rec: &mut TrialRecord,
    ) -> Result<Option<(Joints, Vector4<f64>)>, Failed> {
        let mut theta_prev = theta0;
        let mut v_prev = v0;
        let mut first: Option<(Joints, Vector4<f64>)> = None;
        for n in 1..=self.scn.fine_moves {
            let next = {
                let truth = Truth::new(&*self.rig, self.cams);
                self.policy.fine(n, &theta_prev, &v_prev, &truth)
            }
            .map_err(|e| with_detail(TrialStatus::FineOutputInvalid, e, rec))?;
            let mut theta_n = match next {
                Next::Move(q) => q,
                Next::Stop(reason) => {
                    rec.note = Some("stopped_early".into());
                    rec.detail = reason;
                    break;
                }
            };
            let stage = Stage::Fine(n);
            let moved = if first.is_none() {
                // Fine move 1 is learned from: with "nearest_safe", what was executed.
                self.command_for_learning(&theta_n, stage, rec)
                    .map(|(joints, executed)| {
                        theta_n = executed;
                        joints
                    })
            } else {
                self.command(&theta_n, stage, rec)
            };
            let joints = match moved {
                Ok(joints) => joints,
                Err(s) if first.is_none() => return Err(s),
                Err(s) => {
                    // Later fine moves are for measurement only; the trial still learns.
                    rec.note = Some(s.0.to_string());
                    break;
                }
            };
            let lamp = self
                .rig
                .lamp_truth()
                .map_err(|e| rig_failure(stage, &e, rec))?;
            rec.moves.push(MovePose {
                stage,
                joints,
                lamp,
            });
            rec.fine_mm[n - 1] = Some((lamp - p_target).norm() * 1e3);
            let v_n = match observe(self.rig, self.cams, self.cam_rng) {
                Ok(v) => v,
                Err(e) if first.is_some() => {
                    rec.note = Some(format!("{stage}_not_seen"));
                    rec.detail = e.to_string();
                    break;
                }
                Err(e) => return Err(with_detail(TrialStatus::Fine1NotSeen, e, rec)),
            };
            if first.is_none() {
                first = Some((theta_n, v_n));
            }
            theta_prev = theta_n;
            v_prev = v_n;
            if n == self.scn.fine_moves {
                // Every move made and seen: the policy gets the last look.
                self.policy.last_look(&theta_prev, &v_prev);
            }
        }
        Ok(first)
    }

    /// The learning step (3)-(10) / (12)-(14) with the trial's data.
    fn learning_step(&mut self, trial: &TrialData, rec: &mut TrialRecord) -> Result<(), Failed> {
        let outcome = self
            .policy
            .learn(trial)
            .map_err(|e| with_detail(TrialStatus::LearnFailed, e, rec))?;
        if let Some(o) = outcome {
            rec.learned = true;
            rec.dv_px = o.dv_px;
            rec.jacobian_skipped = o.jacobian_skipped;
        }
        rec.status = TrialStatus::Ok;
        Ok(())
    }
}
