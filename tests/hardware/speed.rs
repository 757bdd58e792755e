//! `[hardware] speed_scale`: every motion at a fraction of its planned speed (for first runs on a
//! real arm), and its bounds.

use super::support::{connect_with, emulator};
use visuomotor::emulator::FaultConfig;
use visuomotor::hardware::HardwareConfig;
use visuomotor::rig::{Rig, move_to};
use visuomotor::robot::Joints;

/// The move's cycles and its largest setpoint change in one tick (rad), at `scale`.
fn one_move(scale: f64) -> (usize, f64) {
    let emu = emulator(FaultConfig::default());
    let mut hw = connect_with(&HardwareConfig {
        controller: emu.addr().to_string(),
        speed_scale: scale,
        ..HardwareConfig::default()
    })
    .unwrap();
    let here = hw.encoders().unwrap();
    let rep = move_to(&mut hw, &Joints::new(here[0] + 0.6, here[1], here[2] - 0.3)).unwrap();
    let h = emu.history();
    let step = h
        .windows(2)
        .map(|w| (w[1].setpoint - w[0].setpoint).amax())
        .fold(0.0, f64::max);
    (rep.cycles, step)
}

#[test]
fn speed_scale_slows_every_motion() {
    let _realtime = super::support::realtime();
    let (full_cycles, full_step) = one_move(1.0);
    let (half_cycles, half_step) = one_move(0.5);
    eprintln!(
        "cycles {full_cycles} -> {half_cycles}, largest step {full_step:.5} -> {half_step:.5} rad"
    );
    assert!(
        half_cycles as f64 >= 1.7 * full_cycles as f64,
        "{full_cycles} -> {half_cycles}"
    );
    assert!(
        half_step <= 0.5 * full_step * 1.05,
        "{full_step} -> {half_step}"
    );
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        let e = HardwareConfig {
            speed_scale: bad,
            ..HardwareConfig::default()
        }
        .validate()
        .unwrap_err()
        .under("hardware")
        .to_string();
        assert!(e.contains("hardware.speed_scale"), "{e}");
    }
}
