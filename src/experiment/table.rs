//! The combined table of a scenario's runs (`sweep.csv`).

use super::run::RunOutcome;

/// The combined table of a scenario's runs (`sweep.csv`, and what `visuomotor run` prints): one
/// row per run with the final moving averages (mm), failures, recovery (learning steps, fine move 1) of the
/// geometry events and the oracle's fine-move-1 error.
pub fn results_table(outcomes: &[RunOutcome], fine_moves: usize) -> String {
    let mut table = String::from(
        "run,seed,trials_done,ok,failed,coarse_mm,fine1_mm,final_fine_mm,recovery_steps,oracle_fine1_mm\n",
    );
    let mm = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    for (label, s, o) in outcomes {
        let fe = |k: &str| mm(s.final_error_mm.get(k).copied().flatten());
        let rec = s
            .events
            .iter()
            .filter_map(|e| e.recovery_steps)
            .map(|r| r.to_string())
            .collect::<Vec<_>>()
            .join(";");
        let of = mm(o
            .as_ref()
            .and_then(|o| o.final_error_mm.get("fine1").copied().flatten()));
        table += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            if label.is_empty() { &s.scenario } else { label },
            s.seed,
            s.trials_done,
            s.ok_trials,
            s.failed.values().sum::<usize>(),
            fe("coarse"),
            fe("fine1"),
            fe(&format!("fine{fine_moves}")),
            rec,
            of
        );
    }
    table
}
