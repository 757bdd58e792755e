//! Defaults a scenario of one's own relies on (issue 13): every documented section may be
//! present and empty, `[learner]` needs no `algorithm`, the initial boxes derive from the
//! scenario, and what `on_rejected` does with a refused command.

use crate::common::{self, scenario};
use visuomotor::experiment::{self, Executed, OnTrial, Run, Stage, TrialRecord, TrialStatus};
use visuomotor::learn::{LearnerConfig, NeuralGasConfig};
use visuomotor::robot::ArmModel;
use visuomotor::scenario::{OnRejected, Scenario};

/// Every section docs/scenarios.md documents, present and empty.
const EMPTY_SECTIONS: &str = "events = []\nsnapshots = []\n\n[learner]\n\n[learner.init]\n\n\
    [cameras]\n\n[cameras.lamp]\n\n[cameras.noise]\n\n[cameras.detector]\n\n[safety]\n\n\
    [safety.table]\n\n[safety.workspace]\n\n[sampler]\n\n[servo]\n\n[motion]\n\n[hardware]\n\n\
    [sweep]\n";

#[test]
fn every_documented_section_may_be_present_and_empty() {
    let scn = scenario(EMPTY_SECTIONS);
    let mut expected = Scenario {
        name: "test".into(),
        ..Scenario::default()
    };
    expected.sweep = None;
    assert_eq!(scn, expected);
    assert_eq!(
        scn.expand(std::path::Path::new("test.toml")).unwrap().len(),
        1
    );
    // And the same through the command line.
    let dir = common::scratch("visuomotor-exp", "empty-sections");
    let p = dir.join("empty.toml");
    std::fs::write(&p, EMPTY_SECTIONS).unwrap();
    let out = common::bin().arg("check").arg(&p).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_learner_needs_no_algorithm_and_its_boxes_derive_from_the_scenario() {
    let scn = scenario("[learner]\nunits = 40\n");
    assert!(matches!(
        scn.learner.config,
        LearnerConfig::NeuralGas(NeuralGasConfig { units: 40, .. })
    ));
    assert_eq!(scn.learner.on_rejected, OnRejected::NearestSafe);
    // Not derived on reading (a sweep over the cameras or the sampler derives per point) ...
    assert_eq!(scn.learner.config.init().output_min, None);
    // ... but for the run, from the sampler's joint ranges and the cameras' images.
    let text = "[sampler]\njoint_ranges = [[-0.5, 0.5], [0.0, 1.0], [-3.5, -2.0]]\n\n\
                [[cameras.cameras]]\nwidth = 640\nheight = 400\n\n\
                [[cameras.cameras]]\nwidth = 320\nheight = 200\nposition = [2.9, -1.3, 1.4]\n";
    let r = scenario(text).resolve();
    let init = r.learner.config.init();
    assert_eq!(init.output_min, Some([-0.5, 0.0, -3.5]));
    assert_eq!(init.output_max, Some([0.5, 1.0, -2.0]));
    assert_eq!(init.input_min, Some([0.0; 4]));
    assert_eq!(init.input_max, Some([640.0, 400.0, 320.0, 200.0]));
    assert_eq!(r.resolve(), r, "idempotent");
    // A given value stays.
    let r = scenario("[learner]\ninit = { output_max = [1.0, 1.0, -1.0] }\n").resolve();
    assert_eq!(r.learner.config.init().output_max, Some([1.0, 1.0, -1.0]));
    assert_eq!(
        r.learner.config.init().output_min,
        Some(r.sampler.joint_ranges.map(|[lo, _]| lo))
    );
    // The run's scenario.toml holds the derived values, and reads back to the same scenario.
    let again = scenario(&scenario(text).resolve().to_toml());
    assert_eq!(again.resolve(), scenario(text).resolve());
    assert_eq!(
        *again.resolve().scenario(),
        again,
        "as run: nothing left to derive"
    );
}

/// Theta started where joint 3 cannot go (+-90 deg; its range is -225..45, the working range
/// -225..-95): with "skip" the coarse moves beyond the limit are refused and teach nothing; with
/// "nearest_safe" they are clamped into the limits, executed, and learned from.
#[test]
fn nearest_safe_executes_the_clamped_command_and_learns_from_it() {
    const BAD: &str = "trials = 60\nrig = \"kinematic\"\nseed = 5\n\n[learner]\nunits = 30\n\
        init = { output_min = [-1.5, -1.5, -1.5], output_max = [1.5, 1.5, 1.5] }\n";
    let limits = ArmModel::puma562().unwrap().joint_limits();
    let mut records: Vec<TrialRecord> = Vec::new();
    let collect = |on_rejected: &str, records: &mut Vec<TrialRecord>| {
        let scn = scenario(&format!("{BAD}on_rejected = \"{on_rejected}\"\n"));
        let out = common::fresh_path("visuomotor-exp", &format!("clamp-{on_rejected}"));
        let mut obs = OnTrial(|r: &TrialRecord, _: &_| records.push(r.clone()));
        let s = Run::new(&scn.resolve())
            .out(&out)
            .oracle(false)
            .observe(&mut obs)
            .start()
            .unwrap()
            .summary;
        let _ = std::fs::remove_dir_all(out);
        s
    };
    let skip = collect("skip", &mut records);
    let refused = records
        .iter()
        .filter(|r| {
            r.status
                == TrialStatus::Rejected {
                    stage: Stage::Coarse,
                    zone: None,
                }
        })
        .count();
    assert!(refused >= 10, "skip: {:?}", skip.failed);
    assert!(records.iter().all(|r| r.executed == Executed::AsCommanded));
    assert!(records.iter().all(|r| r.learned == r.ok()));
    assert_eq!(skip.learning_steps, skip.ok_trials);
    assert!(skip.executed.is_empty());

    records.clear();
    let safe = collect("nearest_safe", &mut records);
    assert_eq!(
        safe.failed.get("coarse_rejected_limits"),
        None,
        "{:?}",
        safe.failed
    );
    let clamped: Vec<_> = records
        .iter()
        .filter(|r| r.executed == Executed::Clamped)
        .collect();
    assert!(clamped.len() >= 10, "{:?}", safe.executed);
    assert_eq!(safe.executed.get("clamped"), Some(&clamped.len()));
    for r in &clamped {
        assert!(r.ok() && r.learned, "trial {}: {}", r.trial, r.status);
        // The coarse move went where the arm can go: inside the limits (the clamp), measured.
        let coarse = r
            .moves
            .iter()
            .find(|m| m.stage == experiment::output::Stage::Coarse);
        let q = coarse.expect("the coarse move was executed").joints;
        for (k, (lo, hi)) in limits.into_iter().enumerate() {
            assert!(
                q[k] >= lo - 1e-9 && q[k] <= hi + 1e-9,
                "trial {}: joint {} at {}",
                r.trial,
                k + 1,
                q[k]
            );
        }
        assert!(r.coarse_mm.is_some() && r.fine_mm[0].is_some());
    }
    assert_eq!(safe.learning_steps, safe.ok_trials);
    assert!(safe.learning_steps > skip.learning_steps);
}
