//! The emulated controller's state, how it is built, its latched faults, and its status (built
//! here, from its counts kept as one [`EmulatorCounts`]).

use super::config::EmulatorConfig;
use super::error::EmulatorError;
use super::misbehave::Misbehaviour;
use super::status::{EmulatorCounts, EmulatorStatus, TickRecord};
use crate::hardware::CycleTimer;
use crate::hardware::protocol::{Command, EncoderScale, FaultCode, Status};
use crate::robot::rest_pose;
use crate::robot::trajectory::CONTROL_CYCLE;
use crate::robot::{ArmModel, Joints, MotionLimits};
use crate::safety::{SafetyChecker, SafetyConfig};
use crate::sim::RapierArm;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// The controller emulator.
pub struct Emulator {
    pub(super) config: EmulatorConfig,
    pub(super) socket: UdpSocket,
    pub(super) addr: SocketAddr,
    pub(super) arm: RapierArm,
    pub(super) scale: EncoderScale,
    pub(super) limits: [[i32; 2]; 3],
    pub(super) max_step: [i32; 3],
    pub(super) period: Duration,
    pub(super) rng: ChaCha8Rng,
    /// Draws the session ids: from the OS unless `session_seed` is set.
    pub(super) session_rng: ChaCha8Rng,
    /// Tick of the last feedback sent (the tick a command must echo).
    pub(super) tick: u32,
    pub(super) session: Option<Session>,
    pub(super) session_ended: bool,
    /// Command for the current tick and whether a stale one was seen.
    pub(super) pending: Option<Command>,
    pub(super) late_seen: bool,
    pub(super) setpoint: [i32; 3],
    pub(super) fault: FaultCode,
    pub(super) fault_joint: u8,
    pub(super) estop: bool,
    pub(super) lamp: bool,
    pub(super) applied_tick: u32,
    /// The setpoint at the start (the counts' `max_setpoint_travel` is measured from it).
    pub(super) start_setpoint: [i32; 3],
    /// What the emulator counted: the part of its status it keeps as one value.
    pub(super) counts: EmulatorCounts,
    pub(super) frozen: Option<Vec<u8>>,
    /// Delayed datagrams: (release time, inbound?, bytes, peer).
    pub(super) delayed: Vec<(Instant, bool, Vec<u8>, SocketAddr)>,
    /// Datagrams held back for reordering, per direction (0 inbound, 1 outbound).
    pub(super) held: [Option<(Instant, Vec<u8>, SocketAddr)>; 2],
    pub(super) last_status: Status,
    pub(super) timer: CycleTimer,
    pub(super) last_record: Option<TickRecord>,
}

/// The session of the host that said hello.
pub(super) struct Session {
    pub(super) host: SocketAddr,
    pub(super) id: u32,
    pub(super) started: Instant,
    pub(super) armed: bool,
}

/// The rapier arm at the configured start pose, and the joint limits (rad) the controller
/// enforces.
fn build_arm(config: &EmulatorConfig) -> Result<(RapierArm, [(f64, f64); 3]), EmulatorError> {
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
    let arm = RapierArm::new(
        model,
        SafetyChecker::new(SafetyConfig::default()),
        MotionLimits::default(),
        config.servo,
        start,
    )?;
    Ok((arm, limits_rad))
}

/// The socket bound to `listen`, and the address it got.
fn bind(listen: SocketAddr) -> Result<(UdpSocket, SocketAddr), EmulatorError> {
    let socket = UdpSocket::bind(listen).map_err(|source| EmulatorError::Bind {
        addr: listen,
        source,
    })?;
    let addr = socket.local_addr().map_err(|source| EmulatorError::Bind {
        addr: listen,
        source,
    })?;
    Ok((socket, addr))
}

impl Emulator {
    /// Build the arm and bind the socket (not yet serving).
    pub fn new(config: EmulatorConfig) -> Result<Emulator, EmulatorError> {
        let listen = config.validate()?;
        let (arm, limits_rad) = build_arm(&config)?;
        let scale = EncoderScale {
            counts_per_rad: config.counts_per_rad,
        };
        let limits = scale.limits_to_counts(&limits_rad);
        let max_step = std::array::from_fn(|k| {
            ((config.max_joint_speed[k] * CONTROL_CYCLE * config.counts_per_rad[k]).floor() as i32)
                .max(1)
        });
        let (socket, addr) = bind(listen)?;
        let setpoint = clamp_counts(
            scale
                .to_counts(&arm.state().0)
                .expect("start pose in range"),
            &limits,
        );
        let period = Duration::from_secs_f64(config.tick_period);
        let rng = ChaCha8Rng::seed_from_u64(config.faults.seed);
        let session_rng = match config.session_seed {
            Some(seed) => ChaCha8Rng::seed_from_u64(seed),
            None => rand::make_rng::<ChaCha8Rng>(),
        };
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
            session_rng,
            tick: config.start_tick,
            session: None,
            session_ended: false,
            pending: None,
            late_seen: false,
            setpoint,
            fault: FaultCode::None,
            fault_joint: 0,
            estop: false,
            lamp: true,
            applied_tick: 0,
            start_setpoint: setpoint,
            counts: EmulatorCounts::default(),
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

    /// The state after the latest tick: the counts as they are, with the arm's joints, the
    /// setpoint, the status word and the latched fault.
    pub(super) fn status(&self) -> EmulatorStatus {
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
            counts: self.counts,
        }
    }

    pub(super) fn press_estop(&mut self) {
        if !self.estop {
            self.estop = true;
            self.latch(FaultCode::EStop, 0);
        }
    }

    /// Whether the emulator breaks rule `m` on purpose.
    pub(super) fn mis(&self, m: Misbehaviour) -> bool {
        self.config.misbehave.contains(&m)
    }

    /// Latch a fault and stop: the servos hold the measured position. The first fault latched
    /// stays until a reset; only the e-stop replaces it (the fault precedence).
    pub(super) fn latch(&mut self, code: FaultCode, joint: u8) {
        if self.fault == FaultCode::None
            || code == FaultCode::EStop
            || self.mis(Misbehaviour::Relatch)
        {
            self.fault = code;
            self.fault_joint = joint;
        }
        self.hold_here();
    }

    /// Hold the measured position, clamped into the joint limits: an arm at rest one count
    /// beyond a limit (it tracked a setpoint exactly at the limit) must not be left with a
    /// setpoint outside it, or the next move from the encoders would fault (issue 18, point 3).
    pub(super) fn hold_here(&mut self) {
        if let Some(c) = self.scale.to_counts(&self.arm.state().0) {
            self.setpoint = if self.mis(Misbehaviour::ResetNoClamp) {
                c
            } else {
                clamp_counts(c, &self.limits)
            };
        }
    }
}

/// Counts clamped into the limits `[lo, hi]` of each joint.
pub(super) fn clamp_counts(c: [i32; 3], limits: &[[i32; 2]; 3]) -> [i32; 3] {
    std::array::from_fn(|k| c[k].clamp(limits[k][0], limits[k][1]))
}
