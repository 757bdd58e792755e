//! What can go wrong in a study: a scenario that does not load, a run that fails, a file that
//! cannot be written, the test move, or the report drawn from the results.

use crate::camera::DetectError;
use crate::report::ReportError;
use crate::rig::RigError;
use crate::robot::RobotError;
use crate::scenario::ScenarioError;
use std::path::PathBuf;

/// A boxed error of another module, `Send` and `Sync` so that runs can fail on rayon's threads.
pub type BoxedError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// An error of a study ([`super::figures`]).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A figure scenario could not be loaded or expanded into its runs.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// One run of a scenario failed (`label` is the sweep point, empty for a single run). The
    /// runner's own error, boxed: the study does not depend on its type.
    #[error("{scenario} {label}")]
    Run {
        scenario: String,
        label: String,
        #[source]
        source: BoxedError,
    },
    /// The figure scenarios list different numbers of `[figures] seeds` (run `k` of the study
    /// runs each with its `k`-th seed; a scenario without `[figures]` has its `seed` alone).
    #[error(
        "the figure scenarios must list as many `[figures] seeds` each: {} has {first_seeds:?}, {} has {other_seeds:?}",
        first.display(),
        other.display()
    )]
    Seeds {
        first: PathBuf,
        first_seeds: Vec<u64>,
        other: PathBuf,
        other_seeds: Vec<u64>,
    },
    /// A folder could not be created.
    #[error("creating {}", path.display())]
    CreateDir {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("writing {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The Fig. 5 test move failed.
    #[error("fig. 5 test move")]
    TestMove(#[from] TestMoveError),
    /// The plots or the report could not be made from the results.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// An error of the Fig. 5 test move ([`super::test_move`]).
#[derive(Debug, thiserror::Error)]
pub enum TestMoveError {
    /// The arm's model could not be loaded.
    #[error("arm model")]
    Model(#[from] RobotError),
    /// The default cameras could not be built (their own error, boxed).
    #[error("cameras")]
    Cameras(#[source] BoxedError),
    /// The rapier arm could not be built at the test pose.
    #[error("building the rapier arm")]
    Arm(#[source] RigError),
    /// No joint angles put the lamp at this point of the path.
    #[error("no joint angles for the test move at {at_mm:.2} mm")]
    NoInverse { at_mm: f64 },
    /// The arm failed at this point of the path.
    #[error("test move at {at_mm:.2} mm")]
    Rig {
        at_mm: f64,
        #[source]
        source: RigError,
    },
    /// The cameras did not see the lamp at this point of the path.
    #[error("test move at {at_mm:.2} mm")]
    Observe {
        at_mm: f64,
        #[source]
        source: DetectError,
    },
}
