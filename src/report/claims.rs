//! The paper's claims against what the runs measured, and `report.md` with the table and the
//! figures.

use super::figures::{FIG8_WINDOW, final_key};
use super::{ReportError, Runs, Trials};
use crate::experiment::RunSummary;
use std::fmt::Write as _;
use std::path::Path;

/// Measured values next to the paper's claims.
#[derive(Debug, Clone, Default)]
pub struct Claims {
    pub rows: Vec<(String, String, String)>,
}

fn fmt(x: Option<f64>, unit: &str) -> String {
    x.map(|v| format!("{v:.2} {unit}"))
        .unwrap_or_else(|| "n/a".into())
}

/// The claims table from the runs' results.
pub fn claims(runs: &Runs) -> Result<Claims, ReportError> {
    let mut c = Claims::default();
    let ng = runs.trials("fig7-neural-gas")?;
    let som = runs.trials("fig10-extended-som")?;
    let ng_s = runs.summary("fig7-neural-gas")?;
    let som_s = runs.summary("fig10-extended-som")?;
    // Each run's own last trial before its first event: on the learning-step clock the
    // elongation happens at a different trial in each run.
    let pre = |s: &RunSummary, t: &Trials| {
        s.events
            .first()
            .map(|e| e.trial - 1)
            .unwrap_or(t.rows.len())
    };
    let (t_ng, t_som) = (pre(&ng_s, &ng), pre(&som_s, &som));
    c.rows.push(error_claim(
        runs,
        "fig7-neural-gas",
        "Neural gas",
        &ng,
        t_ng,
    ));
    c.rows.push(error_claim(
        runs,
        "fig10-extended-som",
        "Extended SOM",
        &som,
        t_som,
    ));
    c.rows.push(readaptation_claim(&ng_s, &som_s));
    let col = runs.trials("fig8-collective")?;
    let ind = runs.trials("fig8-independent")?;
    c.rows.push(independent_claim(&col, &ind));
    c.rows.push(units_claim(&runs.by_units("fig9-units")?));
    c.rows.push(equivalence_claim(&ng, &som, (t_ng, t_som)));
    Ok(c)
}

/// The error after one fine move at trial `t_pre` (just before the first event), with the
/// median and 90th percentile over the 500 trials up to it and the oracle's.
fn error_claim(
    runs: &Runs,
    name: &str,
    learner: &str,
    tr: &Trials,
    t_pre: usize,
) -> (String, String, String) {
    let q = tr
        .fine1_quantiles(t_pre, 500)
        .map(|(m, p)| {
            format!(
                " (median {m:.2}, 90% {p:.2} mm over trials {}-{t_pre})",
                t_pre.saturating_sub(499)
            )
        })
        .unwrap_or_default();
    (
        format!("{learner}, error after 1 fine move at trial {t_pre} (before the elongation)"),
        "1.3 mm".into(),
        format!(
            "{}{}; oracle {}",
            fmt(tr.average_at(1, t_pre), "mm"),
            q,
            fmt(runs.oracle(name).and_then(|o| o.average_at(1, t_pre)), "mm")
        ),
    )
}

/// Learning steps to re-adapt after the first event of each learner's run (the robust
/// recovery of `summary.json`, fine move 1).
fn readaptation_claim(ng_s: &RunSummary, som_s: &RunSummary) -> (String, String, String) {
    let rec = |s: &RunSummary| {
        s.events
            .first()
            .map(|e| {
                e.recovery_steps
                    .map(|r| format!("{r} learning steps"))
                    .unwrap_or_else(|| "not within the run".into())
            })
            .unwrap_or_else(|| "no event".into())
    };
    (
        "Re-adaptation after +100 mm (fine move 1 back within 10%)".into(),
        "about 300 trials".into(),
        format!("neural gas {}, SOM {}", rec(ng_s), rec(som_s)),
    )
}

/// Fig. 8: trials failed or beyond R = 5 mm in the last window, independent against collective.
fn independent_claim(col: &Trials, ind: &Trials) -> (String, String, String) {
    let window = FIG8_WINDOW;
    let t_end = col.rows.len();
    let bad = |tr: &Trials| 1.0 - tr.p_within(t_end, window, 5.0);
    (
        format!(
            "Independent output learning: trials failed or beyond R = 5 mm at t = {t_end} (last {window} trials)"
        ),
        "about one in three".into(),
        format!(
            "independent {:.0}% (failed {:.0}%), collective {:.0}% (failed {:.0}%)",
            100.0 * bad(ind),
            100.0 * ind.failure_rate(t_end, window),
            100.0 * bad(col),
            100.0 * col.failure_rate(t_end, window)
        ),
    )
}

/// Fig. 9: the fine moves each N needs to reach 2 mm.
fn units_claim(by_n: &[(f64, RunSummary)]) -> (String, String, String) {
    let need = |s: &RunSummary, r: f64| {
        (0..s.final_error_mm.len()).find(|&k| {
            s.final_error_mm
                .get(&final_key(k))
                .copied()
                .flatten()
                .is_some_and(|v| v <= r)
        })
    };
    let fig9 = by_n
        .iter()
        .map(|(n, s)| {
            format!(
                "N={n}: {}",
                need(s, 2.0)
                    .map(|k| k.to_string())
                    .unwrap_or_else(|| ">9".into())
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    (
        "More units need fewer fine moves (fine moves to reach 2 mm)".into(),
        "fewer with more units".into(),
        fig9,
    )
}

/// The SOM's error after one fine move just before its elongation over the neural gas's.
fn equivalence_claim(
    ng: &Trials,
    som: &Trials,
    (t_ng, t_som): (usize, usize),
) -> (String, String, String) {
    let ratio = match (som.average_at(1, t_som), ng.average_at(1, t_ng)) {
        (Some(a), Some(b)) => format!("SOM / neural gas = {:.2}", a / b),
        _ => "n/a".into(),
    };
    (
        "SOM equivalent to the neural gas".into(),
        "equal (1.3 mm both)".into(),
        ratio,
    )
}

/// The figures of `report.md`: file base name and caption.
const CAPTIONS: [(&str, &str); 9] = [
    (
        "fig5-test-move",
        "Fig. 5: straight transversal test move; left the paper's detector (0.5-pixel plateaus), right the centroid detector (beyond the paper)",
    ),
    (
        "fig6-neural-gas",
        "Fig. 6: reference vectors of the neural gas on both camera planes",
    ),
    (
        "fig6-extended-som",
        "Fig. 6 for the extended SOM, with its lattice",
    ),
    (
        "fig7-neural-gas",
        "Fig. 7: neural gas error curves (dashed: oracle)",
    ),
    (
        "fig8-collective-learning",
        "Fig. 8: P_t(R) without and with collective output learning",
    ),
    (
        "fig9-units",
        "Fig. 9: final error against N; left the whole lambda schedules scaled with N, right only their initial values",
    ),
    (
        "fig10-extended-som",
        "Fig. 10: extended SOM error curves (dashed: oracle)",
    ),
    (
        "tight-cooperation",
        "Section V: tight cooperation against collective learning",
    ),
    (
        "fig7-centroid",
        "Beyond the paper: Fig. 7 with the centroid detector (dashed: oracle)",
    ),
];

/// Write `<out>/report.md`: the claims table and the figures with their captions.
pub fn write_report(out: &Path, c: &Claims) -> Result<(), ReportError> {
    let mut md = String::new();
    let _ = writeln!(md, "# Walter & Schulten (1993): paper against measured\n");
    let _ = writeln!(
        md,
        "Generated by `visuomotor figures --out {}`; the runs are in `runs/`.\n",
        out.display()
    );
    let _ = writeln!(md, "| claim | paper | measured |\n|---|---|---|");
    for (a, b, m) in &c.rows {
        let _ = writeln!(md, "| {a} | {b} | {m} |");
    }
    let _ = writeln!(md, "\n## Figures\n");
    for (f, cap) in CAPTIONS {
        // A figure whose runs were not made (an optional one) has no plot.
        if out.join(format!("{f}.png")).exists() {
            let _ = writeln!(md, "### {cap}\n\n![{cap}]({f}.png)\n");
        }
    }
    let path = out.join("report.md");
    crate::experiment::output::write_atomic(&path, md.as_bytes())
        .map_err(|source| ReportError::Write { path, source })
}
