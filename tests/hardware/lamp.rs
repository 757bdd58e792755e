//! The lamp: switched on and off, its position reported by the controller, and the known
//! geometry at the encoders when the controller does not report it.

use super::support::{TICK, connect, emu_config, emulator};
use nalgebra::Point3;
use visuomotor::emulator::{Emulator, EmulatorConfig, FaultConfig};
use visuomotor::hardware::LampSource;
use visuomotor::hardware::protocol::Status;
use visuomotor::rig::{Rig, RigError};

#[test]
fn lamp_switch_position_and_fallback_to_known_geometry() {
    let _realtime = super::support::realtime();
    let emu = emulator(FaultConfig::default());
    let mut hw = connect(emu.addr()).unwrap();
    assert!(hw.lamp_on());
    hw.set_lamp(false).unwrap();
    assert!(!hw.lamp_on());
    assert!(!hw.reading().unwrap().status.has(Status::LAMP));
    hw.set_lamp(true).unwrap();
    assert!(hw.reading().unwrap().status.has(Status::LAMP));
    let p = hw.lamp_position().unwrap();
    let q = hw.encoders().unwrap();
    let fk = hw.model().lamp_position(&q);
    assert!((p - fk).norm() < 5e-4, "reported lamp {p} vs FK {fk}");
    assert!(matches!(
        hw.change_segment(visuomotor::robot::Segment::Tool, 0.1),
        Err(RigError::Unsupported(_))
    ));
    drop(hw);
    drop(emu);

    // A controller that does not report the lamp: the truth is the known geometry at the
    // encoders, and simulated cameras have nothing to render from.
    let emu = Emulator::spawn(EmulatorConfig {
        report_lamp_position: false,
        ..emu_config(TICK, FaultConfig::default())
    })
    .unwrap();
    let mut hw = connect(emu.addr()).unwrap();
    let q = hw.encoders().unwrap();
    let truth: Point3<f64> = hw.lamp_truth().unwrap();
    assert!((truth - hw.model().lamp_position(&q)).norm() < 1e-12);
    assert!(matches!(hw.lamp_position(), Err(RigError::Unsupported(_))));
}
