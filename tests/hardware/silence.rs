//! A side that falls silent: the controller holds and then latches a fault when the host stops
//! answering, the host notices frozen feedback and a silent or missing controller.

use super::raw::{Raw, setpoint_of};
use super::support::{connect, connect_with, emulator};
use std::net::UdpSocket;
use std::time::{Duration, Instant};
use visuomotor::emulator::FaultConfig;
use visuomotor::hardware::protocol::{FaultCode, Mode, Status};
use visuomotor::hardware::{HardwareConfig, LinkError};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::Joints;

#[test]
fn host_silence_holds_within_one_tick_and_latches_a_fault_after_five() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let raw = Raw::hello(emu.addr());
    let scale = raw.scale();
    // Move joint 1 by 0.01 rad per tick for 20 ticks, then fall silent.
    let mut q = scale.to_rad(&raw.feedback().encoders);
    let mut last_sp = [0; 3];
    let fb = raw.answer(20, |_| {
        q[0] += 0.01;
        last_sp = scale.to_counts(&q).unwrap();
        (Mode::Setpoint, last_sp)
    });
    let silent_from = fb.tick; // this feedback is not answered
    let (s, latched) = emu.wait_for(Duration::from_secs(2), |s| s.fault != FaultCode::None);
    assert!(latched, "no fault after silence: {s:?}");
    assert_eq!(s.fault, FaultCode::CommandsLost);
    let hist = emu.history();
    let at = |t: u32| hist.iter().find(|r| r.tick == t).copied().unwrap();
    let held = scale.to_rad(&last_sp);
    // The tick that produced `fb` applied the last setpoint; the next five had no command.
    assert_eq!(at(silent_from).command, Some(Mode::Setpoint));
    for k in 1..=4 {
        let r = at(silent_from + k);
        assert_eq!(r.command, None);
        assert!(r.status.has(Status::HOLDING), "tick +{k} not holding");
        assert_eq!(r.fault, FaultCode::None, "tick +{k} faulted early");
        assert!(
            (r.setpoint - held).amax() < 1e-12,
            "tick +{k} moved the setpoint"
        );
    }
    let stop = at(silent_from + 5);
    assert_eq!(
        stop.fault,
        FaultCode::CommandsLost,
        "fault at the fifth lost tick"
    );
    assert!(stop.status.has(Status::FAULT));
    // The arm comes to rest and stays there.
    std::thread::sleep(Duration::from_millis(100));
    let a = emu.status();
    std::thread::sleep(Duration::from_millis(60));
    let b = emu.status();
    let moved = (0..3)
        .map(|k| (a.joints[k] - b.joints[k]).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-4, "arm still moving by {moved:.2e} rad");

    // Latched: setpoints are ignored until a reset.
    let before = emu.status().setpoint;
    let far = scale
        .to_counts(&Joints::new(b.joints[0] + 0.02, b.joints[1], b.joints[2]))
        .unwrap();
    let fb = raw.answer(10, |_| (Mode::Setpoint, far));
    assert_eq!(fb.fault, FaultCode::CommandsLost);
    assert_eq!(emu.status().setpoint, before);
    // Reset, then the same setpoint is accepted.
    let fb = raw.answer(3, |_| setpoint_of(Mode::Reset, far));
    assert_eq!(fb.fault, FaultCode::None);
    let fb = raw.answer(5, |_| (Mode::Setpoint, far));
    assert_eq!(fb.setpoint, far);
    assert_eq!(fb.fault, FaultCode::None);
}

#[test]
fn frozen_feedback_is_detected_and_both_sides_stop() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig {
        freeze_feedback_at: Some(0.1),
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let (_, faulted) = emu.wait_for(Duration::from_secs(2), |s| s.fault != FaultCode::None);
    assert!(
        faulted,
        "the controller did not notice the host stopped answering"
    );
    assert_eq!(emu.status().fault, FaultCode::CommandsLost);
    let end = Instant::now() + Duration::from_secs(2);
    let e = loop {
        match hw.encoders() {
            Err(e) => break e,
            Ok(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(10)),
            Ok(_) => panic!("the host did not notice frozen feedback"),
        }
    };
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::FeedbackFrozen { .. })
        ),
        "{e}"
    );
}

#[test]
fn controller_silence_is_a_timeout_and_a_missing_controller_a_handshake_error() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    emu.stop();
    let end = Instant::now() + Duration::from_secs(2);
    let e = loop {
        match hw.encoders() {
            Err(e) => break e,
            Ok(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(10)),
            Ok(_) => panic!("no timeout"),
        }
    };
    assert!(
        matches!(e.backend::<LinkError>(), Some(LinkError::Timeout { .. })),
        "{e}"
    );
    assert!(matches!(
        move_to(&mut hw, &Joints::new(0.0, 0.5, -2.8))
            .as_ref()
            .map_err(|e| e.backend::<LinkError>()),
        Err(Some(LinkError::Timeout { .. }))
    ));

    // Nobody answers at all.
    let mute = UdpSocket::bind("127.0.0.1:0").unwrap();
    let e = connect_with(&HardwareConfig {
        controller: mute.local_addr().unwrap().to_string(),
        hello_attempts: 2,
        hello_timeout: 0.05,
        ..HardwareConfig::default()
    })
    .err()
    .unwrap();
    assert!(
        matches!(
            e.backend::<LinkError>(),
            Some(LinkError::Handshake { attempts: 2, .. })
        ),
        "{e}"
    );
}
