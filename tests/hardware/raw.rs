//! A protocol client without the host backend, to misbehave on purpose.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};
use visuomotor::hardware::protocol::{self, Command, Config, Feedback, Frame, Hello, Mode};

/// A protocol client without the host backend, to misbehave on purpose.
pub struct Raw {
    sock: UdpSocket,
    ctrl: SocketAddr,
    pub cfg: Config,
}

impl Raw {
    pub fn hello(ctrl: SocketAddr) -> Raw {
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        sock.set_read_timeout(Some(Duration::from_millis(50)))
            .unwrap();
        let nonce = 77;
        for _ in 0..20 {
            sock.send_to(&Frame::Hello(Hello { nonce }).encode(), ctrl)
                .unwrap();
            let end = Instant::now() + Duration::from_millis(200);
            let mut buf = [0u8; 256];
            while Instant::now() < end {
                if let Ok((n, _)) = sock.recv_from(&mut buf)
                    && let Ok(Frame::Config(cfg)) = Frame::decode(&buf[..n])
                {
                    return Raw { sock, ctrl, cfg };
                }
            }
        }
        panic!("no config from the emulator");
    }

    pub fn scale(&self) -> protocol::EncoderScale {
        protocol::EncoderScale {
            counts_per_rad: self.cfg.counts_per_rad,
        }
    }

    /// The newest feedback frame: those queued up are skipped (bounded wait).
    pub fn feedback(&self) -> Feedback {
        let mut buf = [0u8; 256];
        let end = Instant::now() + Duration::from_secs(2);
        let mut latest = None;
        while Instant::now() < end {
            self.sock.set_nonblocking(latest.is_some()).unwrap();
            match self.sock.recv_from(&mut buf) {
                Ok((n, _)) => {
                    if let Ok(Frame::Feedback(f)) = Frame::decode(&buf[..n]) {
                        latest = Some(f);
                    }
                }
                Err(_) if latest.is_some() => break,
                Err(_) => {}
            }
        }
        self.sock.set_nonblocking(false).unwrap();
        latest.expect("no feedback from the emulator")
    }

    pub fn command(&self, fb: &Feedback, mode: Mode, setpoint: [i32; 3]) -> Vec<u8> {
        Frame::Command(Command {
            session: self.cfg.session,
            tick: fb.tick,
            mode,
            lamp: true,
            setpoint,
        })
        .encode()
    }

    pub fn send(&self, bytes: &[u8]) {
        self.sock.send_to(bytes, self.ctrl).unwrap();
    }

    /// Answer `n` feedback frames with `f(feedback)`; returns the last feedback.
    pub fn answer(&self, n: usize, mut f: impl FnMut(&Feedback) -> (Mode, [i32; 3])) -> Feedback {
        let mut fb = self.feedback();
        for _ in 0..n {
            let (mode, sp) = f(&fb);
            self.send(&self.command(&fb, mode, sp));
            fb = self.feedback();
        }
        fb
    }
}

/// An answer in mode `m`: with the setpoint `sp` in `Setpoint` mode, with zeros in the others.
pub fn setpoint_of(m: Mode, sp: [i32; 3]) -> (Mode, [i32; 3]) {
    (m, if m == Mode::Setpoint { sp } else { [0; 3] })
}
