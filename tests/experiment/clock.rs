//! The paper's clock (issue 14): events timed on learning steps as well as trials, and the
//! `learning_step` column of trials.csv.

use crate::common::{self, scenario};
use visuomotor::experiment::Disturbances;
use visuomotor::report::Trials;
use visuomotor::scenario::{Clock, Now};

/// The lamp is dark for trials 5-14 (10 failed trials that teach nothing), so 20 learning steps
/// are completed only before trial 31: the elongation `at_step = 20` happens there, not at
/// trial 21; the noise `from_step = 25` starts with the 25th learning step done.
const TEXT: &str = "trials = 40\nrig = \"kinematic\"\nseed = 3\noracle = true\n\
    [learner]\nunits = 30\n\
    [[events]]\nkind = \"dimming\"\nfrom_trial = 5\nto_trial = 14\nfactor = 0.0\n\
    [[events]]\nkind = \"segment\"\nat_step = 20\nsegment = \"tool\"\ndelta_mm = 50.0\n\
    [[events]]\nkind = \"noise\"\nfrom_step = 25\nsigma = 3.0\n";

#[test]
fn events_on_the_step_clock_happen_after_that_many_learning_steps() {
    let scn = scenario(TEXT);
    let when: Vec<_> = scn.events.iter().map(|e| e.when()).collect();
    assert_eq!(when[1].clock, Clock::Step);
    let d = |trial, step| Disturbances::at(&scn.events, Now { trial, step });
    assert_eq!(d(40, 24).noise_sigma, None);
    assert_eq!(d(30, 25).noise_sigma, Some(3.0));

    let out = common::fresh_path("visuomotor-exp", "step-clock");
    let r = common::run_with_oracle(&scn, &out);
    let (s, oracle) = (r.summary, r.oracle);
    let t = Trials::read(&out.join("trials.csv")).unwrap();
    let text = std::fs::read_to_string(out.join("trials.csv")).unwrap();
    // Counted from the end of the row: `detail`, before it, is free text that may hold commas.
    let header: Vec<&str> = text.lines().next().unwrap().rsplit(',').collect();
    let col = header.iter().position(|h| *h == "learning_step").unwrap();
    let steps: Vec<usize> = text
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').nth(col).unwrap().parse().unwrap())
        .collect();
    // From 0; +1 after every trial that learned; a failed trial carries the next one's value.
    assert_eq!(steps[0], 0);
    for (k, r) in t.rows.iter().enumerate().take(39) {
        assert_eq!(
            steps[k + 1],
            steps[k] + usize::from(r.ok()),
            "trial {}",
            r.trial
        );
    }
    assert!((5..=14).all(|tr| t.rows[tr - 1].status == "target_not_seen"));
    let fired = steps.iter().position(|&st| st == 20).unwrap() + 1;
    assert!(
        fired > 21,
        "the 20th step is done before trial {fired}, not 21"
    );
    assert_eq!(s.events.len(), 1);
    assert_eq!(s.events[0].trial, fired, "the elongation on the step clock");
    // The oracle does not learn; it sees the event at the same trial as the learner did.
    let o = oracle.unwrap();
    assert_eq!(o.events[0].trial, fired);
    assert_eq!(o.learning_steps, 0);
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn an_event_takes_one_clock() {
    let bad = [
        (
            "[[events]]\nkind = \"segment\"\nat_trial = 3\nat_step = 2\nsegment = \"tool\"\ndelta_mm = 1\n",
            "events[0].at_step",
        ),
        (
            "[[events]]\nkind = \"segment\"\nsegment = \"tool\"\ndelta_mm = 1\n",
            "events[0].at_trial",
        ),
        (
            "[[events]]\nkind = \"noise\"\nfrom_trial = 3\nto_step = 9\nsigma = 1\n",
            "events[0].from_step",
        ),
        (
            "[[events]]\nkind = \"encoder_drift\"\njoint = 1\nfrom_step = 9\noffset_deg = 1\n",
            "events[0].to_step",
        ),
        (
            "[[events]]\nkind = \"camera_drift\"\ncamera = 0\nfrom_step = 9\nto_step = 3\n",
            "events[0].to_step",
        ),
    ];
    for (text, key) in bad {
        let e = visuomotor::scenario::Scenario::from_str_at(text, std::path::Path::new("t.toml"))
            .unwrap_err();
        assert_eq!(e.key(), Some(key), "{text}: {e}");
    }
    // Step 0 is a valid start (before the first learning step); trial 0 is not.
    assert!(
        visuomotor::scenario::Scenario::from_str_at(
            "[[events]]\nkind = \"noise\"\nfrom_step = 0\nsigma = 1\n",
            std::path::Path::new("t.toml")
        )
        .is_ok()
    );
}
