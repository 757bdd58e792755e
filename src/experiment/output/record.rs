//! One trial's outcome, as the experiment records it.

use crate::robot::Joints;
use nalgebra::{Point3, Vector4};

/// Which move of a trial a [`MovePose`] is after.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The set-target pose (the lamp there is the target).
    Target,
    /// The coarse move (16).
    Coarse,
    /// Fine move `n` (18), counted from 1.
    Fine(usize),
}

/// Where the arm was after one move (for the visualisation; not written to `trials.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovePose {
    pub stage: Stage,
    /// Encoder readings after the move (rad).
    pub joints: Joints,
    /// The lamp's true position after the move (m).
    pub lamp: Point3<f64>,
}

/// How the moves the learning step uses (the coarse move and fine move 1) relate to what was
/// commanded; see `[learner] on_rejected`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, PartialOrd, Ord)]
pub enum Executed {
    /// Both moves as commanded (or the trial did not get to them).
    #[default]
    AsCommanded,
    /// A command outside the joint limits was clamped into them.
    Clamped,
    /// A path into a zone was stopped at its last safe point (perhaps after clamping).
    StoppedShort,
}

impl Executed {
    /// The value as written in the `executed` column of `trials.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Executed::AsCommanded => "as_commanded",
            Executed::Clamped => "clamped",
            Executed::StoppedShort => "stopped_short",
        }
    }
}

/// One trial's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRecord {
    pub trial: usize,
    /// Learning steps completed before this trial (from 0): the clock of the learners'
    /// schedules and of step-timed events. A failed trial carries the same value as the next.
    pub learning_step: usize,
    /// `ok` or the failure reason.
    pub status: String,
    /// Whether the coarse move and fine move 1 were executed as commanded (the first
    /// adjustment of the two).
    pub executed: Executed,
    /// Whether the learning step ran (a failed trial, and a trial of a policy that does not
    /// learn, do not count as a learning step).
    pub learned: bool,
    /// Error after the coarse move (mm, true geometry).
    pub coarse_mm: Option<f64>,
    /// Errors after fine moves 1..K (mm).
    pub fine_mm: Vec<Option<f64>>,
    /// The true target position (m).
    pub target: Option<Point3<f64>>,
    /// The target as the cameras saw it (pixels).
    pub u_target: Option<Vector4<f64>>,
    /// `||v1 - v0||` of the learning step (pixels).
    pub dv_px: Option<f64>,
    /// Whether the Jacobian update was skipped for a too small `dv`.
    pub jacobian_skipped: bool,
    /// A problem in a later fine move of a trial that still learned.
    pub note: Option<String>,
    /// The error message behind a failure.
    pub detail: String,
    /// The arm after each move that finished, in order: set-target pose, coarse, fine 1..K (as
    /// far as the trial got; the return to rest is left out).
    pub moves: Vec<MovePose>,
}

impl TrialRecord {
    pub fn new(trial: usize, fine_moves: usize) -> Self {
        TrialRecord {
            trial,
            learning_step: 0,
            status: "failed".into(),
            executed: Executed::AsCommanded,
            learned: false,
            coarse_mm: None,
            fine_mm: vec![None; fine_moves],
            target: None,
            u_target: None,
            dv_px: None,
            jacobian_skipped: false,
            note: None,
            detail: String::new(),
            moves: Vec::with_capacity(fine_moves + 2),
        }
    }

    pub fn ok(&self) -> bool {
        self.status == "ok"
    }
}
