//! The suite's protocol client: its own socket (and a second one, for frames from another
//! address), the session, the latest feedback, and the steps the checks are made of.

use super::report::{CheckOutcome, Verdict};
use super::{ConformanceOptions, MotionBox};
use crate::hardware::crc32;
use crate::hardware::protocol::{self, Command, Config, FaultCode, Feedback, Frame, Mode};
use crate::hardware::{HardwareConfig, LinkError};
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// A check: `Ok` passes, `Err(why)` fails, `Err("skip: why")` is skipped.
pub(super) type Check = fn(&mut Probe) -> Result<(), String>;

/// The suite's protocol client.
pub(super) struct Probe {
    sock: UdpSocket,
    /// A second socket: frames from another address than the session's host.
    pub(super) other: UdpSocket,
    ctrl: SocketAddr,
    pub(super) cfg: Config,
    /// The latest feedback, not yet answered.
    fb: Option<Feedback>,
    /// Nonces of the config frames seen (ours and the other socket's).
    pub(super) configs: Vec<u32>,
    pub(super) motion: Option<MotionBox>,
    /// The lamp every command carries.
    pub(super) lamp: bool,
    hello_config: HardwareConfig,
}

/// `bytes` with its CRC recomputed (after a field was changed on purpose).
pub(super) fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    let body = bytes.len() - 4;
    let crc = crc32(&bytes[..body]);
    bytes[body..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

impl Probe {
    /// Bind, say hello and wait for the first feedback.
    pub(super) fn open(opts: &ConformanceOptions) -> Result<Probe, LinkError> {
        let bind = |a: SocketAddr| UdpSocket::bind(a).map_err(|e| LinkError::io("bind", e));
        let (sock, other) = (bind(opts.bind)?, bind(opts.bind)?);
        let hello_config = HardwareConfig {
            controller: opts.controller.to_string(),
            ..HardwareConfig::default()
        };
        let cfg = crate::hardware::handshake::hello(&sock, opts.controller, &hello_config)?;
        Ok(Probe {
            sock,
            other,
            ctrl: opts.controller,
            cfg,
            fb: None,
            configs: Vec::new(),
            motion: opts.motion,
            lamp: true,
            hello_config,
        })
    }

    /// The controller's tick period.
    pub(super) fn period(&self) -> Duration {
        Duration::from_micros(self.cfg.tick_period_us as u64)
    }

    /// How long to wait for the next feedback.
    fn patience(&self) -> Duration {
        self.period() * 4 + Duration::from_millis(60)
    }

    /// Wait up to `timeout` for a feedback frame of the session: the newest one queued. Config
    /// frames seen on the way are noted.
    pub(super) fn recv(&mut self, timeout: Duration) -> Option<Feedback> {
        let end = Instant::now() + timeout;
        let mut buf = [0u8; 256];
        let mut got = None;
        loop {
            let wait = if got.is_some() {
                Duration::from_micros(1)
            } else {
                end.checked_duration_since(Instant::now())?
            };
            let _ = self.sock.set_nonblocking(got.is_some());
            if got.is_none() {
                let _ = self
                    .sock
                    .set_read_timeout(Some(wait.max(Duration::from_micros(100))));
            }
            match self.sock.recv_from(&mut buf) {
                Ok((n, from)) if from == self.ctrl => match Frame::decode(&buf[..n]) {
                    Ok(Frame::Feedback(f)) if f.session == self.cfg.session => got = Some(f),
                    Ok(Frame::Config(c)) => self.configs.push(c.nonce),
                    _ => {}
                },
                Ok(_) => {}
                Err(_) if got.is_some() => {
                    let _ = self.sock.set_nonblocking(false);
                    return got;
                }
                Err(_) => {
                    if Instant::now() >= end {
                        return None;
                    }
                }
            }
        }
    }

    /// Configs that reached the other socket within `timeout`.
    pub(super) fn other_configs(&self, timeout: Duration) -> usize {
        let _ = self.other.set_read_timeout(Some(timeout));
        let mut buf = [0u8; 256];
        let mut n = 0;
        while let Ok((len, _)) = self.other.recv_from(&mut buf) {
            if matches!(Frame::decode(&buf[..len]), Ok(Frame::Config(_))) {
                n += 1;
            }
        }
        n
    }

    /// The next feedback (the newest queued), unanswered.
    pub(super) fn next(&mut self) -> Result<Feedback, String> {
        self.fb = self.recv(self.patience());
        self.fb
            .ok_or_else(|| "no feedback from the controller".to_string())
    }

    /// The latest feedback (waiting for one if there is none).
    pub(super) fn current(&mut self) -> Result<Feedback, String> {
        match self.fb {
            Some(f) => Ok(f),
            None => self.next(),
        }
    }

    /// A command frame of the session.
    pub(super) fn command(&self, tick: u32, mode: Mode, sp: [i32; 3]) -> Vec<u8> {
        Frame::Command(Command {
            session: self.cfg.session,
            tick,
            mode,
            lamp: self.lamp,
            setpoint: sp,
        })
        .encode()
    }

    pub(super) fn send(&self, bytes: &[u8]) {
        let _ = self.sock.send_to(bytes, self.ctrl);
    }

    pub(super) fn send_other(&self, bytes: &[u8]) {
        let _ = self.other.send_to(bytes, self.ctrl);
    }

    /// Answer the latest feedback with `bytes` (already sent by the caller if empty); the next.
    pub(super) fn answer_bytes(&mut self, bytes: &[u8]) -> Result<Feedback, String> {
        self.current()?;
        if !bytes.is_empty() {
            self.send(bytes);
        }
        self.next()
    }

    /// Answer the latest feedback with `mode` and `sp`; the next feedback.
    pub(super) fn answer(&mut self, mode: Mode, sp: [i32; 3]) -> Result<Feedback, String> {
        let f = self.current()?;
        let b = self.command(f.tick, mode, sp);
        self.answer_bytes(&b)
    }

    /// Answer `n` feedbacks with holds; the last feedback.
    pub(super) fn hold(&mut self, n: usize) -> Result<Feedback, String> {
        let mut f = self.current()?;
        for _ in 0..n {
            f = self.answer(Mode::Hold, [0; 3])?;
        }
        Ok(f)
    }

    /// Say hello again (after the session ended); the first feedback.
    pub(super) fn rehello(&mut self) -> Result<Feedback, String> {
        self.cfg = crate::hardware::handshake::hello(&self.sock, self.ctrl, &self.hello_config)
            .map_err(|e| format!("no new session: {e}"))?;
        self.fb = None;
        self.next()
    }

    /// A session with no fault latched, the lamp on, answered for a few ticks; its feedback.
    pub(super) fn heal(&mut self) -> Result<Feedback, String> {
        self.lamp = true;
        if self.next().is_err() {
            self.rehello()?;
        }
        for _ in 0..20 {
            let f = self.current()?;
            if f.fault == FaultCode::None {
                return self.hold(3);
            }
            self.answer(Mode::Reset, [0; 3])?;
        }
        Err("the fault does not clear on reset (is the e-stop pressed?)".into())
    }

    /// Run one check after healing the session.
    pub(super) fn run_check(
        &mut self,
        id: &'static str,
        what: &'static str,
        f: Check,
    ) -> CheckOutcome {
        let verdict = match self.heal() {
            Err(e) => Verdict::Fail(format!("could not start: {e}")),
            Ok(_) => match f(self) {
                Ok(()) => Verdict::Pass,
                Err(e) => match e.strip_prefix("skip: ") {
                    Some(why) => Verdict::Skipped(why.to_string()),
                    None => Verdict::Fail(e),
                },
            },
        };
        CheckOutcome { id, what, verdict }
    }

    /// End the session.
    pub(super) fn bye(&mut self) {
        self.send(
            &Frame::Bye(protocol::Bye {
                session: self.cfg.session,
            })
            .encode(),
        );
        self.fb = None;
    }
}
