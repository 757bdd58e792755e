//! The integration tests with real-time deadlines: the hardware backend against the controller
//! emulator over real UDP sockets on 127.0.0.1 (`tests/hardware/`), the 20 ms cycle's jitter
//! among them. The other integration tests are in tests/tests.rs.
//!
//! A binary of their own, so that they never share the cores with the CPU-heavy tests (cargo runs
//! test binaries one after another; the tests of one binary run beside each other). Merged into
//! tests/tests.rs on the 2-core machine, the jitter test measured a p99 of 14 ms against its
//! 10 ms bound, and, with the other core busy, an agreement move lost its commands to the
//! controller's watchdog. Inside this binary, locks decide who runs beside whom
//! (`tests/hardware/support.rs`, `realtime`): one emulator test at a time, and nothing beside
//! the jitter test.

// A part of the shared helpers; tests/tests.rs uses every one of them.
#[allow(dead_code)]
mod common;

mod hardware;
