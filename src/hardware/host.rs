//! The host backend: [`HardwareRig`] drives a controller over the protocol and implements
//! [`Rig`], so the experiment runs on a real arm as on the simulators.
//!
//! Like RCCL/RCI in the paper it has two halves. A *control task* (a thread of its own) owns the
//! socket: it answers every feedback frame with a command echoing its tick, steps the current
//! move's setpoints (from the same [`crate::robot::trajectory::Trajectory`] as the simulators),
//! runs the safety watchdog on every encoder reading, and turns every protocol fault into a
//! [`LinkError`]. The *planning task* (the caller of [`Rig::execute`]) hands it a checked motion
//! and waits for the result. Between moves the control task keeps answering with "hold", so the
//! controller's watchdog stays fed however long the experiment thinks.
//!
//! A setpoint the controller did not apply (its command was lost or late) is sent again rather
//! than skipped, so a lossy link slows a move down but never makes the setpoints jump.

use super::LampSource;
use super::config::HardwareConfig;
use super::error::LinkError;
use super::protocol::{
    self, CAP_LAMP_POSITION, Command, EncoderScale, FaultCode, Feedback, Frame, Mode, Status,
    VERSION,
};
use super::timing::{CycleTimer, TimingReport};
use crate::rig::{MoveReport, Rig, RigError, verify_fresh};
use crate::robot::trajectory::Trajectory;
use crate::robot::{ArmModel, GeometryChange, Joints, MotionLimits, Segment};
use crate::safety::{CheckedMotion, SafetyChecker};
use nalgebra::Point3;
use serde::Serialize;
use std::net::{SocketAddr, UdpSocket};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

/// What the controller said about itself in its config frame, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerInfo {
    pub addr: SocketAddr,
    pub session: u32,
    /// Wall-clock tick period (s).
    pub tick_period: f64,
    /// Control cycle each setpoint stands for (s).
    pub cycle: f64,
    pub max_lost: u16,
    pub scale: EncoderScale,
    /// Joint limits the controller enforces (rad).
    pub joint_limits: [(f64, f64); 3],
    pub limits_counts: [[i32; 2]; 3],
    /// Largest setpoint change per tick (rad).
    pub max_step: [f64; 3],
    /// Whether feedback carries the lamp position.
    pub lamp_position: bool,
}

/// One feedback frame in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub tick: u32,
    /// Encoder readings (rad).
    pub joints: Joints,
    /// The setpoint the controller's servos track (rad).
    pub setpoint: Joints,
    /// The lamp position reported by the controller (m), if it reports one.
    pub lamp: Option<Point3<f64>>,
    pub status: Status,
    pub fault: FaultCode,
    pub fault_joint: u8,
    pub applied_tick: u32,
    pub lost_total: u32,
    pub consecutive_lost: u16,
    pub late_total: u16,
}

/// Counters of the link as the host sees it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LinkStats {
    /// Fresh feedback frames handled.
    pub feedback: u64,
    pub commands_sent: u64,
    /// Frames with a bad checksum.
    pub checksum_errors: u64,
    /// Other frames that failed to decode (length, magic, version, fields).
    pub malformed: u64,
    /// Feedback frames with a tick not newer than the last one (repeats, reordered).
    pub stale: u64,
    /// Feedback frames missing from the tick sequence.
    pub missed: u64,
    /// Frames from another address or session.
    pub foreign: u64,
    /// Setpoints sent again because the controller had not applied them.
    pub resent: u64,
}

enum Job {
    Idle,
    Move(MoveJob),
    Done(Result<MoveReport, RigError>),
}

struct MoveJob {
    traj: Trajectory,
    /// Number of setpoints (the last is the target).
    n: usize,
    /// Setpoints the controller has applied.
    applied: usize,
    /// Index of the setpoint in flight and the tick its command echoed.
    in_flight: Option<(usize, u32)>,
    start_tick: Option<u32>,
    /// Previous reading during the move (tick, joints) for the speed.
    prev: Option<(u32, Joints)>,
    settle_ticks: usize,
}

struct State {
    latest: Option<Reading>,
    job: Job,
    lamp: bool,
    reset: bool,
    error: Option<LinkError>,
    alive: bool,
    shutdown: bool,
    stats: LinkStats,
    timer: CycleTimer,
}

struct Shared {
    state: Mutex<State>,
    changed: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

/// The hardware rig: a real controller (or the emulator) behind the protocol.
pub struct HardwareRig {
    model: ArmModel,
    safety: SafetyChecker,
    limits: MotionLimits,
    config: HardwareConfig,
    info: ControllerInfo,
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<()>>,
    elapsed: f64,
}

fn io_err(context: &str, e: std::io::Error) -> RigError {
    RigError::Link(LinkError::Io {
        context: context.to_string(),
        message: e.to_string(),
    })
}

impl HardwareRig {
    /// Say hello to the controller at `config.controller`, read its configuration and start the
    /// control task. Fails if the controller does not answer, speaks another protocol version, or
    /// runs another control cycle than the setpoint generator.
    pub fn connect(
        model: ArmModel,
        safety: SafetyChecker,
        limits: MotionLimits,
        config: &HardwareConfig,
    ) -> Result<HardwareRig, RigError> {
        let (controller, bind) = config
            .validate()
            .map_err(|e| RigError::Link(LinkError::Config(e)))?;
        let socket = UdpSocket::bind(bind).map_err(|e| io_err(&format!("bind {bind}"), e))?;
        let nonce = {
            let t = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.subsec_nanos())
                .unwrap_or(0);
            t ^ std::process::id().rotate_left(16)
        };
        let hello = Frame::Hello(protocol::Hello { nonce }).encode();
        let timeout = Duration::from_secs_f64(config.hello_timeout);
        let mut cfg = None;
        let mut buf = [0u8; 2048];
        'attempts: for _ in 0..config.hello_attempts {
            socket
                .send_to(&hello, controller)
                .map_err(|e| io_err(&format!("send hello to {controller}"), e))?;
            let end = Instant::now() + timeout;
            // Bounded: every receive waits at most until `end`.
            while let Some(wait) = end.checked_duration_since(Instant::now()) {
                if wait.is_zero() {
                    break;
                }
                socket
                    .set_read_timeout(Some(wait))
                    .map_err(|e| io_err("set timeout", e))?;
                let Ok((n, from)) = socket.recv_from(&mut buf) else {
                    continue;
                };
                if from != controller {
                    continue;
                }
                match Frame::decode(&buf[..n]) {
                    Ok(Frame::Config(c)) if c.nonce == nonce => {
                        cfg = Some(c);
                        break 'attempts;
                    }
                    Err(protocol::DecodeError::Version { got }) => {
                        return Err(RigError::Link(LinkError::Version { got, ours: VERSION }));
                    }
                    _ => {}
                }
            }
        }
        let Some(c) = cfg else {
            return Err(RigError::Link(LinkError::Handshake {
                addr: controller.to_string(),
                attempts: config.hello_attempts,
                timeout_s: config.hello_timeout,
            }));
        };
        let scale = EncoderScale {
            counts_per_rad: c.counts_per_rad,
        };
        let info = ControllerInfo {
            addr: controller,
            session: c.session,
            tick_period: c.tick_period_us as f64 / 1e6,
            cycle: c.cycle_us as f64 / 1e6,
            max_lost: c.max_lost,
            scale,
            joint_limits: scale.limits_to_rad(&c.limits),
            limits_counts: c.limits,
            max_step: std::array::from_fn(|k| c.max_step[k] as f64 / c.counts_per_rad[k]),
            lamp_position: c.capabilities & CAP_LAMP_POSITION != 0,
        };
        // The trajectory's steps must fit the controller's step limit, or it would refuse them.
        for k in 0..3 {
            let step = limits.max_velocity[k] * info.cycle;
            if step > info.max_step[k] {
                return Err(RigError::Link(LinkError::Config(format!(
                    "motion limit max_velocity[{k}] = {} rad/s gives {step:.4} rad per {} s cycle, beyond the controller's step limit {:.4} rad",
                    limits.max_velocity[k], info.cycle, info.max_step[k]
                ))));
            }
        }
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                latest: None,
                job: Job::Idle,
                lamp: true,
                reset: false,
                error: None,
                alive: true,
                shutdown: false,
                stats: LinkStats::default(),
                timer: CycleTimer::new(info.tick_period),
            }),
            changed: Condvar::new(),
        });
        let task = ControlTask {
            socket,
            info: info.clone(),
            model: model.clone(),
            safety: safety.clone(),
            config: config.clone(),
            shared: shared.clone(),
        };
        let thread = std::thread::Builder::new()
            .name("hardware-control".into())
            .spawn(move || task.run())
            .map_err(|e| io_err("start the control thread", e))?;
        let rig = HardwareRig {
            model,
            safety,
            limits,
            config: config.clone(),
            info,
            shared,
            thread: Some(thread),
            elapsed: 0.0,
        };
        rig.wait_for(rig.link_timeout(), |s| s.latest.is_some())?;
        Ok(rig)
    }

    /// The controller's configuration.
    pub fn controller(&self) -> &ControllerInfo {
        &self.info
    }

    /// The latest feedback, or the error that ended the link.
    pub fn reading(&self) -> Result<Reading, RigError> {
        let s = self.shared.lock();
        match (s.alive, s.latest) {
            (true, Some(r)) => Ok(r),
            _ => Err(RigError::Link(s.error.clone().unwrap_or(LinkError::Closed))),
        }
    }

    /// The fault the host has latched (controller fault, e-stop, lost link), if any.
    pub fn fault(&self) -> Option<LinkError> {
        self.shared.lock().error.clone()
    }

    /// Link counters.
    pub fn stats(&self) -> LinkStats {
        self.shared.lock().stats
    }

    /// Feedback intervals and the host's answer times.
    pub fn timing(&self) -> TimingReport {
        self.shared.lock().timer.report()
    }

    /// Forget the timing samples so far (to measure a quiet stretch).
    pub fn clear_timing(&self) {
        self.shared.lock().timer.clear();
    }

    /// Clear a latched controller fault: send resets until the controller reports none. Fails
    /// while the e-stop is pressed or if the link is lost.
    pub fn reset_fault(&mut self) -> Result<(), RigError> {
        {
            let mut s = self.shared.lock();
            if let Some(e) = &s.error
                && !e.is_resettable()
            {
                return Err(RigError::Link(e.clone()));
            }
            s.reset = true;
        }
        let seen_tick = self.reading()?.tick;
        let r = self.wait_for(self.link_timeout(), |s| {
            s.latest.is_some_and(|r| {
                r.tick > seen_tick.wrapping_add(1)
                    && r.fault == FaultCode::None
                    && !r.status.has(Status::ESTOP)
            })
        });
        let mut s = self.shared.lock();
        s.reset = false;
        match r {
            Ok(()) => {
                s.error = None;
                Ok(())
            }
            Err(e) => Err(s.error.clone().map(RigError::Link).unwrap_or(e)),
        }
    }

    /// End the session: stop answering and say bye. The controller holds (and, being a real
    /// controller, its watchdog would stop the arm if it did not hear the bye).
    pub fn close(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.shared.lock().shutdown = true;
        self.shared.changed.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }

    fn link_timeout(&self) -> Duration {
        Duration::from_secs_f64(link_timeout(&self.config, &self.info))
    }

    /// Wait until `pred` holds, the link dies, or `timeout`.
    fn wait_for(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&State) -> bool,
    ) -> Result<(), RigError> {
        let end = Instant::now() + timeout;
        let mut s = self.shared.lock();
        loop {
            if pred(&s) {
                return Ok(());
            }
            if !s.alive {
                return Err(RigError::Link(s.error.clone().unwrap_or(LinkError::Closed)));
            }
            let Some(left) = end.checked_duration_since(Instant::now()) else {
                return Err(RigError::Link(LinkError::Timeout {
                    waited_s: timeout.as_secs_f64(),
                }));
            };
            s = self
                .shared
                .changed
                .wait_timeout(s, left)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }
}

impl Drop for HardwareRig {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn link_timeout(config: &HardwareConfig, info: &ControllerInfo) -> f64 {
    config
        .link_timeout
        .max(info.max_lost as f64 * info.tick_period * 2.0)
}

impl Rig for HardwareRig {
    fn name(&self) -> &'static str {
        "hardware"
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
        Ok(self.reading()?.joints)
    }
    fn execute(&mut self, motion: &CheckedMotion) -> Result<MoveReport, RigError> {
        let r = self.reading()?;
        if let Some(e) = self.fault() {
            return Err(RigError::Link(e));
        }
        verify_fresh(&self.model, &r.joints, motion)?;
        let traj = *motion.trajectory();
        // The controller's limits may be narrower than the model's: refuse before moving. The
        // path is a straight line in joint space, so its ends decide.
        for (k, &(lo, hi)) in self.info.joint_limits.iter().enumerate() {
            let v = traj.to[k];
            if !(v >= lo && v <= hi) {
                return Err(RigError::Link(LinkError::LimitViolation {
                    joint: k as u8 + 1,
                    reason: format!(
                        "target {:.3} deg outside the controller's limits [{:.3}, {:.3}] deg (refused by the host, nothing sent)",
                        v.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                }));
            }
        }
        let n = (traj.duration() / self.info.cycle).ceil() as usize;
        {
            let mut s = self.shared.lock();
            s.job = Job::Move(MoveJob {
                traj,
                n,
                applied: 0,
                in_flight: None,
                start_tick: None,
                prev: None,
                settle_ticks: 0,
            });
        }
        // Wall-clock budget: three times the ticks the move and its settling may take.
        let settle_cycles = (self.config.settle_timeout / self.info.cycle).ceil();
        let budget = (n as f64 + settle_cycles + 10.0) * self.info.tick_period * 3.0
            + link_timeout(&self.config, &self.info);
        let waited = self.wait_for(Duration::from_secs_f64(budget), |s| {
            matches!(s.job, Job::Done(_))
        });
        let mut s = self.shared.lock();
        let job = std::mem::replace(&mut s.job, Job::Idle);
        drop(s);
        let result = match job {
            Job::Done(r) => r,
            _ => Err(waited.err().unwrap_or(RigError::Link(LinkError::Closed))),
        };
        if let Ok(rep) = &result {
            self.elapsed += rep.duration;
        }
        result
    }
    fn lamp_truth(&mut self) -> Result<Point3<f64>, RigError> {
        let r = self.reading()?;
        Ok(r.lamp
            .unwrap_or_else(|| self.model.lamp_position(&r.joints)))
    }
    fn set_lamp(&mut self, on: bool) -> Result<(), RigError> {
        self.shared.lock().lamp = on;
        self.wait_for(self.link_timeout(), |s| {
            s.latest.is_some_and(|r| r.status.has(Status::LAMP) == on)
        })
    }
    fn lamp_on(&self) -> bool {
        self.shared.lock().lamp
    }
    fn change_segment(
        &mut self,
        _segment: Segment,
        _delta: f64,
    ) -> Result<GeometryChange, RigError> {
        Err(RigError::Unsupported(
            "a real arm's segments cannot be changed by software: re-mount the lamp and load a URDF that describes it"
                .into(),
        ))
    }
    fn elapsed(&self) -> f64 {
        self.elapsed
    }
}

impl LampSource for HardwareRig {
    /// The lamp position the controller reports (the emulator's simulator truth). A controller
    /// without one needs real cameras.
    fn lamp_position(&mut self) -> Result<Point3<f64>, RigError> {
        self.reading()?.lamp.ok_or_else(|| {
            RigError::Unsupported(
                "the controller does not report the lamp position: use real cameras".into(),
            )
        })
    }
}

/// The control task: owns the socket, answers every feedback.
struct ControlTask {
    socket: UdpSocket,
    info: ControllerInfo,
    model: ArmModel,
    safety: SafetyChecker,
    config: HardwareConfig,
    shared: Arc<Shared>,
}

/// The problem that kept the last valid feedback away, for the error when the link is lost.
enum Trouble {
    Silence,
    Checksum,
    Malformed(String),
    Frozen(u32, u64),
}

/// The control task's view of the link's health.
struct LinkWatch {
    last_fresh: Instant,
    /// Tick and arrival of the last fresh feedback.
    last: Option<(u32, Instant)>,
    trouble: Trouble,
    checksum_run: u64,
}

impl LinkWatch {
    fn error(&self, waited_s: f64) -> LinkError {
        match &self.trouble {
            Trouble::Silence => LinkError::Timeout { waited_s },
            Trouble::Checksum => LinkError::Checksum {
                count: self.checksum_run,
                waited_s,
            },
            Trouble::Malformed(m) => LinkError::Malformed { last: m.clone() },
            Trouble::Frozen(tick, repeats) => LinkError::FeedbackFrozen {
                tick: *tick,
                repeats: *repeats,
            },
        }
    }
}

impl ControlTask {
    fn run(self) {
        let link_timeout = Duration::from_secs_f64(link_timeout(&self.config, &self.info));
        let poll = Duration::from_secs_f64((self.info.tick_period * 1.5).clamp(0.001, 0.05));
        let mut buf = [0u8; 2048];
        let mut watch = LinkWatch {
            last_fresh: Instant::now(),
            last: None,
            trouble: Trouble::Silence,
            checksum_run: 0,
        };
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
            Ok(Frame::Feedback(f)) if watch.last.is_some_and(|(t, _)| f.tick <= t) => {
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
            s.job = Job::Done(Err(RigError::Link(e)));
        }
        self.shared.changed.notify_all();
    }

    /// Handle a fresh feedback frame and answer it.
    fn on_feedback(&self, f: &Feedback, now: Instant, last: Option<(u32, Instant)>) {
        let scale = &self.info.scale;
        let r = Reading {
            tick: f.tick,
            joints: scale.to_rad(&f.encoders),
            setpoint: scale.to_rad(&f.setpoint),
            lamp: f
                .status
                .has(Status::LAMP_POSITION)
                .then(|| protocol::from_micrometres(&f.lamp_um)),
            status: f.status,
            fault: f.fault,
            fault_joint: f.fault_joint,
            applied_tick: f.applied_tick,
            lost_total: f.lost_total,
            consecutive_lost: f.consecutive_lost,
            late_total: f.late_total,
        };
        let mut s = self.shared.lock();
        s.stats.feedback += 1;
        if let Some((t, at)) = last {
            let missed = f.tick - t - 1;
            s.stats.missed += missed as u64;
            if missed == 0 {
                s.timer.periods.push((now - at).as_secs_f64());
            }
        }
        // Faults the controller reports, then a gap longer than its watchdog allows.
        let new_error = if f.status.has(Status::ESTOP) || f.fault == FaultCode::EStop {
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
            && f.tick - t > self.info.max_lost as u32
        {
            Some(LinkError::SequenceGap {
                from: t,
                to: f.tick,
            })
        } else {
            None
        };
        if let Some(e) = new_error
            && !s.reset
        {
            if s.error.is_none() {
                s.error = Some(e.clone());
            }
            if matches!(s.job, Job::Move(_)) {
                s.job = Job::Done(Err(RigError::Link(e)));
            }
        }
        s.latest = Some(r);

        let (mode, setpoint) = if s.reset {
            (Mode::Reset, [0; 3])
        } else if s.error.is_some() {
            (Mode::Hold, [0; 3])
        } else {
            let job = std::mem::replace(&mut s.job, Job::Idle);
            let (next, cmd) = match job {
                Job::Move(m) => self.step_move(m, &r, &mut s.stats),
                other => (other, (Mode::Hold, [0; 3])),
            };
            s.job = next;
            cmd
        };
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
        }
        s.timer.latencies.push(now.elapsed().as_secs_f64());
        self.shared.changed.notify_all();
    }

    /// Advance a move by one feedback: watchdog, next setpoint, settle test.
    fn step_move(
        &self,
        mut m: MoveJob,
        r: &Reading,
        stats: &mut LinkStats,
    ) -> (Job, (Mode, [i32; 3])) {
        let scale = &self.info.scale;
        let hold_here = |q: &Joints| {
            scale
                .to_counts(q)
                .map_or((Mode::Hold, [0; 3]), |c| (Mode::Setpoint, c))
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
        } else {
            // All setpoints applied: settled when close to the target and still.
            let err = (r.joints - m.traj.to).amax();
            let speed = m.prev.map_or(f64::INFINITY, |(t, q)| {
                (r.joints - q).amax() / ((r.tick - t).max(1) as f64 * self.info.cycle)
            });
            if err < self.config.settle_tolerance && speed < self.config.settle_speed {
                let ticks = (r.tick - start) as usize;
                let report = MoveReport {
                    joints: r.joints,
                    duration: ticks as f64 * self.info.cycle,
                    cycles: ticks,
                };
                return (Job::Done(Ok(report)), (Mode::Hold, [0; 3]));
            }
            m.settle_ticks += 1;
            if m.settle_ticks as f64 * self.info.cycle > self.config.settle_timeout {
                return (
                    Job::Done(Err(RigError::Timeout {
                        timeout_s: self.config.settle_timeout,
                        error_rad: err,
                        speed_rad_s: speed,
                    })),
                    (Mode::Hold, [0; 3]),
                );
            }
            m.n
        };
        m.prev = Some((r.tick, r.joints));
        let q = m.traj.at(idx as f64 * self.info.cycle);
        let Some(counts) = scale.to_counts(&q).filter(|c| {
            (0..3).all(|k| {
                let [lo, hi] = self.info.limits_counts[k];
                c[k] >= lo && c[k] <= hi
            })
        }) else {
            return (
                Job::Done(Err(RigError::Link(LinkError::LimitViolation {
                    joint: 0,
                    reason: format!("setpoint {q:?} rad outside the controller's limits"),
                }))),
                (Mode::Hold, [0; 3]),
            );
        };
        m.in_flight = Some((idx, r.tick));
        (Job::Move(m), (Mode::Setpoint, counts))
    }
}
