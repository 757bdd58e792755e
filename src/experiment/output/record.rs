//! One trial's outcome, as the experiment records it.

use crate::robot::Joints;
use nalgebra::{Point3, Vector4};

/// The key of move `m` of a trial (`m = 0` the coarse move, `m = k` fine move k) in every
/// results file and view: `coarse`, `fine1`, `fine2`, ... It is the key of `summary.json`'s
/// `final_error_mm`, the `<key>_mm` columns of `trials.csv`, the `<key>_mean_mm`,
/// `<key>_median_mm`, `<key>_p90_mm`, `<key>_failed` columns of `eval.csv`, the stage in a
/// status (`fine1_timeout`, [`Stage`]'s `Display`), and the name of the move's curve in the
/// figures and in the Rerun view; made here only, so that the files and their readers cannot
/// disagree.
pub fn move_key(m: usize) -> String {
    if m == 0 {
        "coarse".to_string()
    } else {
        format!("fine{m}")
    }
}

/// The keys of the moves of a trial with `fine_moves` fine moves, in order: `coarse`, `fine1`,
/// ..., `fine{fine_moves}` (see [`move_key`]).
pub fn move_keys(fine_moves: usize) -> impl Iterator<Item = String> {
    (0..=fine_moves).map(move_key)
}

/// Which move of a trial a [`MovePose`] is after, or a [`TrialStatus`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stage {
    /// The set-target pose (the lamp there is the target).
    Target,
    /// The return to the rest pose (after set-target mode, or before a target whose path
    /// from where the arm is was unsafe). In statuses only: no [`MovePose`] is kept for it.
    Rest,
    /// The coarse move (16).
    Coarse,
    /// Fine move `n` (18), counted from 1.
    Fine(usize),
}

impl Stage {
    /// The move's index for [`move_key`]: 0 for the coarse move, `n` for fine move `n`; `None`
    /// for the set-target pose and the return to rest, which are not moves of the results.
    pub fn move_index(self) -> Option<usize> {
        match self {
            Stage::Target | Stage::Rest => None,
            Stage::Coarse => Some(0),
            Stage::Fine(n) => Some(n),
        }
    }
}

impl std::fmt::Display for Stage {
    /// `target`, `rest`, or the move's [`move_key`] (`coarse`, `fine1`, `fine2`, ...): the
    /// stage as the statuses of `trials.csv` and the Rerun view spell it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stage::Target => f.write_str("target"),
            Stage::Rest => f.write_str("rest"),
            Stage::Coarse => f.write_str(&move_key(0)),
            Stage::Fine(n) => f.write_str(&move_key(*n)),
        }
    }
}

/// How a trial ended: the `status` column of `trials.csv` (its [`Display`](std::fmt::Display)
/// is the text written there, stable across versions) and the key of `summary.json`'s
/// `failed` counts. Every status a `trials.csv` can hold is listed in docs/scenarios.md.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum TrialStatus {
    /// The trial went through (its learning step too, for a policy that learns).
    Ok,
    /// Not ended yet (a record being filled in; never written).
    Unfinished,
    /// The target sampler found no target with a safe path (`sampler_failed`).
    SamplerFailed,
    /// The safety check refused the motion of `stage`: into the zone named `zone`
    /// (`coarse_rejected_table`), or, without a zone, outside the joint or motion limits
    /// (`coarse_rejected_limits`).
    Rejected { stage: Stage, zone: Option<String> },
    /// The move of `stage` did not settle in time (`fine1_timeout`).
    Timeout(Stage),
    /// The watchdog stopped the move of `stage` (`coarse_watchdog`).
    Watchdog(Stage),
    /// The rig failed at `stage` otherwise (`target_fault`): a lost controller link, an
    /// encoder or lamp reading it could not give.
    Fault(Stage),
    /// The cameras did not see the lamp at the target (`target_not_seen`).
    TargetNotSeen,
    /// ... after the coarse move (`coarse_not_seen`).
    CoarseNotSeen,
    /// ... after fine move 1 (`fine1_not_seen`); later fine moves only end the trial's moves.
    Fine1NotSeen,
    /// The policy gave no coarse move (`coarse_output_invalid`).
    CoarseOutputInvalid,
    /// The policy gave no fine move (`fine_output_invalid`).
    FineOutputInvalid,
    /// The policy's learning step failed (`learn_failed`).
    LearnFailed,
}

impl TrialStatus {
    /// Whether the trial went through.
    pub fn is_ok(&self) -> bool {
        *self == TrialStatus::Ok
    }
}

impl std::fmt::Display for TrialStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrialStatus::Ok => f.write_str("ok"),
            TrialStatus::Unfinished => f.write_str("failed"),
            TrialStatus::SamplerFailed => f.write_str("sampler_failed"),
            TrialStatus::Rejected {
                stage,
                zone: Some(z),
            } => write!(f, "{stage}_rejected_{z}"),
            TrialStatus::Rejected { stage, zone: None } => write!(f, "{stage}_rejected_limits"),
            TrialStatus::Timeout(stage) => write!(f, "{stage}_timeout"),
            TrialStatus::Watchdog(stage) => write!(f, "{stage}_watchdog"),
            TrialStatus::Fault(stage) => write!(f, "{stage}_fault"),
            TrialStatus::TargetNotSeen => f.write_str("target_not_seen"),
            TrialStatus::CoarseNotSeen => f.write_str("coarse_not_seen"),
            TrialStatus::Fine1NotSeen => f.write_str("fine1_not_seen"),
            TrialStatus::CoarseOutputInvalid => f.write_str("coarse_output_invalid"),
            TrialStatus::FineOutputInvalid => f.write_str("fine_output_invalid"),
            TrialStatus::LearnFailed => f.write_str("learn_failed"),
        }
    }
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
    /// How the trial ended.
    pub status: TrialStatus,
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
    /// A problem in a later fine move of a trial that still learned (`fine3_not_seen`, a
    /// status of that move), or `stopped_early` when the policy ended the moves (the reason
    /// in `detail`).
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
            status: TrialStatus::Unfinished,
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
        self.status.is_ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_moves_are_keyed_coarse_then_fine_from_1() {
        assert_eq!(
            move_keys(3).collect::<Vec<_>>(),
            ["coarse", "fine1", "fine2", "fine3"]
        );
        assert_eq!(move_keys(0).collect::<Vec<_>>(), ["coarse"]);
        // A stage in a status (`fine1_timeout`) and in the Rerun view is its move's key.
        assert_eq!(Stage::Coarse.to_string(), move_key(0));
        assert_eq!(Stage::Fine(12).to_string(), "fine12");
        assert_eq!(Stage::Fine(12).move_index(), Some(12));
        assert_eq!(Stage::Target.to_string(), "target");
        assert_eq!(Stage::Rest.to_string(), "rest");
        assert_eq!(Stage::Rest.move_index(), None);
    }
}
