//! What the conformance suite runs: the controller's address and, only with `--allow-motion`,
//! the joint box of the motion checks.

use std::net::SocketAddr;

/// The joint box and speed of the motion checks (`--allow-motion`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionBox {
    /// Lower and upper joint angles (rad) the arm may move within.
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    /// Joint speed (rad/s) of the move, at most the controller's step limit allows.
    pub speed: f64,
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct ConformanceOptions {
    pub controller: SocketAddr,
    /// Local address to bind (port 0: any).
    pub bind: SocketAddr,
    /// Motion checks inside this box; `None`: no motion at all.
    pub motion: Option<MotionBox>,
}
