//! The hook through which the experiment shows its state to an observer (the Rerun
//! visualisation, the CLI's progress display). The stepping module owns its hook trait, as
//! rapier's `pipeline/event_handler.rs` does.

use super::TrialRecord;
use super::output::Averages;
use crate::camera::StereoCameras;
use crate::learn::Learner;
use crate::rig::Rig;
use crate::scenario::ResolvedScenario;

/// Watches a run of the experiment. Every method gets shared references only: an observer reads
/// the state, it never changes it (it draws its own random numbers, e.g. for rendered images),
/// so a run with an observer gives the same results as one without.
pub trait TrialObserver {
    /// Before the first trial: the scenario as run, the rig at its rest pose, the cameras and
    /// the learner before any learning step (`None` for the oracle).
    fn on_start(
        &mut self,
        scn: &ResolvedScenario,
        rig: &dyn Rig,
        cams: &StereoCameras,
        learner: Option<&dyn Learner>,
    );

    /// After trial `rec.trial` (failed ones too) and its learning step: the record (with the arm's
    /// pose after each move in `rec.moves`), the running averages, the rig after the trial's last
    /// move, the cameras with the disturbances of this trial, the learner after learning.
    fn on_trial(
        &mut self,
        rec: &TrialRecord,
        averages: &Averages,
        rig: &dyn Rig,
        cams: &StereoCameras,
        learner: Option<&dyn Learner>,
    );

    /// An event the experiment applied before trial `t` (a segment change), as written to
    /// `summary.json`.
    fn on_event(&mut self, t: usize, text: &str);

    /// After the last trial (or when the run was interrupted).
    fn on_finish(&mut self, _averages: &Averages) {}
}

/// An observer that watches nothing: for runs without a display.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl TrialObserver for NoObserver {
    fn on_start(
        &mut self,
        _: &ResolvedScenario,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
    }
    fn on_trial(
        &mut self,
        _: &TrialRecord,
        _: &Averages,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
    }
    fn on_event(&mut self, _: usize, _: &str) {}
}

/// An observer that calls a closure after every trial with the record and the running averages
/// (a progress display, a test that stops the run at some trial).
pub struct OnTrial<F: FnMut(&TrialRecord, &Averages)>(pub F);

impl<F: FnMut(&TrialRecord, &Averages)> TrialObserver for OnTrial<F> {
    fn on_start(
        &mut self,
        _: &ResolvedScenario,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
    }
    fn on_trial(
        &mut self,
        rec: &TrialRecord,
        averages: &Averages,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
        (self.0)(rec, averages)
    }
    fn on_event(&mut self, _: usize, _: &str) {}
}
