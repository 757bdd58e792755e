//! Lenient decoding for the misbehaviours that accept frames a receiver must drop: the bytes
//! are patched so that the rule they break no longer shows, then decoded strictly.

use super::controller::Emulator;
use super::misbehave::Misbehaviour as M;
use crate::hardware::crc32;
use crate::hardware::protocol::{CRC_LEN, DecodeError, Frame, HEADER_LEN, Kind, MAGIC, VERSION};

/// The misbehaviours that change how datagrams are decoded.
const LENIENT: [M; 12] = [
    M::IgnoreCrc,
    M::IgnoreMagic,
    M::IgnoreVersion,
    M::IgnoreLength,
    M::AcceptUnknownKind,
    M::IgnoreFlags,
    M::IgnoreReserved,
    M::AcceptBadMode,
    M::AcceptBadLamp,
    M::AcceptHoldSetpoint,
    M::AcceptBadHello,
    M::AcceptBadBye,
];

impl Emulator {
    /// Decode a datagram: strictly, unless a misbehaviour makes the emulator overlook a rule.
    pub(super) fn decode(&self, bytes: &[u8]) -> Result<Frame, DecodeError> {
        if !LENIENT.iter().any(|m| self.mis(*m)) || bytes.len() < HEADER_LEN + CRC_LEN {
            return Frame::decode(bytes);
        }
        let mut b = bytes.to_vec();
        let body = b.len() - CRC_LEN;
        let crc_ok = crc32(&b[..body]).to_le_bytes() == b[body..];
        if !crc_ok && !self.mis(M::IgnoreCrc) && !self.mis(M::IgnoreLength) {
            return Frame::decode(bytes);
        }
        if self.mis(M::IgnoreMagic) {
            b[..4].copy_from_slice(&MAGIC);
        }
        if self.mis(M::IgnoreVersion) {
            b[4..6].copy_from_slice(&VERSION.to_le_bytes());
        }
        if self.mis(M::AcceptUnknownKind) && !(1..=5).contains(&b[6]) {
            b[6] = Kind::Command as u8;
        }
        if self.mis(M::IgnoreFlags) {
            b[7] = 0;
        }
        let kind = match b[6] {
            1 => Kind::Hello,
            4 => Kind::Command,
            5 => Kind::Bye,
            _ => return Frame::decode(bytes),
        };
        if self.mis(M::IgnoreLength) {
            b.truncate(body.min(kind.frame_len() - CRC_LEN));
            b.resize(kind.frame_len() - CRC_LEN, 0);
        } else {
            b.truncate(body);
        }
        if b.len() != kind.frame_len() - CRC_LEN {
            return Frame::decode(bytes);
        }
        self.patch_fields(kind, &mut b);
        Frame::decode(&seal(b))
    }

    /// Patch the fields of a host frame body (CRC removed) that the misbehaviours overlook.
    fn patch_fields(&self, kind: Kind, b: &mut [u8]) {
        match kind {
            Kind::Hello => {
                if self.mis(M::IgnoreReserved) {
                    b[20..24].fill(0);
                }
                if self.mis(M::AcceptBadHello) {
                    b[8..16].fill(0);
                }
            }
            Kind::Bye => {
                if self.mis(M::AcceptBadBye) {
                    b[12..16].fill(0);
                }
            }
            _ => {
                if self.mis(M::IgnoreReserved) {
                    b[30..32].fill(0);
                }
                if self.mis(M::AcceptBadMode) && b[28] > 3 {
                    // An undefined mode taken as a hold (its setpoint ignored).
                    b[28] = 1;
                    b[16..28].fill(0);
                }
                if self.mis(M::AcceptBadLamp) && b[29] > 1 {
                    b[29] = 1;
                }
                if self.mis(M::AcceptHoldSetpoint) && b[28] != 0 {
                    b[16..28].fill(0);
                }
            }
        }
    }
}

/// A frame body with its CRC appended.
fn seal(mut b: Vec<u8>) -> Vec<u8> {
    let crc = crc32(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}
