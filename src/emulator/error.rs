//! Why the emulator could not start.

use crate::rig::RigError;
use crate::validate::ConfigError;
use std::net::SocketAddr;

/// Why the emulator could not start.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorError {
    /// The configuration is unusable; names the key (relative to the configuration file).
    #[error("{0}")]
    Config(#[from] ConfigError),
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        source: std::io::Error,
    },
    #[error("cannot start the emulator thread: {0}")]
    Thread(std::io::Error),
    #[error("cannot build the simulated arm: {0}")]
    Arm(#[from] RigError),
    #[error("cannot load the arm model: {0}")]
    Model(#[from] crate::robot::RobotError),
}
