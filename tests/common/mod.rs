//! Helpers shared by the test binaries and the benches: the `visuomotor` binary, scratch folders
//! of this process, the crate root, scenarios parsed and run without an observer, the default
//! safety checker and arms at the rest pose. (The controller emulator and the hardware rig on it
//! are the hardware tests' own: `tests/hardware/support.rs`.)
//!
//! Declared once by each test binary (`mod common;`). tests/tests.rs uses every item, so a helper
//! no test uses any more is a dead-code warning there; tests/realtime.rs and the benches use a
//! part and say so with an `#[allow(dead_code)]` on their `mod common;` line.

use std::path::{Path, PathBuf};
use std::process::Command;
use visuomotor::experiment::{Run, RunResult, RunSummary};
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

/// Whether the tests run under CI: `CI` set to anything but empty, `false` or `0` (CI services
/// set `CI=true`; `.ci/run` relies on it). Tests that would otherwise skip or overwrite fail
/// there instead.
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !matches!(v.trim(), "" | "false" | "0"))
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
