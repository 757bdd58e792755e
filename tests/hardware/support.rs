//! Helpers of the hardware tests: the in-process emulator at 8 ms ticks, and random targets
//! the safety zones accept.

use crate::common::{checker, emu_config};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use visuomotor::emulator::{Emulator, EmulatorHandle, FaultConfig};
use visuomotor::robot::{ArmModel, Joints, MotionLimits};

/// Tick period of the in-process emulators (s).
pub const TICK: f64 = 0.008;

/// An in-process emulator at [`TICK`] with the given faults.
pub fn emulator(faults: FaultConfig) -> EmulatorHandle {
    Emulator::spawn(emu_config(TICK, faults)).expect("emulator")
}

/// Set-target poses of one posture family (elbow up, in front of the robot).
/// A random target whose motion from `from` the default safety zones accept (the rigs would
/// refuse the others before any motion).
pub fn random_target(rng: &mut ChaCha8Rng, from: &Joints) -> Joints {
    let model = ArmModel::puma562().unwrap();
    let checker = checker();
    loop {
        let t = Joints::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(0.1..1.1),
            rng.random_range(-3.5..-2.3),
        );
        if checker
            .check(&model, from, &t, &MotionLimits::default())
            .is_ok()
        {
            return t;
        }
    }
}

/// The emulator tests run one at a time: each runs an emulator and a host at 8 ms ticks, whose
/// deadlines (5 late or lost ticks latch a fault) are real time. Seventeen of them at once on a
/// 2-core machine starved each other's threads (in a clean-clone CI run, two tests saw "commands
/// arrived late" / "lost" that they did not inject). Hold the guard for the whole test.
pub fn realtime() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // A test that failed while holding it poisons it; the next one still runs alone.
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}
