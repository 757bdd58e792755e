//! The emergency stop: pressed during a move or from the fault configuration, a typed error and
//! no further motion until it is released and reset.

use super::support::{connect, emulator};
use std::time::Duration;
use visuomotor::emulator::FaultConfig;
use visuomotor::hardware::LinkError;
use visuomotor::hardware::protocol::{FaultCode, Status};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::Joints;

#[test]
fn estop_gives_a_typed_error_and_no_further_motion() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    let start = hw.encoders().unwrap();
    let target = Joints::new(1.2, start[1], start[2]);
    let err = std::thread::scope(|s| {
        s.spawn(|| {
            let (_, moving) = emu.wait_for(Duration::from_secs(5), |s| s.joints[0] > 0.3);
            assert!(moving);
            emu.press_estop();
        });
        move_to(&mut hw, &target).unwrap_err()
    });
    assert!(
        matches!(err.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("emergency stop"), "{err}");
    let s = emu.status();
    assert_eq!(s.fault, FaultCode::EStop);
    assert!(s.status_word().has(Status::ESTOP) && s.status_word().has(Status::BRAKES));
    assert!(
        s.joints[0] < 1.0,
        "the move was not stopped: {:?}",
        s.joints
    );

    // From the e-stop on, the setpoint never changes and the arm comes to rest.
    std::thread::sleep(Duration::from_millis(150));
    let after = emu.status();
    let again = move_to(&mut hw, &Joints::new(-0.5, start[1], start[2])).unwrap_err();
    assert!(
        matches!(again.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{again}"
    );
    assert!(
        hw.reset_fault().is_err(),
        "reset while the e-stop is pressed"
    );
    std::thread::sleep(Duration::from_millis(100));
    let later = emu.status();
    assert_eq!(after.setpoint, later.setpoint);
    let moved = (0..3)
        .map(|k| (after.joints[k] - later.joints[k]).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-4, "moved {moved:.2e} rad after the e-stop");
    let hist = emu.history();
    let first = hist
        .iter()
        .position(|r| r.fault == FaultCode::EStop)
        .unwrap();
    assert!(
        hist[first..]
            .windows(2)
            .all(|w| w[0].setpoint == w[1].setpoint)
    );

    // Released and reset, the arm moves again.
    emu.release_estop();
    hw.reset_fault().expect("reset after release");
    let q = hw.encoders().unwrap();
    let r = move_to(&mut hw, &Joints::new(q[0] - 0.2, q[1], q[2])).expect("move after reset");
    assert!((r.joints[0] - (q[0] - 0.2)).abs() < 1e-3);
}

#[test]
fn estop_from_the_fault_configuration() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig {
        estop_at: Some(0.05),
        ..FaultConfig::default()
    });
    let mut hw = connect(emu.addr()).unwrap();
    let (_, pressed) = emu.wait_for(Duration::from_secs(2), |s| s.fault == FaultCode::EStop);
    assert!(pressed);
    std::thread::sleep(Duration::from_millis(20));
    let e = move_to(&mut hw, &Joints::new(0.3, 0.5, -2.8)).unwrap_err();
    assert!(
        matches!(e.backend::<LinkError>(), Some(LinkError::EStop { .. })),
        "{e}"
    );
}
