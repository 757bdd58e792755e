//! Configuration: the host's and the emulator's settings name the bad key, in the library and
//! on the command line.

use crate::common::bin;
use visuomotor::emulator::{EmulatorConfig, FaultConfig};
use visuomotor::hardware::HardwareConfig;

#[test]
fn configurations_name_the_bad_key() {
    let _no_deadline = super::support::no_deadline();
    let e = toml::from_str::<HardwareConfig>("controler = \"127.0.0.1:1\"")
        .unwrap_err()
        .to_string();
    assert!(e.contains("controler"), "{e}");
    let c: HardwareConfig = toml::from_str("controller = \"127.0.0.1:9000\"").unwrap();
    assert!(c.validate().is_ok());
    let bad = HardwareConfig {
        controller: "puma:9000".into(),
        ..HardwareConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("hardware")
            .to_string()
            .contains("hardware.controller")
    );
    let bad = HardwareConfig {
        link_timeout: -1.0,
        ..HardwareConfig::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .under("hardware")
            .to_string()
            .contains("hardware.link_timeout")
    );
    let e = toml::from_str::<EmulatorConfig>("[faults]\ndrop = 0.1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("drop"), "{e}");
    let f = FaultConfig {
        drop_rate: 1.5,
        ..FaultConfig::default()
    };
    assert!(
        f.validate()
            .unwrap_err()
            .under("faults")
            .to_string()
            .contains("faults.drop_rate")
    );
    let remote = EmulatorConfig {
        listen: "0.0.0.0:0".into(),
        ..EmulatorConfig::default()
    };
    assert!(
        remote
            .validate()
            .unwrap_err()
            .to_string()
            .contains("loopback")
    );
    // The CLI says the same and exits with 2.
    let out = bin()
        .args([
            "emulate-controller",
            "--listen",
            "127.0.0.1:0",
            "--drop-rate",
            "2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("faults.drop_rate"));
}
