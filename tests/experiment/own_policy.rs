//! A policy of one's own that is not a learner, written against the public API alone (issue
//! 28): it asks for the first look, ends its moves early, keeps a state between trials (an
//! image Jacobian estimated by Broyden's rank-1 rule), has a frozen copy for the held-out
//! evaluation, and does not learn, so each completed trial is one step of its clock. Through
//! `experiment::Run` it gets `eval.csv`, checkpoints it resumes from bit-identically and its
//! `at_step` event.

use crate::common;
use nalgebra::{Matrix3, Matrix4x3, Vector3, Vector4};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use visuomotor::experiment::output::Averages;
use visuomotor::experiment::{
    FirstLook, Learned, Next, OnTrial, Policy, PolicyError, Run, TrialRecord, Truth,
};
use visuomotor::learn::TrialData;
use visuomotor::report::Trials;
use visuomotor::robot::Joints;

/// The servo's own error: it starts from where the lamp is seen before the first move.
#[derive(Debug)]
struct NotSeen;
impl std::fmt::Display for NotSeen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the lamp is not seen at the rest pose")
    }
}
impl std::error::Error for NotSeen {}

/// A crude servo: `dθ = J⁺ (u_target - v)` from where the lamp was last seen, the step limited
/// to 0.2 rad, `J` updated after every move by Broyden's rule and carried over trials.
#[derive(Clone)]
struct Servo {
    j: Matrix4x3<f64>,
    u_target: Option<Vector4<f64>>,
    /// The last command and where the lamp was seen there.
    last: Option<(Joints, Vector4<f64>)>,
    moves: u64,
}

impl Servo {
    fn new() -> Self {
        // A rough guess of the image Jacobian (pixels per radian), columns of either sign.
        let j = Matrix4x3::new(
            -300.0, 20.0, 10.0, //
            10.0, -250.0, -150.0, //
            -280.0, 30.0, 15.0, //
            15.0, -240.0, -140.0,
        );
        Servo {
            j,
            u_target: None,
            last: None,
            moves: 0,
        }
    }

    fn step(&self, v: &Vector4<f64>) -> Vector3<f64> {
        let u = self.u_target.expect("a target");
        let jt = self.j.transpose();
        let m = (jt * self.j + Matrix3::identity() * 1e-3)
            .try_inverse()
            .unwrap_or_else(Matrix3::identity);
        let d = m * jt * (u - v);
        let amax = d.amax();
        if amax > 0.2 { d * (0.2 / amax) } else { d }
    }

    /// Broyden's update of `J` after a move from `(θ, v)` to `(θ', v')`.
    fn update(&mut self, theta: &Joints, v: &Vector4<f64>) {
        if let Some((t0, v0)) = self.last {
            let dt = theta - t0;
            let n = dt.dot(&dt);
            if n > 1e-12 {
                self.j += ((v - v0) - self.j * dt) * dt.transpose() / n;
            }
        }
        self.last = Some((*theta, *v));
        self.moves += 1;
    }
}

impl Policy for Servo {
    fn name(&self) -> &str {
        "test_servo"
    }
    fn learns(&self) -> bool {
        false
    }
    fn wants_first_look(&self) -> bool {
        true
    }
    fn coarse(
        &mut self,
        u_target: &Vector4<f64>,
        look: Option<&FirstLook>,
        _: &Truth,
    ) -> Result<Joints, PolicyError> {
        self.u_target = Some(*u_target);
        let look = look.expect("asked for the first look");
        let v = look.v.ok_or_else(|| PolicyError::other(NotSeen))?;
        self.last = Some((look.joints, v));
        Ok(look.joints + self.step(&v))
    }
    fn fine(
        &mut self,
        _: usize,
        theta_prev: &Joints,
        v_prev: &Vector4<f64>,
        _: &Truth,
    ) -> Result<Next, PolicyError> {
        self.update(theta_prev, v_prev);
        if (self.u_target.unwrap() - v_prev).norm() < 1.0 {
            return Ok(Next::Stop("within 1 px".into()));
        }
        Ok(Next::Move(theta_prev + self.step(v_prev)))
    }
    fn learn(&mut self, _: &TrialData) -> Result<Option<Learned>, PolicyError> {
        Ok(None)
    }
    fn abandon(&mut self) {
        self.last = None;
    }
    fn frozen(&self) -> Option<Box<dyn Policy + '_>> {
        Some(Box::new(self.clone()))
    }
    fn save_state(&self) -> Result<Option<serde_json::Value>, PolicyError> {
        Ok(Some(serde_json::json!({
            "j": self.j.as_slice(),
            "moves": self.moves,
        })))
    }
    fn restore_state(&mut self, state: &serde_json::Value) -> Result<(), PolicyError> {
        let j: Vec<f64> = serde_json::from_value(state["j"].clone())
            .map_err(|e| PolicyError::BadState(e.to_string()))?;
        if j.len() != 12 {
            return Err(PolicyError::BadState(format!("{} values of J", j.len())));
        }
        self.j = Matrix4x3::from_column_slice(&j);
        self.moves = state["moves"].as_u64().unwrap_or(0);
        Ok(())
    }
}

const TEXT: &str = "trials = 160\nrig = \"kinematic\"\nseed = 4\nfine_moves = 4\n\
    checkpoint_every = 40\n\
    [evaluation]\nevery = 50\ntargets = 12\n\
    [[events]]\nkind = \"segment\"\nat_step = 60\nsegment = \"tool\"\ndelta_mm = 80.0\n";

/// The run of the servo into `out`, stopped after trial `stop_at` if given, or resumed; the
/// checkpoint after trial 80 kept aside in `out/checkpoint-80.json`.
fn run(out: &Path, stop_at: Option<usize>, resume: bool) -> visuomotor::experiment::RunResult {
    let scn = common::scenario(TEXT).resolve();
    let stop = AtomicBool::new(false);
    let mut obs = OnTrial(|r: &TrialRecord, _: &Averages| {
        if r.trial == 81 {
            std::fs::copy(out.join("checkpoint.json"), out.join("checkpoint-80.json")).unwrap();
        }
        if Some(r.trial) == stop_at {
            stop.store(true, Ordering::SeqCst);
        }
    });
    let mut servo = Servo::new();
    let mut run = Run::new(&scn)
        .out(out)
        .policy(&mut servo)
        .stop_when(&stop)
        .observe(&mut obs);
    if resume {
        run = run.resume();
    }
    run.start().unwrap()
}

#[test]
fn a_policy_of_ones_own_gets_the_evaluation_the_checkpoints_and_its_step_events() {
    let whole = common::fresh_path("visuomotor-own-policy", "whole");
    let r = run(&whole, None, false);
    let s = &r.summary;
    assert_eq!(s.trials_done, 160);
    assert_eq!(
        s.learning_steps, 0,
        "a policy that does not learn makes no learning step"
    );
    // Its step clock counts completed trials: the elongation `at_step = 60` comes after the
    // 60th ok trial.
    let t = Trials::read(&whole.join("trials.csv")).unwrap();
    let ok: Vec<usize> = t.rows.iter().filter(|r| r.ok()).map(|r| r.trial).collect();
    assert!(ok.len() > 60, "{} ok trials", ok.len());
    let event = &s.events[0];
    assert_eq!(event.trial, ok[59] + 1, "{:?}", s.events);
    // Some trials ended early, with the reason; their later fine columns are empty.
    let csv = std::fs::read_to_string(whole.join("trials.csv")).unwrap();
    assert!(csv.contains(",stopped_early,within 1 px,"), "no early stop");
    // The held-out evaluation of its frozen copy: at step 0, every 50 steps of its clock, at
    // the end.
    let eval = std::fs::read_to_string(whole.join("eval.csv")).unwrap();
    let steps: Vec<&str> = eval
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(&steps[..3], ["0", "50", "100"], "{eval}");
    assert_eq!(
        steps.len(),
        1 + ok.len() / 50 + usize::from(!ok.len().is_multiple_of(50))
    );
    // Its state, its own JSON in policy_state.json; no learner state.
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("policy_state.json")).unwrap())
            .unwrap();
    assert_eq!(state["policy"], "test_servo");
    assert_eq!(state["state"]["j"].as_array().map(Vec::len), Some(12));
    assert!(!whole.join("learner_state.json").exists());

    // Stopped after trial 97, as if killed there: its last checkpoint is trial 80's, so
    // trials 81-97 run again from the policy's state of trial 80. Resumed: the same files.
    let part = common::fresh_path("visuomotor-own-policy", "part");
    let r = run(&part, Some(97), false);
    assert!(r.summary.interrupted && r.summary.trials_done == 97);
    let cp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(part.join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(cp["trial"], 97);
    assert!(cp["policy"]["j"].is_array() && cp["learner"].is_null());
    std::fs::copy(
        part.join("checkpoint-80.json"),
        part.join("checkpoint.json"),
    )
    .unwrap();
    let r = run(&part, None, true);
    assert_eq!(r.resumed_from, Some((80, None)));
    for f in ["trials.csv", "eval.csv", "policy_state.json"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(part.join(f)).unwrap(),
            "{f} differs after the resumption"
        );
    }
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&part);
}
