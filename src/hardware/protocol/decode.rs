//! Strict decoding: the length must be exactly that of the frame's kind, reserved bytes must be
//! zero, every enumerated field must hold a defined value and the checksum must match.

use super::fields::{FaultCode, Mode, Status};
use super::frame::{
    Bye, CAP_LAMP_POSITION, CRC_LEN, Command, Config, Feedback, Frame, HEADER_LEN, Hello, Kind,
    MAGIC, VERSION,
};
use crate::hardware::crc32;

/// Why bytes are not a valid frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("frame of {0} bytes is shorter than any frame")]
    Short(usize),
    #[error("bad magic number {0:02x?}")]
    Magic([u8; 4]),
    #[error("protocol version {got}, this host speaks version {VERSION}")]
    Version { got: u16 },
    #[error("unknown frame kind {0}")]
    Kind(u8),
    #[error("{kind:?} frame of {got} bytes, expected {want}")]
    Length { kind: Kind, got: usize, want: usize },
    #[error("checksum mismatch (frame says {stated:08x}, bytes give {computed:08x})")]
    Checksum { stated: u32, computed: u32 },
    #[error("invalid field {0}")]
    Field(&'static str),
}

impl Frame {
    /// Decode and validate one datagram.
    pub fn decode(bytes: &[u8]) -> Result<Frame, DecodeError> {
        if bytes.len() < HEADER_LEN + CRC_LEN {
            return Err(DecodeError::Short(bytes.len()));
        }
        let mut r = Reader { b: bytes, at: 0 };
        let magic = [bytes[0], bytes[1], bytes[2], bytes[3]];
        if magic != MAGIC {
            return Err(DecodeError::Magic(magic));
        }
        r.at = 4;
        let version = r.u16();
        if version != VERSION {
            return Err(DecodeError::Version { got: version });
        }
        let kind_byte = r.u8();
        let kind = Kind::from_u8(kind_byte).ok_or(DecodeError::Kind(kind_byte))?;
        if bytes.len() != kind.frame_len() {
            return Err(DecodeError::Length {
                kind,
                got: bytes.len(),
                want: kind.frame_len(),
            });
        }
        let body = bytes.len() - CRC_LEN;
        let stated = u32::from_le_bytes(bytes[body..].try_into().expect("4 bytes"));
        let computed = crc32(&bytes[..body]);
        if stated != computed {
            return Err(DecodeError::Checksum { stated, computed });
        }
        if r.u8() != 0 {
            return Err(DecodeError::Field("flags (must be 0)"));
        }
        let session = r.u32();
        let tick = r.u32();
        let frame = match kind {
            Kind::Hello => r.hello(session, tick)?,
            Kind::Config => r.config(session, tick)?,
            Kind::Feedback => r.feedback(session, tick)?,
            Kind::Command => r.command(session, tick)?,
            Kind::Bye => {
                if tick != 0 {
                    return Err(DecodeError::Field("bye.tick (must be 0)"));
                }
                Frame::Bye(Bye { session })
            }
        };
        debug_assert_eq!(r.at, body);
        Ok(frame)
    }
}

/// The bodies of the frames, after the header (`session` and `tick` are the header's).
impl Reader<'_> {
    fn hello(&mut self, session: u32, tick: u32) -> Result<Frame, DecodeError> {
        let nonce = self.u32();
        if self.u32() != 0 {
            return Err(DecodeError::Field("hello.reserved"));
        }
        if session != 0 || tick != 0 {
            return Err(DecodeError::Field("hello.session/tick (must be 0)"));
        }
        Ok(Frame::Hello(Hello { nonce }))
    }

    fn config(&mut self, session: u32, tick: u32) -> Result<Frame, DecodeError> {
        let tick_period_us = self.u32();
        let cycle_us = self.u32();
        let max_lost = self.u16();
        let capabilities = self.u16();
        let counts_per_rad = [self.f64(), self.f64(), self.f64()];
        let mut limits = [[0i32; 2]; 3];
        for l in &mut limits {
            *l = [self.i32(), self.i32()];
        }
        let max_step = self.i32s();
        let nonce = self.u32();
        if tick_period_us == 0 || cycle_us == 0 {
            return Err(DecodeError::Field("config.tick_period_us/cycle_us"));
        }
        if max_lost == 0 {
            return Err(DecodeError::Field("config.max_lost"));
        }
        if capabilities & !CAP_LAMP_POSITION != 0 {
            return Err(DecodeError::Field("config.capabilities"));
        }
        if !counts_per_rad.iter().all(|c| c.is_finite() && *c > 0.0) {
            return Err(DecodeError::Field("config.counts_per_rad"));
        }
        if !limits.iter().all(|[lo, hi]| lo < hi) {
            return Err(DecodeError::Field("config.limits"));
        }
        if !max_step.iter().all(|s| *s > 0) {
            return Err(DecodeError::Field("config.max_step"));
        }
        if tick != 0 {
            return Err(DecodeError::Field("config.tick (must be 0)"));
        }
        Ok(Frame::Config(Config {
            session,
            tick_period_us,
            cycle_us,
            max_lost,
            capabilities,
            counts_per_rad,
            limits,
            max_step,
            nonce,
        }))
    }

    fn feedback(&mut self, session: u32, tick: u32) -> Result<Frame, DecodeError> {
        let encoders = self.i32s();
        let setpoint = self.i32s();
        let lamp_um = self.i32s();
        let status = Status(self.u16());
        if status.0 & !Status::DEFINED != 0 {
            return Err(DecodeError::Field("feedback.status (undefined bits)"));
        }
        let fault = FaultCode::from_u8(self.u8()).ok_or(DecodeError::Field("feedback.fault"))?;
        let fault_joint = self.u8();
        if fault_joint > 3 {
            return Err(DecodeError::Field("feedback.fault_joint"));
        }
        Ok(Frame::Feedback(Feedback {
            session,
            tick,
            encoders,
            setpoint,
            lamp_um,
            status,
            fault,
            fault_joint,
            applied_tick: self.u32(),
            lost_total: self.u32(),
            consecutive_lost: self.u16(),
            late_total: self.u16(),
        }))
    }

    fn command(&mut self, session: u32, tick: u32) -> Result<Frame, DecodeError> {
        let setpoint = self.i32s();
        let mode = Mode::from_u8(self.u8()).ok_or(DecodeError::Field("command.mode"))?;
        let lamp = match self.u8() {
            0 => false,
            1 => true,
            _ => return Err(DecodeError::Field("command.lamp")),
        };
        if self.u16() != 0 {
            return Err(DecodeError::Field("command.reserved"));
        }
        if mode != Mode::Setpoint && setpoint != [0; 3] {
            return Err(DecodeError::Field(
                "command.setpoint (must be 0 unless mode 0)",
            ));
        }
        Ok(Frame::Command(Command {
            session,
            tick,
            mode,
            lamp,
            setpoint,
        }))
    }
}

/// Reads fields from a buffer whose length was checked against the frame kind.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let v: [u8; N] = self.b[self.at..self.at + N]
            .try_into()
            .expect("length checked");
        self.at += N;
        v
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take())
    }
    fn i32s(&mut self) -> [i32; 3] {
        [self.i32(), self.i32(), self.i32()]
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}
