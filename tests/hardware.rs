//! The hardware backend against the controller emulator, over real UDP sockets on 127.0.0.1:
//! agreement with the direct rapier rig, every protocol fault, the decoder under random input,
//! limits, the lamp and the configuration. (The 20 ms cycle's jitter is measured by
//! tests/hardware_timing.rs, a binary of its own.)
//!
//! The emulator runs faster than real time at 8 ms ticks (the arm still advances 20 ms of
//! simulated time per tick), so that the 5-tick watchdog leaves the host 40 ms to answer on a
//! shared, loaded machine (real time leaves it 100 ms).
//!
//! One test binary; each concern is a file in `tests/hardware/`.

mod common;

#[path = "hardware/raw.rs"]
mod raw;
#[path = "hardware/support.rs"]
mod support;

#[path = "hardware/agreement.rs"]
mod agreement;
#[path = "hardware/config.rs"]
mod config;
#[path = "hardware/conformance.rs"]
mod conformance;
#[path = "hardware/decoder.rs"]
mod decoder;
#[path = "hardware/defects.rs"]
mod defects;
#[path = "hardware/estop.rs"]
mod estop;
#[path = "hardware/lamp.rs"]
mod lamp;
#[path = "hardware/limits.rs"]
mod limits;
#[path = "hardware/link_faults.rs"]
mod link_faults;
#[path = "hardware/session.rs"]
mod session;
#[path = "hardware/silence.rs"]
mod silence;
#[path = "hardware/speed.rs"]
mod speed;
