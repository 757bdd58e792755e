//! The combined table of a scenario's runs (`sweep.csv`).

use super::output::RunSummary;
use super::run::RunOutcome;

/// One row of [`sweep_table`]: a run (a point of a sweep) and the values of its swept keys.
#[derive(Debug, Clone, Copy)]
pub struct SweepRow<'a> {
    /// The point's label (empty for a single run: the row is named after the scenario).
    pub label: &'a str,
    /// The value of each swept key (as in `sweep-plan.json`).
    pub values: &'a [String],
    /// The run's fine moves: `final_fine_mm` is the error after the last one.
    pub fine_moves: usize,
    pub summary: &'a RunSummary,
    /// The oracle's summary, if the run had an oracle pass.
    pub oracle: Option<&'a RunSummary>,
}

/// The combined table of a scenario's runs (what `visuomotor run` prints), without swept keys.
pub fn results_table(outcomes: &[RunOutcome], fine_moves: usize) -> String {
    let rows: Vec<SweepRow> = outcomes
        .iter()
        .map(|(label, s, o)| SweepRow {
            label,
            values: &[],
            fine_moves,
            summary: s,
            oracle: o.as_ref(),
        })
        .collect();
    sweep_table(&[], &rows)
}

/// A CSV field: quoted if it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `sweep.csv`: one row per run with its label, the value of each swept key (one column per
/// key, named by the dotted key), the seed, the final moving averages (mm), failures, recovery
/// (learning steps, fine move 1) of the geometry events and the oracle's fine-move-1 error.
pub fn sweep_table(keys: &[String], rows: &[SweepRow]) -> String {
    let mut table = String::from("run,");
    for k in keys {
        table += &csv_field(k);
        table.push(',');
    }
    table += "seed,trials_done,ok,failed,coarse_mm,fine1_mm,final_fine_mm,recovery_steps,oracle_fine1_mm\n";
    let mm = |x: Option<f64>| x.map(|v| format!("{v:.3}")).unwrap_or_default();
    for row in rows {
        let s = row.summary;
        let fe = |k: &str| mm(s.final_error_mm.get(k).copied().flatten());
        let rec = s
            .events
            .iter()
            .filter_map(|e| e.recovery_steps)
            .map(|r| r.to_string())
            .collect::<Vec<_>>()
            .join(";");
        let of = mm(row
            .oracle
            .and_then(|o| o.final_error_mm.get("fine1").copied().flatten()));
        table += &csv_field(if row.label.is_empty() {
            &s.scenario
        } else {
            row.label
        });
        table.push(',');
        for v in row.values {
            table += &csv_field(v);
            table.push(',');
        }
        table += &format!(
            "{},{},{},{},{},{},{},{},{}\n",
            s.seed,
            s.trials_done,
            s.ok_trials,
            s.failed.values().sum::<usize>(),
            fe("coarse"),
            fe("fine1"),
            fe(&format!("fine{}", row.fine_moves)),
            rec,
            of
        );
    }
    table
}

/// `sweep.csv` of a sweep's outcomes (matched to the plan's points by label, in the plan's
/// order; a point without an outcome has no row), with one column per swept key.
pub fn plan_table(plan: &crate::scenario::SweepPlan, outcomes: &[RunOutcome]) -> String {
    let rows: Vec<SweepRow> = plan
        .points
        .iter()
        .filter_map(|p| {
            let (_, s, o) = outcomes.iter().find(|(label, _, _)| *label == p.label)?;
            Some(SweepRow {
                label: &p.label,
                values: &p.values,
                fine_moves: p.fine_moves,
                summary: s,
                oracle: o.as_ref(),
            })
        })
        .collect();
    sweep_table(&plan.keys, &rows)
}
