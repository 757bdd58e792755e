//! Fault injection on the datagrams in both directions: drop, corrupt, delay or reorder them at
//! the configured rates, with draws from the emulator's seeded ChaCha8 RNG, then deliver them
//! (inbound: to the decoder; outbound: to the socket). What it did is counted in the status's
//! [`super::InjectedFaults`].

use super::controller::Emulator;
use super::faults::FaultDirection;
use crate::hardware::protocol::Frame;
use rand::RngExt;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

impl Emulator {
    /// Pass a datagram through fault injection, then deliver it (inbound: to the decoder;
    /// outbound: to the socket).
    pub(super) fn inject(
        &mut self,
        inbound: bool,
        mut bytes: Vec<u8>,
        peer: SocketAddr,
        now: Instant,
    ) {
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
                self.counts.injected.dropped += 1;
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
                self.counts.injected.corrupted += 1;
            }
            if delay > 0.0 && self.rng.random_bool(delay) {
                self.counts.injected.delayed += 1;
                let release = now + Duration::from_secs_f64(self.config.faults.delay);
                self.delayed.push((release, inbound, bytes, peer));
                return;
            }
            let dir = usize::from(!inbound);
            if reorder > 0.0 && self.held[dir].is_none() && self.rng.random_bool(reorder) {
                self.counts.injected.reordered += 1;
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

    pub(super) fn next_release(&self) -> Option<Instant> {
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
    pub(super) fn release_due(&mut self, now: Instant) {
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

    pub(super) fn deliver(&mut self, inbound: bool, bytes: &[u8], peer: SocketAddr, now: Instant) {
        if inbound {
            self.receive(bytes, peer, now);
        } else {
            let _ = self.socket.send_to(bytes, peer);
        }
    }

    pub(super) fn send(&mut self, frame: &Frame, to: SocketAddr, now: Instant) {
        let bytes = frame.encode();
        self.inject(false, bytes, to, now);
    }
}
