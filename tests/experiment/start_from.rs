//! `[learner] from` (issue 16): a run starts from the network an earlier run saved.

use crate::common::{self, bin, scenario_at};
use visuomotor::learn::LearnerState;
use visuomotor::report::read_network;

const FIRST: &str = "trials = 80\nrig = \"kinematic\"\nseed = 2\n[learner]\nunits = 30\n";

fn state(dir: &std::path::Path) -> LearnerState {
    LearnerState::from_json(&std::fs::read_to_string(dir.join("learner_state.json")).unwrap())
        .unwrap()
}

#[test]
fn a_run_goes_on_from_a_saved_network_and_its_step_count() {
    let dir = common::scratch("visuomotor-exp", "from");
    let first = dir.join("first");
    common::run(&scenario_at(FIRST, dir.join("first.toml")), &first);
    let saved = state(&first);
    assert!(saved.steps > 60);
    // A relative path is relative to the scenario file's folder.
    for restart in [false, true] {
        let text = format!(
            "trials = 20\nrig = \"kinematic\"\nseed = 9\nsnapshots = [0]\n[learner]\nunits = 30\n\
             from = \"first/learner_state.json\"\nrestart_schedules = {restart}\n"
        );
        let scn = scenario_at(&text, dir.join("second.toml"));
        assert_eq!(scn.learner.from, Some(dir.join("first/learner_state.json")));
        let second = dir.join(format!("second-{restart}"));
        let s = common::run(&scn, &second);
        // It started from the saved units (its snapshot at trial 0 is the saved w) ...
        let w0 = read_network(&second.join("network/t00000.csv")).unwrap();
        let saved_w: Vec<[f64; 4]> = saved.units.iter().map(|u| u.w).collect();
        assert_eq!(w0, saved_w);
        // ... and its schedules went on from the saved step count, or began again.
        let steps = state(&second).steps;
        let base = if restart { 0 } else { saved.steps };
        assert_eq!(steps, base + s.learning_steps as u64, "restart = {restart}");
        // The run's scenario.toml says where it started.
        let again = std::fs::read_to_string(second.join("scenario.toml")).unwrap();
        assert!(again.contains("first/learner_state.json"), "{again}");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_saved_network_that_does_not_fit_is_one_clear_error() {
    let dir = common::scratch("visuomotor-exp", "from-bad");
    let first = dir.join("first");
    common::run(&scenario_at(FIRST, dir.join("first.toml")), &first);
    let text = std::fs::read_to_string(first.join("learner_state.json")).unwrap();
    std::fs::write(
        dir.join("v999.json"),
        text.replacen("\"schema_version\":3", "\"schema_version\":999", 1),
    )
    .unwrap();
    let cases = [
        (
            "units = 40\nfrom = \"first/learner_state.json\"",
            "neural gas of 30 units",
        ),
        (
            "algorithm = \"extended_som\"\nlattice = [3, 3, 3]\nfrom = \"first/learner_state.json\"",
            "the scenario's [learner] is an extended SOM",
        ),
        ("units = 30\nfrom = \"v999.json\"", "schema_version 999"),
        (
            "units = 30\nfrom = \"missing.json\"",
            "missing.json: cannot read it",
        ),
    ];
    for (learner, expect) in cases {
        let p = dir.join("second.toml");
        std::fs::write(
            &p,
            format!("trials = 5\nrig = \"kinematic\"\n[learner]\n{learner}\n"),
        )
        .unwrap();
        let o = dir.join("o");
        let out = bin()
            .arg("run")
            .arg(&p)
            .arg("--out")
            .arg(&o)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{learner}: {err}");
        assert!(
            err.contains("learner.from") && err.contains(expect),
            "{learner}: {err}"
        );
        assert_eq!(
            err.lines().filter(|l| l.starts_with("error")).count(),
            1,
            "{err}"
        );
        assert!(!o.exists(), "nothing written for {learner}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
