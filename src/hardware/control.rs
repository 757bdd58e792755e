//! The control task: a thread of its own that owns the socket and answers every fresh feedback
//! frame with a command echoing its tick (the paper's RCCL/RCI control task, section III-A). It
//! reads the frames, keeps the link watch, turns the controller's faults into [`LinkError`]s and
//! steps the current move (`move_step.rs`).

use super::config::HardwareConfig;
use super::error::LinkError;
use super::info::{ControllerInfo, link_timeout};
use super::link_watch::{LinkWatch, Trouble};
use super::protocol::{self, Command, FaultCode, Feedback, Frame, Mode, is_newer, tick_delta};
use super::reading::Reading;
use super::shared::{Job, Shared, State};
use crate::robot::ArmModel;
use crate::safety::SafetyChecker;
use std::net::UdpSocket;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A command's mode and setpoint (counts; zero unless the mode is [`Mode::Setpoint`]).
pub(super) type Answer = (Mode, [i32; 3]);

/// The control task: owns the socket, answers every feedback.
pub(super) struct ControlTask {
    pub(super) socket: UdpSocket,
    pub(super) info: ControllerInfo,
    pub(super) model: ArmModel,
    pub(super) safety: SafetyChecker,
    pub(super) config: HardwareConfig,
    pub(super) shared: Arc<Shared>,
}

/// The fault a fresh feedback frame reports: the controller's faults first, then a gap in the
/// ticks longer than its watchdog allows.
fn feedback_error(f: &Feedback, last: Option<(u32, Instant)>, max_lost: u16) -> Option<LinkError> {
    if f.status.has(protocol::Status::ESTOP) || f.fault == FaultCode::EStop {
        Some(LinkError::EStop { tick: f.tick })
    } else if f.fault != FaultCode::None {
        Some(match f.fault {
            FaultCode::CommandsLate => LinkError::Late {
                count: f.consecutive_lost,
                tick: f.tick,
            },
            FaultCode::JointLimit | FaultCode::StepLimit => LinkError::LimitViolation {
                joint: f.fault_joint,
                reason: format!("the controller refused a setpoint: {}", f.fault),
            },
            code => LinkError::ControllerFault { code, tick: f.tick },
        })
    } else if let Some((t, _)) = last
        && tick_delta(t, f.tick) > max_lost as i64
    {
        Some(LinkError::SequenceGap {
            from: t,
            to: f.tick,
        })
    } else {
        None
    }
}

impl ControlTask {
    pub(super) fn run(self) {
        let link_timeout = Duration::from_secs_f64(link_timeout(&self.config, &self.info));
        let poll = Duration::from_secs_f64((self.info.tick_period * 1.5).clamp(0.001, 0.05));
        let mut buf = [0u8; 2048];
        let mut watch = LinkWatch::new();
        // Bounded: every receive waits at most `poll`, and the loop ends at shutdown or when no
        // fresh feedback came for `link_timeout`.
        loop {
            if self.shared.lock().shutdown {
                self.say_bye();
                return;
            }
            let _ = self.socket.set_read_timeout(Some(poll));
            let received = self.socket.recv_from(&mut buf);
            let now = Instant::now();
            match received {
                Ok((n, from)) if from == self.info.addr => {
                    self.on_datagram(&buf[..n], now, &mut watch)
                }
                Ok(_) => self.shared.lock().stats.foreign += 1,
                Err(_) => {}
            }
            // Frames that are not fresh feedback (foreign, stale, corrupt) do not keep a dead
            // link alive.
            let waited = now.duration_since(watch.last_fresh);
            if waited > link_timeout {
                self.lose_link(watch.error(waited.as_secs_f64()));
                return;
            }
        }
    }

    fn on_datagram(&self, bytes: &[u8], now: Instant, watch: &mut LinkWatch) {
        match Frame::decode(bytes) {
            Err(protocol::DecodeError::Checksum { .. }) => {
                self.shared.lock().stats.checksum_errors += 1;
                watch.checksum_run += 1;
                watch.trouble = Trouble::Checksum;
            }
            Err(e) => {
                self.shared.lock().stats.malformed += 1;
                watch.trouble = Trouble::Malformed(e.to_string());
            }
            Ok(Frame::Feedback(f)) if f.session != self.info.session => {
                self.shared.lock().stats.foreign += 1;
            }
            Ok(Frame::Feedback(f)) if watch.last.is_some_and(|(t, _)| !is_newer(t, f.tick)) => {
                self.shared.lock().stats.stale += 1;
                watch.trouble = match watch.trouble {
                    Trouble::Frozen(t, r) if t == f.tick => Trouble::Frozen(t, r + 1),
                    _ => Trouble::Frozen(f.tick, 1),
                };
            }
            Ok(Frame::Feedback(f)) => {
                self.on_feedback(&f, now, watch.last);
                watch.last = Some((f.tick, now));
                watch.last_fresh = now;
                watch.trouble = Trouble::Silence;
                watch.checksum_run = 0;
            }
            Ok(Frame::Config(_)) => {} // the answer to a repeated hello
            Ok(_) => {
                self.shared.lock().stats.malformed += 1;
                watch.trouble = Trouble::Malformed("a host frame from the controller".into());
            }
        }
    }

    fn say_bye(&self) {
        let bye = Frame::Bye(protocol::Bye {
            session: self.info.session,
        })
        .encode();
        let _ = self.socket.send_to(&bye, self.info.addr);
        self.lose_link(LinkError::Closed);
    }

    /// End the control task: latch `e` (unless an error is latched) and fail the move.
    fn lose_link(&self, e: LinkError) {
        let mut s = self.shared.lock();
        s.alive = false;
        let e = s.error.get_or_insert(e).clone();
        if matches!(s.job, Job::Move(_)) {
            s.job = Job::Done(Err(e.into()));
        }
        self.shared.changed.notify_all();
    }

    /// Handle a fresh feedback frame and answer it.
    fn on_feedback(&self, f: &Feedback, now: Instant, last: Option<(u32, Instant)>) {
        let r = Reading::from_feedback(f, &self.info.scale);
        let mut s = self.shared.lock();
        s.stats.feedback += 1;
        if let Some((t, at)) = last {
            let missed = tick_delta(t, f.tick) - 1;
            s.stats.missed += missed as u64;
            if missed == 0 {
                s.timer.periods.push((now - at).as_secs_f64());
            }
        }
        // The feedback right after our answer tells its fate: applied (`applied_tick` is its
        // tick), lost or late (`consecutive_lost` > 0), else received and refused.
        if let Some(t) = s.last_sent.take()
            && tick_delta(t, f.tick) == 1
            && f.applied_tick != t
            && f.consecutive_lost == 0
        {
            s.stats.refused += 1;
        }
        if let Some(e) = feedback_error(f, last, self.info.max_lost)
            && !s.reset
        {
            if s.error.is_none() {
                s.error = Some(e.clone());
            }
            if matches!(s.job, Job::Move(_)) {
                s.job = Job::Done(Err(e.into()));
            }
        }
        s.latest = Some(r);

        let (mode, setpoint) = self.next_command(&mut s, &r);
        let cmd = Frame::Command(Command {
            session: self.info.session,
            tick: f.tick,
            mode,
            lamp: s.lamp,
            setpoint,
        })
        .encode();
        let sent = self.socket.send_to(&cmd, self.info.addr).is_ok();
        if sent {
            s.stats.commands_sent += 1;
            s.last_sent = Some(f.tick);
        }
        s.timer.latencies.push(now.elapsed().as_secs_f64());
        self.shared.changed.notify_all();
    }

    /// What to answer the reading `r` with: a reset while one is asked for, hold while an error
    /// is latched, else the move's next step (hold when idle).
    fn next_command(&self, s: &mut State, r: &Reading) -> Answer {
        if s.reset {
            (Mode::Reset, [0; 3])
        } else if s.error.is_some() {
            (Mode::Hold, [0; 3])
        } else {
            let job = std::mem::replace(&mut s.job, Job::Idle);
            let (next, cmd) = match job {
                Job::Move(m) => self.step_move(m, r, &mut s.stats),
                other => (other, (Mode::Hold, [0; 3])),
            };
            s.job = next;
            cmd
        }
    }
}
