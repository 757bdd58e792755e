//! The session's opening: hellos to the controller until its config frame answers, as in
//! `docs/protocol.md` ("Hello", "Config").

use super::config::HardwareConfig;
use super::error::LinkError;
use super::protocol::{self, Frame, VERSION};
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

/// A nonce for the hello: the clock's nanoseconds mixed with the process id.
fn nonce() -> u32 {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    t ^ std::process::id().rotate_left(16)
}

/// Say hello to `controller` up to `config.hello_attempts` times, each time waiting
/// `config.hello_timeout` for the config frame that echoes the hello's nonce.
pub(super) fn hello(
    socket: &UdpSocket,
    controller: SocketAddr,
    config: &HardwareConfig,
) -> Result<protocol::Config, LinkError> {
    let nonce = nonce();
    let hello = Frame::Hello(protocol::Hello { nonce }).encode();
    let timeout = Duration::from_secs_f64(config.hello_timeout);
    let mut buf = [0u8; 2048];
    for _ in 0..config.hello_attempts {
        socket
            .send_to(&hello, controller)
            .map_err(|e| LinkError::io(&format!("send hello to {controller}"), e))?;
        let end = Instant::now() + timeout;
        // Bounded: every receive waits at most until `end`.
        while let Some(wait) = end.checked_duration_since(Instant::now()) {
            if wait.is_zero() {
                break;
            }
            socket
                .set_read_timeout(Some(wait))
                .map_err(|e| LinkError::io("set timeout", e))?;
            let Ok((n, from)) = socket.recv_from(&mut buf) else {
                continue;
            };
            if from != controller {
                continue;
            }
            match Frame::decode(&buf[..n]) {
                Ok(Frame::Config(c)) if c.nonce == nonce => return Ok(c),
                Err(protocol::DecodeError::Version { got }) => {
                    return Err(LinkError::Version { got, ours: VERSION });
                }
                _ => {}
            }
        }
    }
    Err(LinkError::Handshake {
        addr: controller.to_string(),
        attempts: config.hello_attempts,
        timeout_s: config.hello_timeout,
    })
}
