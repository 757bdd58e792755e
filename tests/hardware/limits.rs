//! Joint limits: a command beyond them is refused by the host (safety module and the controller's
//! announced limits) and by the controller (joint and per-tick step limits).

use super::raw::{Raw, setpoint_of};
use super::support::{TICK, connect, emu_config};
use std::time::Duration;
use visuomotor::emulator::{Emulator, EmulatorConfig, FaultConfig};
use visuomotor::hardware::LinkError;
use visuomotor::hardware::protocol::{FaultCode, Mode};
use visuomotor::rig::{RigError, move_to};
use visuomotor::robot::{ArmModel, Joints};

#[test]
fn command_beyond_a_joint_limit_is_refused_on_both_sides() {
    let _realtime = super::support::realtime();
    // The controller enforces narrower limits on joint 1 than the URDF's +-160 deg.
    let urdf = ArmModel::puma562().unwrap().joint_limits();
    let emu = Emulator::spawn(EmulatorConfig {
        joint_limits: Some([[-1.0, 1.0], [urdf[1].0, urdf[1].1], [urdf[2].0, urdf[2].1]]),
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let sp0 = emu.status().setpoint;
    // Host side, by the safety module: beyond the URDF's limit.
    let e = move_to(&mut hw, &Joints::new(3.0, 0.5, -2.8)).unwrap_err();
    assert!(matches!(e, RigError::Rejected(_)), "{e}");
    // Host side, by the controller's announced limits: nothing is sent.
    let e = move_to(&mut hw, &Joints::new(1.2, 0.5, -2.8)).unwrap_err();
    match e.backend::<LinkError>() {
        Some(LinkError::LimitViolation { joint: 1, reason }) => {
            assert!(reason.contains("refused by the host"), "{reason}")
        }
        _ => panic!("{e}"),
    }
    std::thread::sleep(Duration::from_millis(20));
    assert_eq!(emu.status().setpoint, sp0);
    assert!(
        emu.history()
            .iter()
            .all(|r| r.command != Some(Mode::Setpoint))
    );
    assert_eq!(emu.status().fault, FaultCode::None);
    // Within the controller's limits it moves.
    move_to(&mut hw, &Joints::new(0.9, 0.5, -2.8)).expect("move within limits");
    drop(hw);

    // Controller side: a raw setpoint beyond joint 1's limit is refused and latches a fault.
    let raw = Raw::hello(emu.addr());
    let scale = raw.scale();
    let fb = raw.feedback();
    let here = fb.setpoint;
    let beyond = scale.to_counts(&Joints::new(1.01, 0.5, -2.8)).unwrap();
    let mut near = here;
    near[0] = beyond[0]; // only joint 1 is beyond; the step from 0.9 rad is 0.11 rad
    let fb = raw.answer(3, |_| (Mode::Setpoint, near));
    assert_eq!(fb.fault, FaultCode::JointLimit);
    assert_eq!(fb.fault_joint, 1);
    assert!(
        (scale.to_rad(&fb.setpoint)[0] - 0.9).abs() < 0.01,
        "refused setpoint applied"
    );
    // A step beyond the per-tick limit is refused as well.
    let fb = raw.answer(3, |_| setpoint_of(Mode::Reset, [0; 3]));
    assert_eq!(fb.fault, FaultCode::None);
    let mut jump = fb.setpoint;
    jump[1] += (0.1 * scale.counts_per_rad[1]) as i32; // 0.1 rad in one 20 ms tick
    let fb = raw.answer(3, |_| (Mode::Setpoint, jump));
    assert_eq!(fb.fault, FaultCode::StepLimit);
    assert_eq!(fb.fault_joint, 2);
    assert_ne!(fb.setpoint, jump);
}
