//! Errors of loading or changing the arm model.

use std::path::PathBuf;

/// Errors loading or changing the arm model. Every variant names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("URDF file {path} is not valid URDF: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("URDF file {path}: {problem}")]
    Structure { path: PathBuf, problem: String },
    #[error("invalid geometry change: {0}")]
    Geometry(String),
}
