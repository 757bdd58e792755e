//! Why a move did not happen or did not finish: [`RigError`], the error of every
//! [`crate::rig::Rig`] method, a backend's own error boxed inside.

use crate::safety::{Rejection, Violation};

/// Why a move did not happen or did not finish. A real controller can fail in all these ways.
///
/// Non-exhaustive: a rig of tomorrow may fail in a new way without breaking a `match` written
/// today outside the crate, which needs a `_` arm (a backend's own error goes into
/// [`RigError::Backend`] in any case).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RigError {
    /// The safety check refused the motion; nothing moved.
    #[error("motion rejected: {0}")]
    Rejected(Rejection),
    /// The motion was checked for another start pose or geometry than the rig's current one.
    #[error("stale motion check: {0}")]
    StaleCheck(String),
    /// The arm did not settle within the time allowed.
    #[error(
        "move did not settle within {timeout_s:.2} s (joint error {error_rad:.2e} rad, speed {speed_rad_s:.2e} rad/s)"
    )]
    Timeout {
        timeout_s: f64,
        error_rad: f64,
        speed_rad_s: f64,
    },
    /// The watchdog stopped the arm during a move; the arm holds its position.
    #[error("watchdog stopped the arm: {0}")]
    Watchdog(Box<Violation>),
    /// The controller reported a fault or a lost link (hardware backend).
    #[error("controller fault: {0}")]
    Fault(String),
    /// The backend's own error: the link to a hardware controller failed, or the controller
    /// stopped the arm. The interface knows no backend: the backend converts its error into
    /// this variant (`hardware` does it for its `LinkError`), and [`RigError::backend`] gets the
    /// concrete, typed error back.
    #[error("{backend} link: {source}")]
    Backend {
        /// The rig that failed (its [`crate::rig::Rig::name`]).
        backend: &'static str,
        /// What went wrong, in the backend's own type.
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The rig cannot do this (e.g. change the geometry of a real arm).
    #[error("not supported by this rig: {0}")]
    Unsupported(String),
    /// A geometry change was invalid.
    #[error(transparent)]
    Geometry(#[from] crate::robot::RobotError),
}

impl RigError {
    /// A backend's own error, from the rig named `backend` (its [`crate::rig::Rig::name`]).
    pub fn from_backend(
        backend: &'static str,
        error: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        RigError::Backend {
            backend,
            source: Box::new(error),
        }
    }

    /// The backend's error as its concrete type `E`, if this is a backend error of that type
    /// (e.g. `e.backend::<hardware::LinkError>()`).
    pub fn backend<E: std::error::Error + 'static>(&self) -> Option<&E> {
        match self {
            RigError::Backend { source, .. } => source.downcast_ref::<E>(),
            _ => None,
        }
    }
}

impl From<Rejection> for RigError {
    fn from(r: Rejection) -> Self {
        RigError::Rejected(r)
    }
}
