//! The session with the host: a hello opens it (and is answered with the config frame), a bye
//! closes it, and of the commands only those of the session's host and id, echoing the current
//! tick, are taken; every other frame is counted and ignored.

use super::controller::{Emulator, Session};
use super::misbehave::Misbehaviour as M;
use crate::hardware::protocol::{self, CAP_LAMP_POSITION, Command, Frame, Hello, tick_delta};
use crate::robot::trajectory::CONTROL_CYCLE;
use rand::RngExt;
use std::net::SocketAddr;
use std::time::Instant;

impl Emulator {
    /// Handle a datagram that reached the controller.
    pub(super) fn receive(&mut self, bytes: &[u8], from: SocketAddr, now: Instant) {
        let frame = match self.decode(bytes) {
            Ok(f) => f,
            Err(e) => {
                self.counts.rejected_frames += 1;
                if matches!(e, protocol::DecodeError::Checksum { .. }) {
                    self.counts.rejected_checksum += 1;
                }
                return;
            }
        };
        match frame {
            Frame::Hello(h) => self.on_hello(&h, from, now),
            Frame::Bye(b) => {
                if self.is_ours(from, b.session) {
                    self.session = None;
                    self.pending = None;
                    self.session_ended = true;
                } else {
                    self.counts.foreign_frames += 1;
                }
            }
            Frame::Command(c) => self.on_command(c, from),
            Frame::Config(_) | Frame::Feedback(_) => {
                // Controller frames sent to the controller: not ours to act on.
                self.counts.rejected_frames += 1;
            }
        }
    }

    /// Whether a frame from `from` with session id `id` belongs to the current session.
    fn is_ours(&self, from: SocketAddr, id: u32) -> bool {
        self.session.as_ref().is_some_and(|s| {
            (s.host == from || self.mis(M::AcceptOtherAddress))
                && (s.id == id || self.mis(M::AcceptOtherSession))
        })
    }

    /// A hello: open a session if none is open (a repeated hello of the session's host is
    /// answered again), and send the config frame.
    fn on_hello(&mut self, h: &Hello, from: SocketAddr, now: Instant) {
        let id = match &self.session {
            Some(s) if s.host == from => s.id,
            Some(_) => {
                self.counts.foreign_frames += 1;
                return;
            }
            None => {
                // From its own RNG (the OS's randomness unless a test seeds it), not from the
                // fault injection's seeded one (issue 18, point 7).
                let id = if self.mis(M::FixedSession) {
                    0xa79a_3b6d
                } else {
                    self.session_rng.random::<u32>() | 1
                };
                self.session = Some(Session {
                    host: from,
                    id,
                    started: now,
                    armed: false,
                });
                self.counts.sessions += 1;
                self.frozen = None;
                // The counters are the session's; the tick, the lamp and a latched fault carry
                // over from the last session.
                self.applied_tick = 0;
                self.counts.lost_total = 0;
                self.counts.late_total = 0;
                self.counts.consecutive_lost = 0;
                self.pending = None;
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

    /// A command: taken for this tick if it echoes the tick and none was taken yet (the first
    /// wins); one that echoes an older tick is late, one that echoes a tick not yet sent is
    /// dropped. Ticks compare across the wrap-around (`tick_delta`).
    fn on_command(&mut self, c: Command, from: SocketAddr) {
        if !self.is_ours(from, c.session) {
            self.counts.foreign_frames += 1;
            return;
        }
        // The first command from the host arms the watchdog, timely or not.
        if let Some(s) = &mut self.session {
            s.armed = true;
        }
        let age = tick_delta(c.tick, self.tick);
        if age == 0 && self.tick != 0 {
            if self.pending.is_none() || self.mis(M::LastCommandWins) {
                self.pending = Some(c);
            }
        } else if age > 0 || c.tick == 0 {
            self.late_seen = true;
            self.counts.late_frames += 1;
            if self.mis(M::AcceptStaleTick) && self.pending.is_none() {
                self.pending = Some(c);
            }
        } else {
            // Echoes a tick not yet sent: not a real answer.
            self.counts.rejected_frames += 1;
            if self.mis(M::AcceptFutureTick) && self.pending.is_none() {
                self.pending = Some(c);
            }
        }
    }
}
