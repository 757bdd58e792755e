//! Safety: zones, the continuous motion check, the watchdog, the workspace and the target
//! sampler (issue 4). Run `cargo test --release --test tests safety:: -- --nocapture` for the figures.
//!
//! A group of tests/tests.rs; each file under `tests/safety/` is one concern.

mod oracle;
mod support;

mod config;
mod continuous;
mod elongation;
mod properties;
mod sampler;
mod watchdog;
mod workspace;
mod zones;
