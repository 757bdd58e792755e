//! The hardware backend against the controller emulator, over real UDP sockets on 127.0.0.1:
//! agreement with the direct rapier rig, every protocol fault, the decoder under random input,
//! limits, the lamp, the configuration, a learning run and the dry run through the emulator, two
//! SIGTERMs during a run through it (`signals.rs`), and the 20 ms cycle's jitter.
//!
//! The emulator runs faster than real time at 8 ms ticks (the arm still advances 20 ms of
//! simulated time per tick), so that the 5-tick watchdog leaves the host 40 ms to answer on a
//! shared, loaded machine (real time leaves it 100 ms).
//!
//! The tests of tests/realtime.rs, a binary of their own since they keep real-time deadlines;
//! each holds a guard of `support.rs` (`realtime`: one emulator test at a time; `alone`: the
//! jitter test with nothing beside it; `no_deadline`). Each concern is a file in
//! `tests/hardware/`.

mod raw;
mod support;

mod agreement;
mod config;
mod conformance;
mod decoder;
mod defects;
mod estop;
mod experiment;
mod lamp;
mod limits;
mod link_faults;
mod session;
mod signals;
mod silence;
mod speed;
mod timing;
