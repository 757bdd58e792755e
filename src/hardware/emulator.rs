//! An emulator of the arm's controller (the paper's reprogrammed LSI-11 main controller) that
//! speaks the protocol of [`super::protocol`] from the rapier arm.
//!
//! It owns the clock: every `tick_period` it applies the command that answered the previous
//! feedback (or holds, if there was none), advances the rapier arm one 20 ms control cycle (one
//! servo update per physics step) and sends the next feedback frame to the host that said hello.
//! On its side it enforces the joint limits, a per-tick step limit and the command watchdog: a
//! missing or stale command holds the previous setpoint, `max_lost_cycles` in a row stop the arm
//! at its measured position with a latched fault until the host sends a reset.
//!
//! Fault injection ([`FaultConfig`]) drops, delays, reorders or corrupts datagrams at given rates,
//! freezes the feedback or presses the e-stop at given times. Its random draws come from a
//! ChaCha8 RNG seeded from the configuration.
//!
//! The tick period is wall time and can be shorter than the 20 ms control cycle (tests run the
//! emulator ten times faster than real time); the arm always advances 20 ms of simulated time
//! per tick.

use super::protocol::{
    self, CAP_LAMP_POSITION, Command, EncoderScale, FaultCode, Feedback, Frame, Mode, Status,
};
use super::timing::{CycleTimer, TimingReport};
use crate::rig::RigError;
use crate::robot::trajectory::CONTROL_CYCLE;
use crate::robot::{ArmModel, Joints, LAMP_LINK, MotionLimits};
use crate::safety::{SafetyChecker, SafetyConfig};
use crate::robot::rest_pose;
use crate::sim::{RapierArm, ServoConfig};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Which datagrams fault injection touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FaultDirection {
    /// Frames from the host and frames to the host.
    #[default]
    Both,
    /// Only frames from the host (as if lost on the way in).
    Inbound,
    /// Only frames to the host.
    Outbound,
}

/// Faults the emulator injects. Rates are probabilities per datagram; times are seconds of wall
/// time after the session's hello.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultConfig {
    /// Seed of the fault RNG.
    pub seed: u64,
    pub direction: FaultDirection,
    /// Probability that a datagram is dropped.
    pub drop_rate: f64,
    /// Delay (s) given to a delayed datagram.
    pub delay: f64,
    /// Probability that a datagram is delayed by `delay`.
    pub delay_rate: f64,
    /// Probability that a datagram is held back and delivered after the next one.
    pub reorder_rate: f64,
    /// Probability that one to three bits of a datagram are flipped.
    pub corrupt_rate: f64,
    /// From this time on the controller repeats its last feedback frame unchanged.
    pub freeze_feedback_at: Option<f64>,
    /// At this time the e-stop is pressed (and stays pressed).
    pub estop_at: Option<f64>,
}

impl Default for FaultConfig {
    fn default() -> Self {
        FaultConfig {
            seed: 0,
            direction: FaultDirection::Both,
            drop_rate: 0.0,
            delay: 0.0,
            delay_rate: 0.0,
            reorder_rate: 0.0,
            corrupt_rate: 0.0,
            freeze_feedback_at: None,
            estop_at: None,
        }
    }
}

impl FaultConfig {
    /// Check the configuration; the error names the key.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("drop_rate", self.drop_rate),
            ("delay_rate", self.delay_rate),
            ("reorder_rate", self.reorder_rate),
            ("corrupt_rate", self.corrupt_rate),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("faults.{name} must be in [0, 1], got {v}"));
            }
        }
        if !(self.delay.is_finite() && (0.0..=10.0).contains(&self.delay)) {
            return Err(format!(
                "faults.delay must be in [0, 10] s, got {}",
                self.delay
            ));
        }
        if self.delay_rate > 0.0 && self.delay == 0.0 {
            return Err("faults.delay must be > 0 when faults.delay_rate is".into());
        }
        for (name, v) in [
            ("freeze_feedback_at", self.freeze_feedback_at),
            ("estop_at", self.estop_at),
        ] {
            if let Some(t) = v
                && !(t.is_finite() && t >= 0.0)
            {
                return Err(format!("faults.{name} must be a time >= 0 s, got {t}"));
            }
        }
        Ok(())
    }
}

/// The emulator's configuration (a TOML file for `visuomotor emulate-controller --config`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EmulatorConfig {
    /// Address to listen on. Port 0 picks a free port.
    pub listen: String,
    /// Allow a non-loopback listen address.
    pub allow_remote: bool,
    /// Wall-clock tick period (s): 0.020 for real time, shorter to run faster than real time.
    pub tick_period: f64,
    /// Consecutive lost commands after which the arm stops with a latched fault.
    pub max_lost_cycles: u16,
    /// Encoder resolution of joints 1-3 (counts/rad); the PUMA's by default.
    pub counts_per_rad: [f64; 3],
    /// Joint speeds (rad/s) that bound the setpoint change per tick: the PUMA's rated speeds.
    pub max_joint_speed: [f64; 3],
    /// Joint limits (rad) enforced by the controller; the URDF's by default.
    pub joint_limits: Option<[[f64; 2]; 3]>,
    /// Report the simulated lamp position in every feedback frame.
    pub report_lamp_position: bool,
    /// Start pose (rad); the simulator's rest pose by default.
    pub start: Option<[f64; 3]>,
    /// URDF to load instead of the bundled one.
    pub urdf: Option<std::path::PathBuf>,
    /// Stop after this long (s) in any case.
    pub max_seconds: f64,
    /// Stop when the first session ends (bye).
    pub once: bool,
    pub servo: ServoConfig,
    pub faults: FaultConfig,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            listen: "127.0.0.1:7362".into(),
            allow_remote: false,
            tick_period: CONTROL_CYCLE,
            max_lost_cycles: 5,
            counts_per_rad: protocol::puma_counts_per_rad(),
            max_joint_speed: [1.9, 1.5, 2.4],
            joint_limits: None,
            report_lamp_position: true,
            start: None,
            urdf: None,
            max_seconds: 3600.0,
            once: false,
            servo: ServoConfig::default(),
            faults: FaultConfig::default(),
        }
    }
}

impl EmulatorConfig {
    /// Check the configuration; the error names the key.
    pub fn validate(&self) -> Result<SocketAddr, String> {
        let addr: SocketAddr = self.listen.parse().map_err(|e| {
            format!(
                "emulator.listen: `{}` is not an IP:port address ({e})",
                self.listen
            )
        })?;
        if !addr.ip().is_loopback() && !self.allow_remote {
            return Err(format!(
                "emulator.listen: {addr} is not a loopback address; set allow_remote to listen there"
            ));
        }
        if !(self.tick_period.is_finite() && (0.0005..=1.0).contains(&self.tick_period)) {
            return Err(format!(
                "emulator.tick_period must be in [0.0005, 1] s, got {}",
                self.tick_period
            ));
        }
        if self.max_lost_cycles == 0 {
            return Err("emulator.max_lost_cycles must be at least 1".into());
        }
        for k in 0..3 {
            let c = self.counts_per_rad[k];
            if !(c.is_finite() && (1.0..=1e8).contains(&c)) {
                return Err(format!(
                    "emulator.counts_per_rad[{k}] must be in [1, 1e8], got {c}"
                ));
            }
            let v = self.max_joint_speed[k];
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "emulator.max_joint_speed[{k}] must be positive, got {v}"
                ));
            }
            if let Some(l) = self.joint_limits
                && !(l[k][0].is_finite() && l[k][1].is_finite() && l[k][0] < l[k][1])
            {
                return Err(format!(
                    "emulator.joint_limits[{k}] must be [lo, hi] with lo < hi, got {:?}",
                    l[k]
                ));
            }
        }
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return Err(format!(
                "emulator.max_seconds must be positive, got {}",
                self.max_seconds
            ));
        }
        self.servo.validate().map_err(|e| format!("emulator.{e}"))?;
        self.faults
            .validate()
            .map_err(|e| format!("emulator.{e}"))?;
        Ok(addr)
    }
}

/// Why the emulator could not start.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorError {
    #[error("{0}")]
    Config(String),
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error("cannot build the simulated arm: {0}")]
    Arm(#[from] RigError),
    #[error("cannot load the arm model: {0}")]
    Model(#[from] crate::robot::RobotError),
}

/// Counts of what fault injection did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct InjectedFaults {
    pub dropped: u64,
    pub delayed: u64,
    pub reordered: u64,
    pub corrupted: u64,
}

/// The emulator's state after a tick.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmulatorStatus {
    pub tick: u32,
    /// True joint angles (rad).
    pub joints: [f64; 3],
    /// The setpoint the servos track (rad).
    pub setpoint: [f64; 3],
    pub status: u16,
    pub fault: FaultCode,
    pub fault_joint: u8,
    pub session_active: bool,
    pub sessions: u32,
    pub lost_total: u32,
    pub late_total: u16,
    pub consecutive_lost: u16,
    /// Commands applied (any mode).
    pub commands_applied: u64,
    /// Frames that failed to decode (bad checksum, length, magic, version, field).
    pub rejected_frames: u64,
    /// Of those, frames with a bad checksum.
    pub rejected_checksum: u64,
    /// Valid frames from another host or session, ignored.
    pub foreign_frames: u64,
    /// Commands that came after their tick, ignored.
    pub late_frames: u64,
    pub injected: InjectedFaults,
    /// Ticks that started more than one period late (the schedule was re-anchored).
    pub overruns: u64,
}

impl EmulatorStatus {
    pub fn status_word(&self) -> Status {
        Status(self.status)
    }
}

/// One tick of the emulator's log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickRecord {
    pub tick: u32,
    /// The command applied this tick, if any.
    pub command: Option<Mode>,
    /// Setpoint tracked during this tick (rad).
    pub setpoint: Joints,
    /// True joint angles at the end of the tick (rad).
    pub joints: Joints,
    pub status: Status,
    pub fault: FaultCode,
}

/// What a finished emulator reports.
#[derive(Debug, Clone, Serialize)]
pub struct EmulatorReport {
    pub ticks: u64,
    pub timing: TimingReport,
    pub status: EmulatorStatus,
}

/// Ticks of history kept.
const HISTORY: usize = 20_000;

struct Shared {
    stop: AtomicBool,
    estop: AtomicBool,
    release_estop: AtomicBool,
    inner: Mutex<SharedInner>,
}

struct SharedInner {
    status: EmulatorStatus,
    history: VecDeque<TickRecord>,
    timing: TimingReport,
}

/// A running in-process emulator; stops when dropped.
pub struct EmulatorHandle {
    addr: SocketAddr,
    shared: Arc<Shared>,
    thread: Option<std::thread::JoinHandle<EmulatorReport>>,
}

impl EmulatorHandle {
    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }
    /// State after the latest tick.
    pub fn status(&self) -> EmulatorStatus {
        self.shared
            .inner
            .lock()
            .expect("emulator state")
            .status
            .clone()
    }
    /// The last ticks (up to 20 000), oldest first.
    pub fn history(&self) -> Vec<TickRecord> {
        let g = self.shared.inner.lock().expect("emulator state");
        g.history.iter().copied().collect()
    }
    /// Cycle timing so far.
    pub fn timing(&self) -> TimingReport {
        self.shared
            .inner
            .lock()
            .expect("emulator state")
            .timing
            .clone()
    }
    /// Press the e-stop (takes effect at the next tick).
    pub fn press_estop(&self) {
        self.shared.estop.store(true, Ordering::SeqCst);
    }
    /// Release the e-stop; the latched fault stays until the host resets it.
    pub fn release_estop(&self) {
        self.shared.release_estop.store(true, Ordering::SeqCst);
    }
    /// Wait until `pred` holds for the status, at most `timeout`; returns the last status and
    /// whether it held.
    pub fn wait_for(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&EmulatorStatus) -> bool,
    ) -> (EmulatorStatus, bool) {
        let end = Instant::now() + timeout;
        loop {
            let s = self.status();
            if pred(&s) {
                return (s, true);
            }
            if Instant::now() >= end || self.is_finished() {
                return (s, false);
            }
            std::thread::sleep(Duration::from_micros(500));
        }
    }
    /// Whether the emulator's thread has ended (time limit, `once`, or stopped).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }
    /// Stop and return the report.
    pub fn stop(mut self) -> EmulatorReport {
        self.shared.stop.store(true, Ordering::SeqCst);
        let t = self.thread.take().expect("thread present until stop");
        t.join().expect("emulator thread panicked")
    }
}

impl Drop for EmulatorHandle {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The controller emulator.
pub struct Emulator {
    config: EmulatorConfig,
    socket: UdpSocket,
    addr: SocketAddr,
    arm: RapierArm,
    scale: EncoderScale,
    limits: [[i32; 2]; 3],
    max_step: [i32; 3],
    period: Duration,
    rng: ChaCha8Rng,
    /// Tick of the last feedback sent (the tick a command must echo).
    tick: u32,
    session: Option<Session>,
    sessions: u32,
    session_ended: bool,
    /// Command for the current tick and whether a stale one was seen.
    pending: Option<Command>,
    late_seen: bool,
    setpoint: [i32; 3],
    fault: FaultCode,
    fault_joint: u8,
    estop: bool,
    lamp: bool,
    applied_tick: u32,
    lost_total: u32,
    late_total: u16,
    consecutive_lost: u16,
    commands_applied: u64,
    rejected: u64,
    rejected_checksum: u64,
    foreign: u64,
    late_frames: u64,
    overruns: u64,
    injected: InjectedFaults,
    frozen: Option<Vec<u8>>,
    /// Delayed datagrams: (release time, inbound?, bytes, peer).
    delayed: Vec<(Instant, bool, Vec<u8>, SocketAddr)>,
    /// Datagrams held back for reordering, per direction (0 inbound, 1 outbound).
    held: [Option<(Instant, Vec<u8>, SocketAddr)>; 2],
    last_status: Status,
    timer: CycleTimer,
    last_record: Option<TickRecord>,
}

struct Session {
    host: SocketAddr,
    id: u32,
    started: Instant,
    armed: bool,
}

impl Emulator {
    /// Build the arm and bind the socket (not yet serving).
    pub fn new(config: EmulatorConfig) -> Result<Emulator, EmulatorError> {
        let listen = config.validate().map_err(EmulatorError::Config)?;
        let model = match &config.urdf {
            Some(p) => ArmModel::load(p)?,
            None => ArmModel::puma562()?,
        };
        let start = config
            .start
            .map_or_else(rest_pose, |s| Joints::new(s[0], s[1], s[2]));
        let limits_rad = config
            .joint_limits
            .map_or_else(|| model.joint_limits(), |l| l.map(|[lo, hi]| (lo, hi)));
        let scale = EncoderScale {
            counts_per_rad: config.counts_per_rad,
        };
        let limits = scale.limits_to_counts(&limits_rad);
        let max_step = std::array::from_fn(|k| {
            ((config.max_joint_speed[k] * CONTROL_CYCLE * config.counts_per_rad[k]).floor() as i32)
                .max(1)
        });
        let arm = RapierArm::new(
            model,
            SafetyChecker::new(SafetyConfig::default()),
            MotionLimits::default(),
            config.servo,
            start,
        )?;
        let socket = UdpSocket::bind(listen).map_err(|source| EmulatorError::Bind {
            addr: listen,
            source,
        })?;
        let addr = socket.local_addr().map_err(|source| EmulatorError::Bind {
            addr: listen,
            source,
        })?;
        let setpoint = scale
            .to_counts(&arm.state().0)
            .expect("start pose in range");
        let period = Duration::from_secs_f64(config.tick_period);
        let rng = ChaCha8Rng::seed_from_u64(config.faults.seed);
        let timer = CycleTimer::new(config.tick_period);
        Ok(Emulator {
            socket,
            addr,
            arm,
            scale,
            limits,
            max_step,
            period,
            rng,
            tick: 0,
            session: None,
            sessions: 0,
            session_ended: false,
            pending: None,
            late_seen: false,
            setpoint,
            fault: FaultCode::None,
            fault_joint: 0,
            estop: false,
            lamp: true,
            applied_tick: 0,
            lost_total: 0,
            late_total: 0,
            consecutive_lost: 0,
            commands_applied: 0,
            rejected: 0,
            rejected_checksum: 0,
            foreign: 0,
            late_frames: 0,
            overruns: 0,
            injected: InjectedFaults::default(),
            frozen: None,
            delayed: Vec::new(),
            held: [None, None],
            last_status: Status::default(),
            timer,
            last_record: None,
            config,
        })
    }

    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Start serving on a thread of its own.
    pub fn spawn(config: EmulatorConfig) -> Result<EmulatorHandle, EmulatorError> {
        let emu = Emulator::new(config)?;
        let addr = emu.addr;
        let shared = Arc::new(emu.shared());
        let s2 = shared.clone();
        let thread = std::thread::Builder::new()
            .name("controller-emulator".into())
            .spawn(move || emu.serve(&s2, None))
            .map_err(|e| EmulatorError::Config(format!("cannot start the emulator thread: {e}")))?;
        Ok(EmulatorHandle {
            addr,
            shared,
            thread: Some(thread),
        })
    }

    /// Serve on this thread until the time limit, the end of the first session (`once`), or
    /// `stop`.
    pub fn run(self, stop: &AtomicBool) -> EmulatorReport {
        let shared = self.shared();
        self.serve(&shared, Some(stop))
    }

    /// The state shared with a handle.
    fn shared(&self) -> Shared {
        Shared {
            stop: AtomicBool::new(false),
            estop: AtomicBool::new(false),
            release_estop: AtomicBool::new(false),
            inner: Mutex::new(SharedInner {
                status: self.status(),
                history: VecDeque::new(),
                timing: self.timer.report(),
            }),
        }
    }

    fn serve(mut self, shared: &Shared, stop: Option<&AtomicBool>) -> EmulatorReport {
        let t0 = Instant::now();
        let limit = Duration::from_secs_f64(self.config.max_seconds);
        let stopped =
            || shared.stop.load(Ordering::SeqCst) || stop.is_some_and(|s| s.load(Ordering::SeqCst));
        // A receiver thread blocks on the socket and queues datagrams with their arrival time;
        // the clock thread sleeps to each deadline (socket timeouts have only jiffy resolution,
        // sleeps have the high-resolution timer's).
        let done = AtomicBool::new(false);
        let (tx, rx) = std::sync::mpsc::channel::<(Vec<u8>, SocketAddr, Instant)>();
        let receiver_socket = self.socket.try_clone();
        std::thread::scope(|scope| {
            if let Ok(sock) = receiver_socket {
                let done = &done;
                scope.spawn(move || {
                    let _ = sock.set_read_timeout(Some(Duration::from_millis(20)));
                    let mut buf = [0u8; 2048];
                    while !done.load(Ordering::SeqCst) {
                        if let Ok((n, from)) = sock.recv_from(&mut buf)
                            && tx.send((buf[..n].to_vec(), from, Instant::now())).is_err()
                        {
                            break;
                        }
                    }
                });
            }
            let mut next = t0 + self.period;
            let mut last_tick_start: Option<Instant> = None;
            let mut ticks = 0u64;
            while !stopped() && t0.elapsed() < limit && !(self.config.once && self.session_ended) {
                // Until the tick is due: take what arrived, release what is due, sleep.
                loop {
                    while let Ok((bytes, from, at)) = rx.try_recv() {
                        self.inject(true, bytes, from, at);
                    }
                    let now = Instant::now();
                    self.release_due(now);
                    if now >= next {
                        break;
                    }
                    let wake = self.next_release().map_or(next, |r| r.min(next));
                    let wait = wake.saturating_duration_since(now);
                    // Wake at least every 2 ms to pass on what arrived (a hello's answer).
                    std::thread::sleep(wait.min(Duration::from_millis(2)));
                }
                let now = Instant::now();
                if let Some(prev) = last_tick_start {
                    self.timer.periods.push((now - prev).as_secs_f64());
                }
                self.timer
                    .latencies
                    .push(now.saturating_duration_since(next).as_secs_f64());
                last_tick_start = Some(now);
                if now > next + self.period {
                    // Missed a whole period: re-anchor rather than run ticks back to back.
                    self.overruns += 1;
                    next = now;
                }
                if shared.estop.swap(false, Ordering::SeqCst) {
                    self.press_estop();
                }
                if shared.release_estop.swap(false, Ordering::SeqCst) {
                    self.estop = false;
                }
                let feedback = self.step(now);
                ticks += 1;
                next += self.period;
                // Publish the tick before the host can see its feedback.
                {
                    let mut g = shared.inner.lock().expect("emulator state");
                    g.status = self.status();
                    if let Some(r) = self.last_record {
                        if g.history.len() == HISTORY {
                            g.history.pop_front();
                        }
                        g.history.push_back(r);
                    }
                    if ticks.is_multiple_of(16) {
                        g.timing = self.timer.report();
                    }
                }
                if let Some((bytes, host)) = feedback {
                    self.inject(false, bytes, host, now);
                }
            }
            done.store(true, Ordering::SeqCst);
            let report = EmulatorReport {
                ticks,
                timing: self.timer.report(),
                status: self.status(),
            };
            let mut g = shared.inner.lock().expect("emulator state");
            g.timing = report.timing.clone();
            g.status = report.status.clone();
            report
        })
    }

    fn status(&self) -> EmulatorStatus {
        let (q, _) = self.arm.state();
        let sp = self.scale.to_rad(&self.setpoint);
        EmulatorStatus {
            tick: self.tick,
            joints: [q[0], q[1], q[2]],
            setpoint: [sp[0], sp[1], sp[2]],
            status: self.last_status.0,
            fault: self.fault,
            fault_joint: self.fault_joint,
            session_active: self.session.is_some(),
            sessions: self.sessions,
            lost_total: self.lost_total,
            late_total: self.late_total,
            consecutive_lost: self.consecutive_lost,
            commands_applied: self.commands_applied,
            rejected_frames: self.rejected,
            rejected_checksum: self.rejected_checksum,
            foreign_frames: self.foreign,
            late_frames: self.late_frames,
            injected: self.injected,
            overruns: self.overruns,
        }
    }

    fn press_estop(&mut self) {
        if !self.estop {
            self.estop = true;
            self.latch(FaultCode::EStop, 0);
        }
    }

    /// Latch a fault and stop: the servos hold the measured position.
    fn latch(&mut self, code: FaultCode, joint: u8) {
        if self.fault == FaultCode::None || code == FaultCode::EStop {
            self.fault = code;
            self.fault_joint = joint;
        }
        self.hold_here();
    }

    fn hold_here(&mut self) {
        if let Some(c) = self.scale.to_counts(&self.arm.state().0) {
            self.setpoint = c;
        }
    }

    /// Pass a datagram through fault injection, then deliver it (inbound: to the decoder;
    /// outbound: to the socket).
    fn inject(&mut self, inbound: bool, mut bytes: Vec<u8>, peer: SocketAddr, now: Instant) {
        let f = &self.config.faults;
        let applies = match f.direction {
            FaultDirection::Both => true,
            FaultDirection::Inbound => inbound,
            FaultDirection::Outbound => !inbound,
        };
        if applies {
            let (drop, corrupt, delay, reorder) =
                (f.drop_rate, f.corrupt_rate, f.delay_rate, f.reorder_rate);
            if drop > 0.0 && self.rng.random_bool(drop) {
                self.injected.dropped += 1;
                return;
            }
            if corrupt > 0.0 && self.rng.random_bool(corrupt) && !bytes.is_empty() {
                let nbits = self.rng.random_range(1..=3usize);
                let mut flipped: Vec<usize> = Vec::with_capacity(nbits);
                while flipped.len() < nbits.min(bytes.len() * 8) {
                    let b = self.rng.random_range(0..bytes.len() * 8);
                    if !flipped.contains(&b) {
                        flipped.push(b);
                        bytes[b / 8] ^= 1 << (b % 8);
                    }
                }
                self.injected.corrupted += 1;
            }
            if delay > 0.0 && self.rng.random_bool(delay) {
                self.injected.delayed += 1;
                let release = now + Duration::from_secs_f64(self.config.faults.delay);
                self.delayed.push((release, inbound, bytes, peer));
                return;
            }
            let dir = usize::from(!inbound);
            if reorder > 0.0 && self.held[dir].is_none() && self.rng.random_bool(reorder) {
                self.injected.reordered += 1;
                self.held[dir] = Some((now, bytes, peer));
                return;
            }
            self.deliver(inbound, &bytes, peer, now);
            // A held datagram goes out right after the one that overtook it.
            if let Some((_, b, p)) = self.held[dir].take() {
                self.deliver(inbound, &b, p, now);
            }
            return;
        }
        self.deliver(inbound, &bytes, peer, now);
    }

    fn next_release(&self) -> Option<Instant> {
        let d = self.delayed.iter().map(|d| d.0).min();
        let h = self
            .held
            .iter()
            .flatten()
            .map(|h| h.0 + 2 * self.period)
            .min();
        match (d, h) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// Deliver delayed datagrams that are due, and held ones nothing overtook for two ticks.
    fn release_due(&mut self, now: Instant) {
        let mut k = 0;
        while k < self.delayed.len() {
            if self.delayed[k].0 <= now {
                let (_, inbound, b, p) = self.delayed.swap_remove(k);
                self.deliver(inbound, &b, p, now);
            } else {
                k += 1;
            }
        }
        for dir in 0..2 {
            if self.held[dir]
                .as_ref()
                .is_some_and(|h| h.0 + 2 * self.period <= now)
            {
                let (_, b, p) = self.held[dir].take().expect("checked");
                self.deliver(dir == 0, &b, p, now);
            }
        }
    }

    fn deliver(&mut self, inbound: bool, bytes: &[u8], peer: SocketAddr, now: Instant) {
        if inbound {
            self.receive(bytes, peer, now);
        } else {
            let _ = self.socket.send_to(bytes, peer);
        }
    }

    fn send(&mut self, frame: &Frame, to: SocketAddr, now: Instant) {
        let bytes = frame.encode();
        self.inject(false, bytes, to, now);
    }

    /// Handle a datagram that reached the controller.
    fn receive(&mut self, bytes: &[u8], from: SocketAddr, now: Instant) {
        let frame = match Frame::decode(bytes) {
            Ok(f) => f,
            Err(e) => {
                self.rejected += 1;
                if matches!(e, protocol::DecodeError::Checksum { .. }) {
                    self.rejected_checksum += 1;
                }
                return;
            }
        };
        let ours =
            |s: &Option<Session>, id: u32| s.as_ref().is_some_and(|s| s.host == from && s.id == id);
        match frame {
            Frame::Hello(h) => {
                let id = match &self.session {
                    Some(s) if s.host == from => s.id,
                    Some(_) => {
                        self.foreign += 1;
                        return;
                    }
                    None => {
                        let id = self.rng.random::<u32>() | 1;
                        self.session = Some(Session {
                            host: from,
                            id,
                            started: now,
                            armed: false,
                        });
                        self.sessions += 1;
                        self.frozen = None;
                        id
                    }
                };
                let config = Frame::Config(protocol::Config {
                    session: id,
                    tick_period_us: (self.config.tick_period * 1e6).round() as u32,
                    cycle_us: (CONTROL_CYCLE * 1e6).round() as u32,
                    max_lost: self.config.max_lost_cycles,
                    capabilities: if self.config.report_lamp_position {
                        CAP_LAMP_POSITION
                    } else {
                        0
                    },
                    counts_per_rad: self.scale.counts_per_rad,
                    limits: self.limits,
                    max_step: self.max_step,
                    nonce: h.nonce,
                });
                self.send(&config, from, now);
            }
            Frame::Bye(b) => {
                if ours(&self.session, b.session) {
                    self.session = None;
                    self.pending = None;
                    self.session_ended = true;
                } else {
                    self.foreign += 1;
                }
            }
            Frame::Command(c) => {
                if !ours(&self.session, c.session) {
                    self.foreign += 1;
                    return;
                }
                // The first command from the host arms the watchdog, timely or not.
                if let Some(s) = &mut self.session {
                    s.armed = true;
                }
                if c.tick == self.tick && self.tick != 0 {
                    if self.pending.is_none() {
                        self.pending = Some(c);
                    }
                } else if c.tick < self.tick {
                    self.late_seen = true;
                    self.late_frames += 1;
                } else {
                    // Echoes a tick not yet sent: not a real answer.
                    self.rejected += 1;
                }
            }
            Frame::Config(_) | Frame::Feedback(_) => {
                // Controller frames sent to the controller: not ours to act on.
                self.rejected += 1;
            }
        }
    }

    /// One tick: apply the command (or hold), run the watchdog, advance the arm one control
    /// cycle; returns the feedback to send and where.
    fn step(&mut self, now: Instant) -> Option<(Vec<u8>, SocketAddr)> {
        let cmd = self.pending.take();
        let late = std::mem::take(&mut self.late_seen);
        let mut holding = false;
        if let Some(s) = &self.session {
            let t = now.duration_since(s.started).as_secs_f64();
            if self.config.faults.estop_at.is_some_and(|at| t >= at) {
                self.press_estop();
            }
        }
        let armed = self.session.as_ref().is_some_and(|s| s.armed);
        match cmd {
            Some(c) => {
                self.applied_tick = c.tick;
                self.consecutive_lost = 0;
                self.commands_applied += 1;
                self.lamp = c.lamp;
                self.apply(&c);
            }
            None => {
                holding = true;
                if armed {
                    self.lost_total += 1;
                    self.consecutive_lost = self.consecutive_lost.saturating_add(1);
                    if late {
                        self.late_total = self.late_total.saturating_add(1);
                    }
                    if self.consecutive_lost >= self.config.max_lost_cycles
                        && self.fault == FaultCode::None
                    {
                        self.latch(
                            if late {
                                FaultCode::CommandsLate
                            } else {
                                FaultCode::CommandsLost
                            },
                            0,
                        );
                    }
                }
            }
        }
        let setpoint = self.scale.to_rad(&self.setpoint);
        self.arm.cycle(&setpoint);
        self.tick = self.tick.wrapping_add(1).max(1);

        let (q, _) = self.arm.state();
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
        let s = self.session.as_ref()?;
        let (host, id) = (s.host, s.id);
        let frozen = self
            .config
            .faults
            .freeze_feedback_at
            .is_some_and(|at| now.duration_since(s.started).as_secs_f64() >= at);
        let encoders = self.scale.to_counts(&q).unwrap_or(self.setpoint);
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
            lost_total: self.lost_total,
            consecutive_lost: self.consecutive_lost,
            late_total: self.late_total,
        });
        let bytes = if frozen {
            self.frozen.get_or_insert_with(|| fb.encode()).clone()
        } else {
            fb.encode()
        };
        Some((bytes, host))
    }

    /// Apply a valid, timely command.
    fn apply(&mut self, c: &Command) {
        match c.mode {
            Mode::Reset => {
                if !self.estop {
                    self.fault = FaultCode::None;
                    self.fault_joint = 0;
                    self.hold_here();
                }
            }
            _ if self.fault != FaultCode::None => {}
            Mode::Hold => {}
            Mode::Stop => self.latch(FaultCode::HostStop, 0),
            Mode::Setpoint => {
                for k in 0..3 {
                    let [lo, hi] = self.limits[k];
                    if c.setpoint[k] < lo || c.setpoint[k] > hi {
                        self.latch(FaultCode::JointLimit, k as u8 + 1);
                        return;
                    }
                }
                for k in 0..3 {
                    let step = (c.setpoint[k] as i64 - self.setpoint[k] as i64).abs();
                    if step > self.max_step[k] as i64 {
                        self.latch(FaultCode::StepLimit, k as u8 + 1);
                        return;
                    }
                }
                self.setpoint = c.setpoint;
            }
        }
    }
}
