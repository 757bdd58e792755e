//! One tick of the controller: apply the command that answered the previous feedback (or hold),
//! run the command watchdog, advance the arm one 20 ms control cycle and build the next
//! feedback frame; and the controller's own checks of a command (joint limits, step limit).

use super::controller::Emulator;
use super::misbehave::Misbehaviour as M;
use super::status::TickRecord;
use crate::hardware::protocol::{
    self, Command, FaultCode, Feedback, Frame, Mode, Status, next_tick,
};
use crate::robot::{Joints, LAMP_LINK};
use std::net::SocketAddr;
use std::time::Instant;

impl Emulator {
    /// One tick: apply the command (or hold), run the watchdog, advance the arm one control
    /// cycle; returns the feedback to send and where.
    pub(super) fn step(&mut self, now: Instant) -> Option<(Vec<u8>, SocketAddr)> {
        let cmd = self.pending.take();
        let late = std::mem::take(&mut self.late_seen);
        if let Some(s) = &self.session {
            let t = now.duration_since(s.started).as_secs_f64();
            if self.config.faults.estop_at.is_some_and(|at| t >= at) {
                self.press_estop();
            }
        }
        let holding = self.take_command(cmd, late);
        let travel =
            (self.scale.to_rad(&self.setpoint) - self.scale.to_rad(&self.start_setpoint)).amax();
        self.counts.max_setpoint_travel = self.counts.max_setpoint_travel.max(travel);
        let setpoint = self.scale.to_rad(&self.setpoint);
        self.arm.cycle(&setpoint);
        self.tick = next_tick(self.tick);

        let (q, _) = self.arm.state();
        let mut status = self.status_bits(holding);
        let lamp_um = if self.config.report_lamp_position {
            protocol::to_micrometres(&self.arm.link_position(LAMP_LINK))
        } else {
            None
        };
        status.set(Status::LAMP_POSITION, lamp_um.is_some());
        self.last_status = status;
        self.last_record = Some(TickRecord {
            tick: self.tick,
            command: cmd.map(|c| c.mode),
            setpoint,
            joints: q,
            status,
            fault: self.fault,
        });
        self.feedback(now, &q, lamp_um, status)
    }

    /// Apply this tick's command, or count it lost (the watchdog: `max_lost_cycles` lost in a
    /// row latch a fault, once the first command armed it). Returns whether the tick holds.
    fn take_command(&mut self, cmd: Option<Command>, late: bool) -> bool {
        let armed = self.session.as_ref().is_some_and(|s| s.armed);
        let Some(c) = cmd else {
            if armed {
                self.counts.lost_total += 1;
                self.counts.consecutive_lost = self.counts.consecutive_lost.saturating_add(1);
                if late {
                    self.counts.late_total = self.counts.late_total.saturating_add(1);
                }
                if self.counts.consecutive_lost >= self.config.max_lost_cycles
                    && (self.fault == FaultCode::None || self.mis(M::Relatch))
                    && !self.mis(M::NoLatchOnSilence)
                {
                    self.latch(
                        if late && !self.mis(M::LostForLate) {
                            FaultCode::CommandsLate
                        } else {
                            FaultCode::CommandsLost
                        },
                        0,
                    );
                }
            }
            return true;
        };
        // A command in time feeds the watchdog and switches the lamp even when it is refused;
        // only a command carried out moves `applied_tick`, so that the host sees a refusal
        // (issue 18, point 2).
        self.counts.consecutive_lost = 0;
        self.lamp = c.lamp;
        if self.apply(&c) || self.mis(M::AppliedTickWhileFaulted) {
            self.applied_tick = c.tick;
            self.counts.commands_applied += 1;
        } else {
            self.counts.refused_commands += 1;
        }
        false
    }

    /// The status word after this tick, but for the lamp position bit.
    fn status_bits(&self, holding: bool) -> Status {
        let mut status = Status(Status::POWER);
        status.set(Status::BRAKES, self.estop);
        status.set(Status::ESTOP, self.estop);
        status.set(Status::FAULT, self.fault != FaultCode::None);
        status.set(Status::HOLDING, holding || self.fault != FaultCode::None);
        status.set(Status::LAMP, self.lamp);
        status.set(
            Status::ARMED,
            self.session.as_ref().is_some_and(|s| s.armed),
        );
        status
    }

    /// The feedback frame of this tick for the session's host (none without a session); from
    /// `freeze_feedback_at` on, the first frozen frame again and again.
    fn feedback(
        &mut self,
        now: Instant,
        q: &Joints,
        lamp_um: Option<[i32; 3]>,
        status: Status,
    ) -> Option<(Vec<u8>, SocketAddr)> {
        let s = self.session.as_ref()?;
        let (host, id) = (s.host, s.id);
        let frozen = self
            .config
            .faults
            .freeze_feedback_at
            .is_some_and(|at| now.duration_since(s.started).as_secs_f64() >= at);
        let encoders = self.scale.to_counts(q).unwrap_or(self.setpoint);
        let fb = Frame::Feedback(Feedback {
            session: id,
            tick: self.tick,
            encoders,
            setpoint: self.setpoint,
            lamp_um: lamp_um.unwrap_or([0; 3]),
            status,
            fault: self.fault,
            fault_joint: self.fault_joint,
            applied_tick: self.applied_tick,
            lost_total: self.counts.lost_total,
            consecutive_lost: self.counts.consecutive_lost,
            late_total: self.counts.late_total,
        });
        let bytes = if frozen {
            self.frozen.get_or_insert_with(|| fb.encode()).clone()
        } else {
            fb.encode()
        };
        Some((bytes, host))
    }

    /// Apply a valid, timely command, in the order of the fault precedence
    /// (`docs/protocol.md`): a reset (refused while the e-stop is pressed); anything else is
    /// ignored while a fault is latched; a stop latches fault 6; a setpoint beyond a joint limit
    /// latches fault 4, then one beyond the step limit fault 5, each naming the first joint.
    /// Returns whether the command was carried out (false: refused or ignored).
    fn apply(&mut self, c: &Command) -> bool {
        match c.mode {
            Mode::Reset => {
                if self.estop {
                    return false;
                }
                self.fault = FaultCode::None;
                self.fault_joint = 0;
                self.hold_here();
                true
            }
            _ if self.fault != FaultCode::None && !self.mis(M::ApplyWhileFaulted) => false,
            Mode::Hold => true,
            Mode::Stop => {
                if self.mis(M::StopNoLatch) {
                    self.hold_here();
                } else {
                    self.latch(FaultCode::HostStop, 0);
                }
                true
            }
            Mode::Setpoint => {
                if let Some((code, joint)) = self.setpoint_fault(&c.setpoint) {
                    self.latch(code, joint);
                    return false;
                }
                self.setpoint = c.setpoint;
                self.counts.setpoints_applied += 1;
                true
            }
        }
    }

    /// The fault a setpoint breaks: a joint limit before the step limit, the first joint named.
    fn setpoint_fault(&self, sp: &[i32; 3]) -> Option<(FaultCode, u8)> {
        let beyond_limit = |k: usize| sp[k] < self.limits[k][0] || sp[k] > self.limits[k][1];
        let beyond_step =
            |k: usize| (sp[k] as i64 - self.setpoint[k] as i64).abs() > self.max_step[k] as i64;
        let first = |f: &dyn Fn(usize) -> bool| {
            let mut joints = (0..3).filter(|&k| f(k));
            if self.mis(M::NameLastJoint) {
                joints.last()
            } else {
                joints.next()
            }
            .map(|k| k as u8 + 1)
        };
        let limit = first(&beyond_limit).map(|j| (FaultCode::JointLimit, j));
        let step = first(&beyond_step).map(|j| (FaultCode::StepLimit, j));
        if self.mis(M::StepBeforeJointLimit) {
            step.or(limit)
        } else {
            limit.or(step)
        }
    }
}
