//! Encoding: a frame to its fixed-size little-endian bytes, CRC-32 last.

use super::frame::{Frame, MAGIC, VERSION};
use crate::hardware::crc32;

impl Frame {
    /// Encode to the frame's fixed size, CRC included.
    pub fn encode(&self) -> Vec<u8> {
        let kind = self.kind();
        let mut w = Writer(Vec::with_capacity(kind.frame_len()));
        let (session, tick) = match self {
            Frame::Hello(_) => (0, 0),
            Frame::Config(c) => (c.session, 0),
            Frame::Feedback(f) => (f.session, f.tick),
            Frame::Command(c) => (c.session, c.tick),
            Frame::Bye(b) => (b.session, 0),
        };
        w.0.extend_from_slice(&MAGIC);
        w.u16(VERSION);
        w.u8(kind as u8);
        w.u8(0);
        w.u32(session);
        w.u32(tick);
        match self {
            Frame::Hello(h) => {
                w.u32(h.nonce);
                w.u32(0);
            }
            Frame::Config(c) => {
                w.u32(c.tick_period_us);
                w.u32(c.cycle_us);
                w.u16(c.max_lost);
                w.u16(c.capabilities);
                for v in c.counts_per_rad {
                    w.f64(v);
                }
                for [lo, hi] in c.limits {
                    w.i32(lo);
                    w.i32(hi);
                }
                w.i32s(&c.max_step);
                w.u32(c.nonce);
            }
            Frame::Feedback(f) => {
                w.i32s(&f.encoders);
                w.i32s(&f.setpoint);
                w.i32s(&f.lamp_um);
                w.u16(f.status.0);
                w.u8(f.fault as u8);
                w.u8(f.fault_joint);
                w.u32(f.applied_tick);
                w.u32(f.lost_total);
                w.u16(f.consecutive_lost);
                w.u16(f.late_total);
            }
            Frame::Command(c) => {
                w.i32s(&c.setpoint);
                w.u8(c.mode as u8);
                w.u8(c.lamp as u8);
                w.u16(0);
            }
            Frame::Bye(_) => {}
        }
        let crc = crc32(&w.0);
        w.u32(crc);
        debug_assert_eq!(w.0.len(), kind.frame_len());
        w.0
    }
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn i32s(&mut self, v: &[i32; 3]) {
        for x in v {
            self.i32(*x);
        }
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}
