//! `visuomotor.run` and `visuomotor.resume`: a whole run in this process, the library's
//! `experiment::Run` with the GIL released; Ctrl-C stops it after the current trial (its
//! checkpoint written, the files valid), then `KeyboardInterrupt` is raised.

use crate::errors::{bad_argument, experiment_error};
use crate::policy::{Interrupt, PyPolicy};
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use visuomotor::camera::StereoCameras;
use visuomotor::experiment::output::Averages;
use visuomotor::experiment::{self, Run, RunResult, TrialObserver, TrialRecord};
use visuomotor::learn::Learner;
use visuomotor::rig::Rig;
use visuomotor::scenario::ResolvedScenario;

/// After each trial: Python's pending signals (Ctrl-C) handled, a `KeyboardInterrupt` kept
/// and the run asked to stop; the progress line if asked for.
struct Watch {
    interrupt: Arc<Interrupt>,
    progress: bool,
    label: &'static str,
    trials: usize,
}

impl TrialObserver for Watch {
    fn on_start(
        &mut self,
        scn: &ResolvedScenario,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
        self.trials = scn.trials;
    }

    fn on_trial(
        &mut self,
        rec: &TrialRecord,
        _: &Averages,
        _: &dyn Rig,
        _: &StereoCameras,
        _: Option<&dyn Learner>,
    ) {
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            self.interrupt.raise(e);
        }
        if self.progress && (rec.trial.is_multiple_of(100) || rec.trial == self.trials) {
            eprintln!("{}: trial {}/{}", self.label, rec.trial, self.trials);
        }
    }

    fn on_event(&mut self, t: usize, text: &str) {
        if self.progress {
            eprintln!("{}: trial {t}: {text}", self.label);
        }
    }
}

/// The run's summary as a dict (the fields of `summary.json`), the oracle's under `"oracle"`.
fn summary_dict(py: Python<'_>, r: &RunResult) -> PyResult<Py<PyAny>> {
    let json = py.import("json")?;
    let text = serde_json::to_string(&r.summary).map_err(|e| {
        experiment_error(py, &experiment::ExperimentError::Evaluation(e.to_string()))
    })?;
    let d = json.call_method1("loads", (text,))?;
    if let Some(o) = &r.oracle {
        let text = serde_json::to_string(o).unwrap_or_else(|_| "null".into());
        d.set_item("oracle", json.call_method1("loads", (text,))?)?;
    }
    if let Some((t, _)) = r.resumed_from {
        d.set_item("resumed_from", t)?;
    }
    d.set_item("already_finished", r.already_finished)?;
    Ok(d.unbind())
}

/// Start `run` with the GIL released, watched for Ctrl-C; the interruption raised after it.
fn start_watched(
    py: Python<'_>,
    scn: &ResolvedScenario,
    out: PathBuf,
    learner: Option<Py<PyAny>>,
    resume: bool,
    progress: bool,
    oracle: Option<bool>,
) -> PyResult<Py<PyAny>> {
    let interrupt = Arc::new(Interrupt::default());
    let mut policy = learner.map(|obj| PyPolicy::new(py, obj, true, interrupt.clone()));
    let mut watch = Watch {
        interrupt: interrupt.clone(),
        progress,
        label: "policy",
        trials: scn.trials,
    };
    let mut watch_oracle = Watch {
        interrupt: interrupt.clone(),
        progress,
        label: "oracle",
        trials: scn.trials,
    };
    let result = py.detach(|| {
        let mut run = Run::new(scn)
            .out(&out)
            .stop_when(&interrupt.stop)
            .observe(&mut watch)
            .observe_oracle(&mut watch_oracle);
        if let Some(p) = policy.as_mut() {
            run = run.policy(p);
        }
        if let Some(o) = oracle {
            run = run.oracle(o);
        }
        if resume {
            run = run.resume();
        }
        run.start()
    });
    drop(policy);
    let pending = interrupt
        .error
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take();
    let result = result.map_err(|e| experiment_error(py, &e))?;
    if let Some(e) = pending {
        return Err(e);
    }
    interrupt.stop.store(false, Ordering::SeqCst);
    summary_dict(py, &result)
}

/// Run a scenario (a `Scenario` or a path) into `out` (default `out/<name>`), as `visuomotor
/// run` does: the same files, the same summary. `learner`: a Python learner object run
/// through the same loop instead of the scenario's learner; `oracle`: run the oracle pass or
/// not (default: the scenario's `oracle`). Returns the summary.
#[pyfunction]
#[pyo3(signature = (scenario, out = None, *, seed = None, trials = None, learner = None, progress = false, oracle = None))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    out: Option<PathBuf>,
    seed: Option<u64>,
    trials: Option<usize>,
    learner: Option<Py<PyAny>>,
    progress: bool,
    oracle: Option<bool>,
) -> PyResult<Py<PyAny>> {
    let mut s = scenario_arg(py, scenario)?;
    if let Some(seed) = seed {
        s.inner.seed = seed;
    }
    if let Some(t) = trials {
        if t == 0 {
            return Err(bad_argument("trials", "must be at least 1"));
        }
        s.inner.trials = t;
    }
    if s.inner.sweep.as_ref().is_some_and(|sw| !sw.is_empty()) {
        return Err(bad_argument(
            "scenario",
            format!(
                "{} is a sweep: run it with `visuomotor run` (or its points one by one)",
                s.path.display()
            ),
        ));
    }
    let scn = s.resolve();
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scn.name));
    start_watched(py, &scn, out, learner, false, progress, oracle)
}

/// Go on with the run in `out` from its checkpoint (the scenario saved in it), as `visuomotor
/// run --resume OUT` does. `learner`: the Python learner of the interrupted run (its
/// `load_state` gets the saved state). Returns the summary.
#[pyfunction]
#[pyo3(signature = (out, *, learner = None, progress = false, oracle = None))]
pub fn resume(
    py: Python<'_>,
    out: PathBuf,
    learner: Option<Py<PyAny>>,
    progress: bool,
    oracle: Option<bool>,
) -> PyResult<Py<PyAny>> {
    let scn = experiment::scenario_of(&out).map_err(|e| experiment_error(py, &e))?;
    start_watched(py, &scn, out, learner, true, progress, oracle)
}
