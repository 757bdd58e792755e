//! Handshake and session: another protocol version is refused, and the emulator talks only to
//! the host that said hello until it says bye.

use super::raw::{Raw, setpoint_of};
use super::support::{connect, emulator};
use std::net::UdpSocket;
use std::time::Duration;
use visuomotor::emulator::FaultConfig;
use visuomotor::hardware::protocol::{self, Config, Frame, Hello, Mode};
use visuomotor::hardware::{LinkError, crc32};
use visuomotor::robot::Joints;

#[test]
fn other_protocol_version_is_refused() {
    let _realtime = super::support::realtime();
    let fake = UdpSocket::bind("127.0.0.1:0").unwrap();
    fake.set_read_timeout(Some(Duration::from_secs(2))).unwrap();
    let addr = fake.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let mut buf = [0u8; 256];
        let (n, from) = fake.recv_from(&mut buf).expect("hello");
        let Ok(Frame::Hello(h)) = Frame::decode(&buf[..n]) else {
            panic!("not a hello")
        };
        let mut b = Frame::Config(Config {
            session: 1,
            tick_period_us: 20_000,
            cycle_us: 20_000,
            max_lost: 5,
            capabilities: 0,
            counts_per_rad: protocol::puma_counts_per_rad(),
            limits: [[-1000, 1000]; 3],
            max_step: [100; 3],
            nonce: h.nonce,
        })
        .encode();
        b[4..6].copy_from_slice(&2u16.to_le_bytes());
        let body = b.len() - 4;
        let crc = crc32(&b[..body]);
        b[body..].copy_from_slice(&crc.to_le_bytes());
        fake.send_to(&b, from).unwrap();
    });
    let e = connect(addr).err().unwrap();
    server.join().unwrap();
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::Version { got: 2, ours: 1 })
        ),
        "{e}"
    );
}

#[test]
fn emulator_talks_only_to_the_host_that_said_hello() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let a = Raw::hello(emu.addr());
    // A second host gets no configuration ...
    let b = UdpSocket::bind("127.0.0.1:0").unwrap();
    b.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    b.send_to(&Frame::Hello(Hello { nonce: 1 }).encode(), emu.addr())
        .unwrap();
    let mut buf = [0u8; 256];
    assert!(b.recv_from(&mut buf).is_err(), "second host was answered");
    // ... and its commands, even with the right session and tick, are ignored.
    let fb = a.feedback();
    let far = a
        .scale()
        .to_counts(&(a.scale().to_rad(&fb.encoders) + Joints::new(0.02, 0.0, 0.0)))
        .unwrap();
    let foreign_before = emu.status().counts.foreign_frames;
    for _ in 0..5 {
        b.send_to(&a.command(&fb, Mode::Setpoint, far), emu.addr())
            .unwrap();
    }
    let fb2 = a.answer(5, |_| setpoint_of(Mode::Hold, [0; 3]));
    assert_ne!(fb2.setpoint, far);
    assert!(emu.status().counts.foreign_frames >= foreign_before + 5);
    // After a bye, another host may say hello.
    a.send(
        &Frame::Bye(protocol::Bye {
            session: a.cfg.session,
        })
        .encode(),
    );
    let (_, ended) = emu.wait_for(Duration::from_secs(1), |s| !s.session_active);
    assert!(ended);
    let c = Raw::hello(emu.addr());
    assert_ne!(c.cfg.session, 0);
    let (s, _) = emu.wait_for(Duration::from_secs(1), |s| s.counts.sessions == 2);
    assert_eq!(s.counts.sessions, 2);
}
