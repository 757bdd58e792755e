//! The host backend: [`HardwareRig`] drives a controller over the protocol and implements
//! [`Rig`], so the experiment runs on a real arm as on the simulators.
//!
//! Like RCCL/RCI in the paper it has two halves. A *control task* (a thread of its own, see
//! `control.rs`) owns the socket: it answers every feedback frame with a command echoing its
//! tick, steps the current move's setpoints (from the same
//! [`crate::robot::trajectory::Trajectory`] as the simulators), runs the safety watchdog on every
//! encoder reading, and turns every protocol fault into a [`LinkError`]. The *planning task* (the
//! caller of [`Rig::execute`]) hands it a checked motion and waits for the result. Between moves
//! the control task keeps answering with "hold", so the controller's watchdog stays fed however
//! long the experiment thinks.

use super::LampSource;
use super::config::HardwareConfig;
use super::control::ControlTask;
use super::error::LinkError;
use super::handshake;
use super::info::{ControllerInfo, link_timeout};
use super::protocol::{FaultCode, Status, tick_delta};
use super::reading::Reading;
use super::shared::{Job, MoveJob, Shared, State};
use super::stats::LinkStats;
use super::timing::TimingReport;
use crate::rig::{MoveReport, Rig, RigError, verify_fresh};
use crate::robot::{ArmModel, GeometryChange, Joints, MotionLimits, Segment};
use crate::safety::{CheckedMotion, SafetyChecker};
use crate::validate::ConfigError;
use nalgebra::Point3;
use std::net::UdpSocket;
use std::sync::Arc;
use std::time::{Duration, Instant};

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

/// The trajectory's steps must fit the controller's step limit, or it would refuse them.
/// (At `speed_scale` < 1 the steps are that much smaller.)
fn check_step_limits(
    limits: &MotionLimits,
    info: &ControllerInfo,
    speed_scale: f64,
) -> Result<(), LinkError> {
    for k in 0..3 {
        let step = limits.max_velocity[k] * info.cycle * speed_scale;
        if step > info.max_step[k] {
            return Err(LinkError::Config(ConfigError::new(
                format!("motion.max_velocity[{k}]"),
                format!(
                    "{} rad/s gives {step:.4} rad per {} s cycle, beyond the controller's step limit {:.4} rad",
                    limits.max_velocity[k], info.cycle, info.max_step[k]
                ),
            )));
        }
    }
    Ok(())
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
            .map_err(|e| LinkError::Config(e.under("hardware")))?;
        let socket =
            UdpSocket::bind(bind).map_err(|e| LinkError::io(&format!("bind {bind}"), e))?;
        let c = handshake::hello(&socket, controller, config)?;
        let info = ControllerInfo::from_config(controller, &c);
        check_step_limits(&limits, &info, config.speed_scale)?;
        let shared = Arc::new(Shared::new(info.tick_period));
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
            .map_err(|e| LinkError::io("start the control thread", e))?;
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
            _ => Err(s.error.clone().unwrap_or(LinkError::Closed).into()),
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
                return Err(e.clone().into());
            }
            s.reset = true;
        }
        let seen_tick = self.reading()?.tick;
        let r = self.wait_for(self.link_timeout(), |s| {
            s.latest.is_some_and(|r| {
                tick_delta(seen_tick, r.tick) > 1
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
            Err(e) => Err(s.error.clone().map(RigError::from).unwrap_or(e)),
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
                return Err(s.error.clone().unwrap_or(LinkError::Closed).into());
            }
            let Some(left) = end.checked_duration_since(Instant::now()) else {
                return Err(LinkError::Timeout {
                    waited_s: timeout.as_secs_f64(),
                }
                .into());
            };
            s = self
                .shared
                .changed
                .wait_timeout(s, left)
                .unwrap_or_else(|p| p.into_inner())
                .0;
        }
    }

    /// The controller's limits may be narrower than the model's: refuse a target beyond them
    /// before moving. The path is a straight line in joint space, so its ends decide.
    fn check_controller_limits(&self, to: &Joints) -> Result<(), LinkError> {
        for (k, &(lo, hi)) in self.info.joint_limits.iter().enumerate() {
            let v = to[k];
            if !(v >= lo && v <= hi) {
                return Err(LinkError::LimitViolation {
                    joint: k as u8 + 1,
                    reason: format!(
                        "target {:.3} deg outside the controller's limits [{:.3}, {:.3}] deg (refused by the host, nothing sent)",
                        v.to_degrees(),
                        lo.to_degrees(),
                        hi.to_degrees()
                    ),
                });
            }
        }
        Ok(())
    }
}

impl Drop for HardwareRig {
    fn drop(&mut self) {
        self.shutdown();
    }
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
            return Err(e.into());
        }
        verify_fresh(&self.model, &r.joints, motion)?;
        let traj = *motion.trajectory();
        self.check_controller_limits(&traj.to)?;
        // At speed_scale s the setpoints of the planned trajectory are spread over 1/s times as
        // many cycles.
        let n = (traj.duration() / (self.info.cycle * self.config.speed_scale)).ceil() as usize;
        self.shared.lock().job = Job::Move(MoveJob::new(traj, n));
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
            _ => Err(waited.err().unwrap_or(LinkError::Closed.into())),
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
