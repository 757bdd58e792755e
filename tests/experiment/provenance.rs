//! Provenance and schema versions (issue 19): a run folder says which build, command and host
//! made it, and the readers refuse a file of a schema version they do not know.

use crate::common::{self, scenario};
use visuomotor::learn::{LearnError, LearnerState};
use visuomotor::report::{ReportError, Trials, read_summary};

#[test]
fn a_run_folder_names_its_build_command_host_and_times() {
    let scn = scenario("trials = 5\nrig = \"kinematic\"\n[learner]\nunits = 20\n");
    let out = common::fresh_path("visuomotor-exp", "provenance");
    common::run(&scn, &out);
    let p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("provenance.json")).unwrap())
            .unwrap();
    assert_eq!(p["crate_version"], env!("CARGO_PKG_VERSION"));
    let commit = p["git_commit"].as_str().unwrap();
    assert!(
        commit == "unknown"
            || (commit.len() == 40 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "{commit}"
    );
    assert!(["true", "false", "unknown"].contains(&p["git_dirty"].as_str().unwrap()));
    // cargo's PROFILE for the build script: "release" for --release, "debug" otherwise.
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    assert_eq!(p["build_profile"], profile);
    assert!(!p["command_line"].as_array().unwrap().is_empty());
    assert!(p["host_cores"].as_u64().unwrap() >= 1);
    let (start, end) = (
        p["started_utc"].as_str().unwrap(),
        p["finished_utc"].as_str().unwrap(),
    );
    assert!(start.ends_with('Z') && end >= start, "{start} .. {end}");
    assert_eq!(p["schemas"]["trials.csv"], 2);
    assert_eq!(p["schemas"]["learner_state.json"], 3);
    // Every file carries its version.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["schema_version"], 2);
    let state = std::fs::read_to_string(out.join("learner_state.json")).unwrap();
    assert!(state.starts_with(r#"{"schema_version":3,"#));
    let trials = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    assert!(trials.lines().next().unwrap().ends_with(",schema_version"));
    assert!(trials.lines().skip(1).all(|l| l.ends_with(",2")));
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn readers_refuse_an_unknown_schema_version_naming_the_file() {
    let scn = scenario("trials = 3\nrig = \"kinematic\"\n[learner]\nunits = 20\n");
    let out = common::fresh_path("visuomotor-exp", "schema");
    common::run(&scn, &out);
    let edit = |file: &str, from: &str, to: &str| {
        let p = out.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{file}");
        std::fs::write(&p, text.replace(from, to)).unwrap();
    };
    assert!(read_summary(&out).is_ok() && Trials::read(&out.join("trials.csv")).is_ok());
    edit(
        "summary.json",
        "\"schema_version\": 2",
        "\"schema_version\": 999",
    );
    let e = read_summary(&out).unwrap_err();
    assert!(matches!(e, ReportError::Schema { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("summary.json") && msg.contains("999") && msg.contains("1 to 2"),
        "{msg}"
    );
    edit("trials.csv", ",2\n", ",999\n");
    let e = Trials::read(&out.join("trials.csv")).unwrap_err();
    assert!(
        e.to_string().contains("trials.csv") && e.to_string().contains("999"),
        "{e}"
    );
    edit(
        "learner_state.json",
        "\"schema_version\":3",
        "\"schema_version\":999",
    );
    let text = std::fs::read_to_string(out.join("learner_state.json")).unwrap();
    let e = LearnerState::from_json(&text).unwrap_err();
    assert!(
        matches!(e, LearnError::FormatVersion { found: 999, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("schema_version 999"), "{e}");
    let _ = std::fs::remove_dir_all(out);
}
