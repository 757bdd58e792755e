//! What the safety layer answers: a [`CheckedMotion`] for an accepted motion (with a
//! [`PathReport`] of the check), a [`Rejection`] for a refused one, a [`Violation`] when the
//! watchdog stops a move, and the [`Proximity`] of the closest link-zone pair at a pose.

use crate::robot::Joints;
use crate::robot::trajectory::Trajectory;
use serde::{Deserialize, Serialize};

/// A motion that passed the safety check. Only
/// [`SafetyChecker::check`](super::SafetyChecker::check) makes one.
#[derive(Debug, Clone)]
pub struct CheckedMotion {
    pub(super) trajectory: Trajectory,
    pub(super) geometry_revision: usize,
}

impl CheckedMotion {
    /// The setpoint trajectory that was checked.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }
    /// Number of geometry changes of the model it was checked against.
    pub fn geometry_revision(&self) -> usize {
        self.geometry_revision
    }
}

/// What kind of problem made the check refuse a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RejectionKind {
    /// A joint angle is not a number.
    InvalidCommand,
    /// The target lies outside the joint limits.
    JointLimit,
    /// A link would enter a zone, or come closer to it than the clearance.
    Zone,
}

/// Why a motion was refused. Nothing moved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct Rejection {
    pub kind: RejectionKind,
    /// Human-readable reason, e.g. "link `gripper` enters zone `table` at 63% of the motion".
    pub reason: String,
    /// The link (a [`LINK_NAMES`](crate::robot::LINK_NAMES) entry) concerned, for zone rejections.
    pub link: Option<String>,
    /// The link's collision shape concerned (its URDF name), for zone rejections.
    pub shape: Option<String>,
    /// The zone concerned, for zone rejections.
    pub zone: Option<String>,
    /// Fraction of the path (0 = start, 1 = end) at which the problem occurs.
    pub at_fraction: f64,
}

impl Rejection {
    /// A rejection for a bad joint command (limits, not a number) without a link or zone.
    pub fn joint_limit(reason: String, at_fraction: f64) -> Self {
        Rejection {
            kind: RejectionKind::JointLimit,
            reason,
            link: None,
            shape: None,
            zone: None,
            at_fraction,
        }
    }
}

/// What kind of fault the watchdog saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// A link is inside a zone.
    Zone,
    /// A joint is beyond its limits by more than the watchdog tolerance.
    JointLimit,
    /// The encoders read something that is not a number.
    InvalidReading,
}

/// A safety violation seen by the watchdog while the arm moved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct Violation {
    pub kind: ViolationKind,
    pub reason: String,
    /// The link concerned, for zone violations.
    pub link: Option<String>,
    /// The link's collision shape concerned, for zone violations.
    pub shape: Option<String>,
    /// The zone concerned, for zone violations.
    pub zone: Option<String>,
    /// The joint angles (rad) at which the watchdog tripped.
    pub joints: Joints,
}

/// What [`SafetyChecker::check_path`](super::SafetyChecker::check_path) did for an accepted path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathReport {
    /// Poses checked along the path.
    pub poses: usize,
    /// Exact parry3d distance queries made.
    pub exact_queries: usize,
    /// Smallest distance (m) of a checked link to a zone among the exact queries (infinite if
    /// no shape came near enough to need one).
    pub min_distance: f64,
}

/// The closest link-zone pair at a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Proximity {
    /// Distance (m); 0 when touching or inside.
    pub distance: f64,
    pub link: String,
    pub shape: String,
    pub zone: String,
}
