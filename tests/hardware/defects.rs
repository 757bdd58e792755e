//! The defects of issue 18 the protocol document hid, each fixed and tested here: hold positions
//! clamped into the limits (point 3), session ids not predictable across runs (point 7), the
//! tick counter's wrap-around on both sides (point 8), and a refused command visible to the host
//! (point 2).

use super::raw::{Raw, setpoint_of};
use super::support::{TICK, connect, emu_config, emulator};
use std::time::Duration;
use visuomotor::emulator::{Emulator, EmulatorConfig, FaultConfig, Misbehaviour};
use visuomotor::hardware::protocol::{FaultCode, Mode, Status, next_tick};
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::{ArmModel, Joints, rest_pose};

/// The URDF's limits with joint 1's upper limit `hi1` (rad).
fn limits_with_hi1(hi1: f64) -> [[f64; 2]; 3] {
    let u = ArmModel::puma562().unwrap().joint_limits();
    [[u[0].0, hi1], [u[1].0, u[1].1], [u[2].0, u[2].1]]
}

/// An emulator whose joint 1 starts 0.1 rad beyond its upper limit, with `misbehave`.
fn beyond_limit(misbehave: Vec<Misbehaviour>) -> visuomotor::emulator::EmulatorHandle {
    Emulator::spawn(EmulatorConfig {
        joint_limits: Some(limits_with_hi1(rest_pose()[0] - 0.1)),
        misbehave,
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap()
}

/// Point 3: a reset with the arm beyond a limit holds a setpoint inside it, and a setpoint at
/// that hold is accepted (before the fix the hold was the unclamped measured position and the
/// next setpoint from it latched a joint-limit fault).
#[test]
fn reset_holds_a_setpoint_clamped_into_the_limits() {
    let _realtime = super::support::realtime();
    for (mis, clamped) in [(vec![], true), (vec![Misbehaviour::ResetNoClamp], false)] {
        let emu = beyond_limit(mis);
        let raw = Raw::hello(emu.addr());
        let hi = raw.cfg.limits[0][1];
        let fb = raw.feedback();
        assert!(fb.encoders[0] > hi, "the arm starts beyond the limit");
        // The reset as the first command: the arm is still beyond the limit.
        raw.send(&raw.command(&fb, Mode::Reset, [0; 3]));
        let fb = raw.feedback();
        assert_eq!(fb.setpoint[0] <= hi, clamped, "setpoint {:?}", fb.setpoint);
        // A move from there: the held setpoint itself.
        let sp = fb.setpoint;
        let fb = raw.answer(3, |_| setpoint_of(Mode::Setpoint, sp));
        if clamped {
            assert_eq!(fb.fault, FaultCode::None, "{fb:?}");
        } else {
            assert_eq!((fb.fault, fb.fault_joint), (FaultCode::JointLimit, 1));
        }
    }
}

/// Point 3 on the host: with joint 1's limit at the arm's rest position (so that it rests up to
/// a count beyond it), a reset and a move inward succeed.
#[test]
fn host_moves_from_an_arm_resting_at_a_limit() {
    let _realtime = super::support::realtime();
    let emu = Emulator::spawn(EmulatorConfig {
        joint_limits: Some(limits_with_hi1(rest_pose()[0])),
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let hi = hw.controller().limits_counts[0][1];
    std::thread::sleep(Duration::from_millis(200));
    hw.reset_fault().unwrap();
    let r = hw.reading().unwrap();
    let sp = hw.controller().scale.to_counts(&r.setpoint).unwrap();
    assert!(sp[0] <= hi, "setpoint {sp:?} beyond {hi}");
    let here = hw.encoders().unwrap();
    move_to(&mut hw, &Joints::new(here[0] - 0.2, here[1], here[2])).unwrap();
    assert_eq!(emu.status().fault, FaultCode::None);
}

/// Point 7: session ids come from the operating system's randomness (two emulators with the
/// same default configuration give different ids), and are reproducible only when seeded.
#[test]
fn session_ids_are_not_predictable_unless_seeded() {
    let _realtime = super::support::realtime();
    let id = |seed: Option<u64>| {
        let emu = Emulator::spawn(EmulatorConfig {
            session_seed: seed,
            ..emu_config(TICK, FaultConfig::default())
        })
        .unwrap();
        Raw::hello(emu.addr()).cfg.session
    };
    let (a, b) = (id(None), id(None));
    assert_ne!(
        a, b,
        "two runs with the default configuration share a session id"
    );
    assert_ne!(a, 0xa79a_3b6d, "the id of the old seeded draw");
    assert_eq!(id(Some(5)), id(Some(5)));
}

/// Point 8: across the tick counter's wrap (0xFFFF_FFFF -> 1) the host sees no stale frame, no
/// gap and no fault, a move across it succeeds, and the controller takes a command that
/// echoes the tick before the wrap as late (not as one from the future).
#[test]
fn the_tick_counter_wraps_on_both_sides() {
    let _realtime = super::support::realtime();
    let emu = Emulator::spawn(EmulatorConfig {
        start_tick: u32::MAX - 60,
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let here = hw.encoders().unwrap();
    let t0 = hw.reading().unwrap().tick;
    assert!(t0 > u32::MAX - 60, "{t0}");
    // A 1 s move (125 ticks at 8 ms) crosses the wrap.
    move_to(&mut hw, &Joints::new(here[0] + 0.8, here[1], here[2])).unwrap();
    let r = hw.reading().unwrap();
    assert!(r.tick < 1000, "tick {} has not wrapped", r.tick);
    let st = hw.stats();
    assert_eq!((st.stale, st.missed), (0, 0), "{st:?}");
    assert!(hw.fault().is_none());
    hw.close();

    // Raw: a command echoing the last tick before the wrap, sent after it, is late.
    let emu = Emulator::spawn(EmulatorConfig {
        start_tick: u32::MAX - 30,
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap();
    let raw = Raw::hello(emu.addr());
    let mut fb = raw.answer(1, |_| setpoint_of(Mode::Hold, [0; 3]));
    while fb.tick != u32::MAX {
        raw.send(&raw.command(&fb, Mode::Hold, [0; 3]));
        fb = raw.feedback();
        assert!(fb.tick > 100, "missed the wrap: tick {}", fb.tick);
    }
    let before = fb;
    let after = raw.feedback();
    assert_eq!(after.tick, next_tick(u32::MAX));
    assert_eq!(after.tick, 1);
    let late_before = emu.status().counts.late_frames;
    raw.send(&raw.command(&before, Mode::Hold, [0; 3]));
    let fb = raw.feedback();
    assert_eq!(emu.status().counts.late_frames, late_before + 1);
    assert!(fb.late_total >= 1, "{fb:?}");
}

/// Point 2: commands ignored while a fault is latched leave `applied_tick` where it was (they
/// still feed the watchdog), so the host counts them refused; a reset moves it again.
#[test]
fn a_refused_command_is_visible_to_the_host() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let raw = Raw::hello(emu.addr());
    let fb = raw.answer(3, |_| setpoint_of(Mode::Hold, [0; 3]));
    raw.send(&raw.command(&fb, Mode::Stop, [0; 3]));
    let stopped = raw.feedback();
    assert_eq!(stopped.fault, FaultCode::HostStop);
    assert_eq!(stopped.applied_tick, fb.tick);
    let mut f = stopped;
    for _ in 0..8 {
        raw.send(&raw.command(&f, Mode::Hold, [0; 3]));
        let next = raw.feedback();
        assert_eq!(
            next.applied_tick, fb.tick,
            "a hold under a fault was applied"
        );
        assert_eq!(
            next.consecutive_lost, 0,
            "the refused holds feed the watchdog"
        );
        assert!(next.status.has(Status::FAULT));
        f = next;
    }
    assert!(emu.status().counts.refused_commands >= 8);
    raw.send(&raw.command(&f, Mode::Reset, [0; 3]));
    let reset = raw.feedback();
    assert_eq!((reset.applied_tick, reset.fault), (f.tick, FaultCode::None));
    drop(raw);
    drop(emu);

    // The host counts them: under the e-stop every hold it sends is refused.
    let emu = emulator(FaultConfig::default());
    let hw = connect(emu.addr()).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(hw.stats().refused, 0, "{:?}", hw.stats());
    emu.press_estop();
    std::thread::sleep(Duration::from_millis(200));
    let st = hw.stats();
    assert!(st.refused >= 10, "{st:?}");
}
