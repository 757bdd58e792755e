//! Regression tests on positioning-error curves (issue 7).
//!
//! The figure scenarios of `scenarios/` run with their fixed seeds on the kinematic rig (fast;
//! the same learner and cameras as the rapier rig), plus one shorter run of Fig. 7 on the rapier
//! rig. Their moving-average error curves (alpha = 0.03), sampled every 100 trials, are held
//! against reference curves stored in `tests/reference/`:
//!
//! * tolerance band: every sampled value within 15% + 0.3 mm of the reference. Runs are
//!   deterministic, so today the curves match exactly; the band leaves room for changes that
//!   reorder floating-point sums, and none for a change that alters learning.
//! * the paper's qualitative claims, as assertions with the bounds documented at each one.
//!
//! Regenerate the references after an intended change of learning behaviour with
//! `VISUOMOTOR_REGENERATE=1 cargo test --release --test tests regression:: -- --nocapture` and commit
//! them with the reason; it prints, per reference and curve, the largest change and the values
//! at trials 1000-4000 against the reference it replaces (name those claims in the commit).
//! Under CI (`CI` set and not `false`/`0`) the switch is refused: every regression test then
//! fails with a message, since an overwrite that passes would make the tests unable to fail.

/// The differential test: a reference implementation of eqs. (2)-(21) side by side with the
/// library's learners (issue 14).
mod reference;

use crate::common::{self, root};
use std::path::Path;
use visuomotor::experiment::RunSummary;
use visuomotor::report::Trials;
use visuomotor::scenario::{RigKind, Scenario};

/// Whether `VISUOMOTOR_REGENERATE` asks to overwrite the references; refused (a panic naming
/// both variables) under CI, where it would turn every curve check into a pass.
fn regenerating() -> bool {
    let on = std::env::var_os("VISUOMOTOR_REGENERATE").is_some();
    if on && common::under_ci() {
        panic!(
            "VISUOMOTOR_REGENERATE is refused under CI (CI={:?}): regenerating overwrites the \
             references and passes, so no curve would be checked; regenerate on a work machine \
             and commit the references with the reason",
            std::env::var("CI").unwrap_or_default()
        );
    }
    on
}

fn run(
    name: &str,
    rig: RigKind,
    trials: Option<usize>,
    tag: &str,
) -> (Trials, RunSummary, Scenario) {
    // Refused under CI before anything runs.
    regenerating();
    let path = root().join("scenarios").join(format!("{name}.toml"));
    let mut scn = Scenario::load(&path).unwrap();
    scn.rig = rig;
    scn.oracle = false;
    if let Some(t) = trials {
        scn.trials = t;
    }
    let out = common::fresh_path("visuomotor-reg", &format!("{name}-{tag}"));
    let s = common::run(&scn, &out);
    let t = Trials::read(&out.join("trials.csv")).unwrap();
    let _ = std::fs::remove_dir_all(&out);
    (t, s, scn)
}

/// The curves sampled every 100 trials: rows of (trial, coarse, fine1, ..., fineK).
fn sampled(t: &Trials) -> Vec<Vec<f64>> {
    let last = t.rows.len();
    (1..=last / 100)
        .map(|k| {
            let at = k * 100;
            let mut row = vec![at as f64];
            for which in 0..=t.fine_moves {
                row.push(t.average_at(which, at).unwrap_or(f64::NAN));
            }
            row
        })
        .collect()
}

fn check_reference(name: &str, t: &Trials) {
    let path = root().join("tests/reference").join(format!("{name}.csv"));
    let rows = sampled(t);
    if regenerating() {
        let mut s = String::from("trial,coarse_mm");
        for n in 1..=t.fine_moves {
            s += &format!(",fine{n}_mm");
        }
        s += "\n";
        for r in &rows {
            s += &r
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(",");
            s += "\n";
        }
        print_changes(name, &path, &rows);
        std::fs::write(&path, s).unwrap();
        return;
    }
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|_| panic!("missing {}: regenerate the references", path.display()));
    let reference: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(
        reference.len(),
        rows.len(),
        "{name}: number of sampled points"
    );
    for (r, m) in reference.iter().zip(&rows) {
        assert_eq!(r.len(), m.len(), "{name}: columns");
        for (c, (a, b)) in r.iter().zip(m).enumerate().skip(1) {
            let band = 0.15 * a.abs() + 0.3;
            assert!(
                (a - b).abs() <= band,
                "{name}, trial {}, column {c}: measured {b:.3} mm, reference {a:.3} mm (band {band:.3})",
                r[0]
            );
        }
    }
}

/// On regeneration: what changed against the reference being replaced, per curve (coarse,
/// each fine move) the values at the claims' trials (1000, 2000, 3000, 4000 when sampled) and
/// the largest change, so that the commit can name the claims that moved.
fn print_changes(name: &str, path: &Path, rows: &[Vec<f64>]) {
    let Ok(text) = std::fs::read_to_string(path) else {
        eprintln!("{name}: new reference ({} points)", rows.len());
        return;
    };
    let old: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').filter_map(|v| v.parse().ok()).collect())
        .collect();
    if old.len() != rows.len() {
        eprintln!(
            "{name}: {} sampled points, the old reference had {}",
            rows.len(),
            old.len()
        );
    }
    let columns = rows.first().map_or(0, |r| r.len());
    let mut unchanged = true;
    for c in 1..columns {
        let label = if c == 1 {
            "coarse".to_string()
        } else {
            format!("fine{}", c - 1)
        };
        let pairs: Vec<(f64, f64, f64)> = old
            .iter()
            .zip(rows)
            .filter_map(|(o, n)| Some((n[0], *o.get(c)?, *n.get(c)?)))
            .collect();
        let worst = pairs
            .iter()
            .map(|(_, o, n)| (n - o).abs())
            .fold(0.0, f64::max);
        if worst < 5e-5 {
            continue;
        }
        unchanged = false;
        let at: Vec<String> = pairs
            .iter()
            .filter(|(t, _, _)| [1000.0, 2000.0, 3000.0, 4000.0].contains(t))
            .map(|(t, o, n)| format!("t{t}: {o:.3} -> {n:.3}"))
            .collect();
        eprintln!(
            "{name} {label}: largest change {worst:.3} mm; {}",
            at.join(", ")
        );
    }
    if unchanged {
        eprintln!("{name}: unchanged");
    }
}

/// The robust recovery of the first geometry event (learning steps, fine move 1), with a
/// finite baseline; None (which the tests treat as a failure) when it did not recover.
fn recovery(s: &RunSummary) -> Option<usize> {
    let e = s.events.first().expect("a geometry event");
    assert!(
        e.baseline_mm.is_some_and(f64::is_finite),
        "baseline {:?}",
        e.baseline_mm
    );
    e.recovery_steps
}

#[test]
fn fig7_neural_gas_curve_and_claims() {
    let (t, s, _) = run("fig7-neural-gas", RigKind::Kinematic, None, "k");
    check_reference("fig7-neural-gas-kinematic", &t);
    // Learning works: after 3000 trials the fine-move error is a small fraction of its start
    // and visual feedback helps (each fine move lowers the average).
    let start = t.average_at(1, 100).unwrap();
    let pre = t.average_at(1, 3000).unwrap();
    assert!(
        pre < 0.1 * start,
        "fine move 1: {start:.1} mm at 100, {pre:.1} mm at 3000"
    );
    // Our measured level (README): moving average 5.8 mm at trial 3000 on this seed, mean over
    // trials 2501-3000 about 5 mm, median 3.5 mm; the bound is 8 mm. (The paper: 1.3 mm.)
    assert!(pre < 8.0, "fine move 1 at trial 3000: {pre:.2} mm");
    let (median, _) = t.fine1_quantiles(3000, 500).unwrap();
    assert!(
        median < 5.0,
        "median fine-move error over trials 2501-3000: {median:.2} mm"
    );
    for n in 1..=5 {
        assert!(
            t.average_at(n, 3000).unwrap() < t.average_at(n - 1, 3000).unwrap() + 0.05,
            "fine move {n} no better than {}",
            n - 1
        );
    }
    // Re-adaptation after +100 mm: the paper's "about 300 trials"; the issue's bound is 400.
    let r = recovery(&s).expect("recovers within the run");
    assert!(r <= 400, "recovery took {r} trials");
    // The elongation is felt: the coarse error jumps (the event is on the step clock, "after
    // 3000 training steps": the trial it happened before is in the summary).
    let at = s.events[0].trial;
    assert!(
        at > 3000,
        "3000 learning steps take more than 3000 trials when trials fail"
    );
    assert!(t.average_at(0, at + 49).unwrap() > 1.5 * t.average_at(0, at - 1).unwrap());
}

#[test]
fn fig10_extended_som_curve_and_equivalence_with_the_neural_gas() {
    let (t, s, _) = run("fig10-extended-som", RigKind::Kinematic, None, "k");
    check_reference("fig10-extended-som-kinematic", &t);
    let (ng, _, _) = run("fig7-neural-gas", RigKind::Kinematic, Some(3000), "k3000");
    // "Qualitative and quantitative equivalence": medians over trials 2501-3000 within a
    // factor of 1.5 of each other (the moving average at one trial swings with outliers).
    let (a, b) = (
        t.fine1_quantiles(3000, 500).unwrap().0,
        ng.fine1_quantiles(3000, 500).unwrap().0,
    );
    assert!(
        a / b < 1.5 && b / a < 1.5,
        "SOM {a:.2} mm, neural gas {b:.2} mm (medians, trials 2501-3000)"
    );
    // The paper: the same adaptive response as the neural gas (about 300 trials). Measured here:
    // about 630 trials on this seed (README); asserted: it re-adapts within 1000 trials.
    assert!(
        recovery(&s).is_some_and(|r| r <= 1000),
        "SOM recovery {:?}",
        recovery(&s)
    );
}

#[test]
fn fig8_collective_learning_beats_independent_learning() {
    let (col, _, _) = run("fig8-collective", RigKind::Kinematic, None, "k");
    let (ind, _, _) = run("fig8-independent", RigKind::Kinematic, None, "k");
    check_reference("fig8-collective-kinematic", &col);
    check_reference("fig8-independent-kinematic", &ind);
    let bad = |t: &Trials, at: usize| 1.0 - t.p_within(at, 200, 5.0);
    // The paper: the independently learning net stays erroneous in about one trial of three;
    // measured here: failed or beyond 5 mm in more than a quarter of the last 200 trials.
    assert!(
        bad(&ind, 4000) > 0.25,
        "independent: {:.0}% bad at 4000",
        100.0 * bad(&ind, 4000)
    );
    // "After only a few hundred trials the collective algorithm already performs better than the
    // independently learning system ever achieves": P_1000(R) of collective above P_4000(R) of
    // independent for R = 5 and 10 mm.
    for r in [5.0, 10.0, 20.0] {
        let (c, i) = (col.p_within(1500, 200, r), ind.p_within(4000, 200, r));
        eprintln!("R = {r} mm: collective P_1500 = {c:.2}, independent P_4000 = {i:.2}");
        assert!(
            c > i,
            "R = {r} mm: collective P_1500 = {c:.2}, independent P_4000 = {i:.2}"
        );
    }
}

#[test]
fn fig9_more_units_need_fewer_fine_moves() {
    let path = root().join("scenarios/fig9-units.toml");
    let scn = Scenario::load(&path).unwrap();
    let runs = scn.expand(&path).unwrap();
    let finals: Vec<(usize, RunSummary)> = runs
        .iter()
        .filter(|(_, r)| [50, 300, 1000].contains(&r.learner.config.units()))
        .map(|(label, r)| {
            let out = common::temp_path("visuomotor-reg", &format!("fig9-{label}"));
            let s = common::run(r, &out);
            let _ = std::fs::remove_dir_all(&out);
            (r.learner.config.units(), s)
        })
        .collect();
    // No run gets stuck: an arm that ended a trial just above the table once refused every
    // later motion (N = 50 failed 87% of its trials before `go_to_rest` learned to retreat).
    for (n, s) in &finals {
        let failed: usize = s.failed.values().sum();
        assert!(
            failed * 4 < s.trials_done,
            "N = {n}: {failed} of {} trials failed: {:?}",
            s.trials_done,
            s.failed
        );
    }
    let err = |s: &RunSummary, k: usize| {
        s.final_error_mm[&if k == 0 {
            "coarse".to_string()
        } else {
            format!("fine{k}")
        }]
            .unwrap()
    };
    // More units: a smaller coarse error than with few units, and no more fine moves for the
    // same precision. (Measured: N = 300 and N = 1000 end at about the same coarse error, see
    // the README; the paper's Fig. 9 keeps improving with N.)
    let (n50, n300, n1000) = (&finals[0].1, &finals[1].1, &finals[2].1);
    eprintln!(
        "coarse: N=50 {:.1}, N=300 {:.1}, N=1000 {:.1} mm",
        err(n50, 0),
        err(n300, 0),
        err(n1000, 0)
    );
    assert!(err(n300, 0) < 0.5 * err(n50, 0) && err(n1000, 0) < 0.5 * err(n50, 0));
    let moves_to = |s: &RunSummary, r: f64| (0..=9).find(|&k| err(s, k) <= r).unwrap_or(10);
    for r in [3.0, 5.0] {
        eprintln!(
            "R = {r} mm: fine moves N=50 {}, N=300 {}, N=1000 {}",
            moves_to(n50, r),
            moves_to(n300, r),
            moves_to(n1000, r)
        );
        assert!(
            moves_to(n300, r) <= moves_to(n50, r) && moves_to(n1000, r) <= moves_to(n50, r),
            "R = {r}"
        );
    }
}

#[test]
fn fig7_on_the_rapier_rig_short() {
    let (t, _, _) = run("fig7-neural-gas", RigKind::Rapier, Some(1000), "r");
    check_reference("fig7-neural-gas-rapier-1000", &t);
    let start = t.average_at(1, 100).unwrap();
    let end = t.average_at(1, 1000).unwrap();
    assert!(
        end < 0.35 * start,
        "fine move 1: {start:.1} mm at 100, {end:.1} mm at 1000"
    );
}

#[test]
fn references_are_not_regenerated_by_accident() {
    // The references exist and hold curves that fall: a check that the files are real.
    for name in [
        "fig7-neural-gas-kinematic",
        "fig10-extended-som-kinematic",
        "fig8-collective-kinematic",
        "fig7-neural-gas-rapier-1000",
    ] {
        let p: &Path = &root().join("tests/reference").join(format!("{name}.csv"));
        let text = std::fs::read_to_string(p).unwrap_or_else(|_| panic!("{}", p.display()));
        let fine1: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
            .collect();
        assert!(fine1.len() >= 10);
        assert!(fine1[fine1.len() / 2] < fine1[0], "{name}");
    }
}

/// The regeneration switch cannot turn a CI run's regression tests into overwrites that pass:
/// a regression test run with `VISUOMOTOR_REGENERATE=1` and `CI=true` (this test binary,
/// started again on one test) fails with a message naming both, and the reference is left as
/// it was.
#[test]
fn regeneration_is_refused_under_ci() {
    let name = "fig7_neural_gas_curve_and_claims";
    let reference = root().join("tests/reference/fig7-neural-gas-kinematic.csv");
    let before = std::fs::read(&reference).unwrap();
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            &format!("regression::{name}"),
            "--test-threads=1",
        ])
        .env("VISUOMOTOR_REGENERATE", "1")
        .env("CI", "true")
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("1 passed") || text.contains("1 failed"),
        "the test {name} did not run: {text}"
    );
    assert!(
        !out.status.success(),
        "VISUOMOTOR_REGENERATE=1 with CI=true: {name} passed (it regenerated): {text}"
    );
    assert!(
        text.contains("VISUOMOTOR_REGENERATE") && text.contains("refused under CI"),
        "{name} failed, but not with the refusal: {text}"
    );
    assert_eq!(
        std::fs::read(&reference).unwrap(),
        before,
        "the reference changed"
    );
}
