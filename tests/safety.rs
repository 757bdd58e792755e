//! Safety: zones, the continuous motion check, the watchdog, the workspace and the target
//! sampler (issue 4). Run `cargo test --release --test safety -- --nocapture` for the figures.
//!
//! One test binary; each file under `tests/safety/` is one concern.

mod common;

#[path = "safety/oracle.rs"]
mod oracle;
#[path = "safety/support.rs"]
mod support;

#[path = "safety/config.rs"]
mod config;
#[path = "safety/continuous.rs"]
mod continuous;
#[path = "safety/elongation.rs"]
mod elongation;
#[path = "safety/properties.rs"]
mod properties;
#[path = "safety/sampler.rs"]
mod sampler;
#[path = "safety/watchdog.rs"]
mod watchdog;
#[path = "safety/workspace.rs"]
mod workspace;
#[path = "safety/zones.rs"]
mod zones;
