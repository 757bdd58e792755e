//! Helpers shared by the test binaries (and by the benches that need the same things): the
//! `visuomotor` binary, scratch folders of this process, the crate root, scenarios parsed and run
//! without an observer, the default safety checker and arms at the rest pose, and the controller
//! emulator, in this process or as a separate one, with the hardware rig connected to it.
//!
//! Each test binary declares it once with `mod common;` and uses a part of it.

#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};
use visuomotor::emulator::{EmulatorConfig, FaultConfig};
use visuomotor::experiment::{Run, RunResult, RunSummary};
use visuomotor::hardware::{HardwareConfig, HardwareRig};
use visuomotor::rig::RigError;
use visuomotor::robot::{ArmModel, Joints, MotionLimits, rest_pose};
use visuomotor::safety::{SafetyChecker, SafetyConfig};
use visuomotor::scenario::Scenario;
use visuomotor::sim::{KinematicArm, RapierArm, ServoConfig};

// ---- the binary and the file system ----------------------------------------------------------

/// The `visuomotor` binary of this build.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_visuomotor"))
}

/// The crate root (where `scenarios/`, `assets/` and `tests/reference/` are).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `<temp>/<prefix>-<pid>-<name>` (`<temp>/<prefix>-<pid>` if `name` is empty): a path of this
/// process under the system's temporary folder. Nothing is created or removed.
pub fn temp_path(prefix: &str, name: &str) -> PathBuf {
    let pid = std::process::id();
    std::env::temp_dir().join(if name.is_empty() {
        format!("{prefix}-{pid}")
    } else {
        format!("{prefix}-{pid}-{name}")
    })
}

/// [`temp_path`], removed if an earlier run left it there, and not created (for an output
/// folder the code under test makes itself).
pub fn fresh_path(prefix: &str, name: &str) -> PathBuf {
    let d = temp_path(prefix, name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// [`temp_path`], emptied: removed if it was there, then created.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let d = fresh_path(prefix, name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// ---- scenarios and runs ----------------------------------------------------------------------

/// A scenario from TOML text, as if read from `test.toml`.
pub fn scenario(text: &str) -> Scenario {
    scenario_at(text, "test.toml")
}

/// A scenario from TOML text, as if read from `path` (which names it in errors and resolves
/// relative paths).
pub fn scenario_at(text: &str, path: impl AsRef<Path>) -> Scenario {
    Scenario::from_str_at(text, path.as_ref()).unwrap()
}

/// Runs a scenario into `out` and, if it asks for one, its oracle pass into `out/oracle`, with
/// no observer and no interruption.
pub fn run_with_oracle(scn: &Scenario, out: &Path) -> RunResult {
    Run::new(&scn.resolve()).out(out).start().unwrap()
}

/// Runs a scenario into `out` (its policy only) with no observer and no interruption.
pub fn run(scn: &Scenario, out: &Path) -> RunSummary {
    Run::new(&scn.resolve())
        .out(out)
        .oracle(false)
        .start()
        .unwrap()
        .summary
}

// ---- arms ------------------------------------------------------------------------------------

/// Joint angles from degrees.
pub fn deg(a: f64, b: f64, c: f64) -> Joints {
    Joints::new(a.to_radians(), b.to_radians(), c.to_radians())
}

/// The safety checker with the default zones.
pub fn checker() -> SafetyChecker {
    SafetyChecker::new(SafetyConfig::default())
}

/// The rapier arm at the rest pose, with the default checker, motion limits and servos.
pub fn rapier_arm(model: ArmModel) -> RapierArm {
    RapierArm::new(
        model,
        checker(),
        MotionLimits::default(),
        ServoConfig::default(),
        rest_pose(),
    )
    .expect("rapier arm")
}

/// The kinematic arm at the rest pose, with the default checker and motion limits.
pub fn kinematic_arm(model: ArmModel) -> KinematicArm {
    KinematicArm::new(model, checker(), MotionLimits::default(), rest_pose())
        .expect("kinematic arm")
}

// ---- the controller emulator and the hardware rig --------------------------------------------

/// An in-process emulator on a loopback port it picks, ticking every `tick_period` seconds,
/// ending after 120 s at most, with the given faults.
pub fn emu_config(tick_period: f64, faults: FaultConfig) -> EmulatorConfig {
    EmulatorConfig {
        listen: "127.0.0.1:0".into(),
        tick_period,
        max_seconds: 120.0,
        faults,
        ..EmulatorConfig::default()
    }
}

/// The hardware rig (PUMA 562 model, default checker and motion limits) on the controller at
/// `addr`, with the default link settings.
pub fn connect(addr: SocketAddr) -> Result<HardwareRig, RigError> {
    connect_with(&HardwareConfig {
        controller: addr.to_string(),
        ..HardwareConfig::default()
    })
}

/// The hardware rig (PUMA 562 model, default checker and motion limits) with the link settings
/// `config`.
pub fn connect_with(config: &HardwareConfig) -> Result<HardwareRig, RigError> {
    HardwareRig::connect(
        ArmModel::puma562().unwrap(),
        checker(),
        MotionLimits::default(),
        config,
    )
}

/// The emulator as a separate process: `visuomotor emulate-controller --once` at 8 ms ticks on a
/// loopback port it picks and prints. Killed when dropped if it has not ended on its own (so a
/// failing test does not leave it running).
pub struct EmulatorProcess {
    pub child: Child,
    /// Its standard output after the first line (the JSON report comes when it ends).
    pub stdout: BufReader<ChildStdout>,
    /// The address it listens on, from its first line `listening IP:PORT`.
    pub addr: SocketAddr,
}

impl EmulatorProcess {
    /// Starts it, ending after `max_seconds` at most, and reads the address it listens on.
    pub fn spawn(max_seconds: u32) -> EmulatorProcess {
        let mut child = bin()
            .args([
                "emulate-controller",
                "--listen",
                "127.0.0.1:0",
                "--tick-ms",
                "8",
                "--once",
                "--max-seconds",
                &max_seconds.to_string(),
            ])
            .stdout(Stdio::piped())
            .spawn()
            .expect("start the emulator");
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        let addr = line
            .trim()
            .strip_prefix("listening ")
            .unwrap_or_else(|| panic!("unexpected first line {line:?}"))
            .parse()
            .unwrap();
        EmulatorProcess {
            child,
            stdout,
            addr,
        }
    }
}

impl Drop for EmulatorProcess {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
