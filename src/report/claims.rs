//! The paper's claims against what the runs measured, and `report.md` with the table and the
//! figures: [`from_runs`] and [`from_seeds`] draw the figures ([`super::figures::FIGURES`]),
//! measure the claims and write `report.md`.

use super::figures::{FIG8_WINDOW, FIGURES};
use super::{ReportError, Runs, Trials};
use crate::experiment::RunSummary;
use std::fmt::Write as _;
use std::path::Path;

/// Draw every figure of [`FIGURES`], then the claims table, which is written to `report.md`
/// and returned.
pub fn from_runs(runs: &Runs) -> Result<Claims, ReportError> {
    for f in FIGURES {
        (f.draw)(runs)?;
    }
    let c = claims(runs)?;
    write_report(runs.out(), &c)?;
    Ok(c)
}

/// Draw every figure of [`FIGURES`] from the first seed's runs, then the claims over every
/// seed's runs ([`claims_over_seeds`]), written to the first seed's `report.md` (with the
/// per-seed values) and returned. With one seed, the same as [`from_runs`].
pub fn from_seeds(seeds: &[(String, Runs)]) -> Result<Claims, ReportError> {
    let Some((_, first)) = seeds.first() else {
        return Ok(Claims::default());
    };
    if seeds.len() == 1 {
        return from_runs(first);
    }
    for f in FIGURES {
        (f.draw)(first)?;
    }
    let c = claims_over_seeds(seeds)?;
    write_report(first.out(), &c)?;
    Ok(c)
}

/// Measured values next to the paper's claims.
#[derive(Debug, Clone, Default)]
pub struct Claims {
    /// Claim, the paper's value, the measured value(s): over one seed as measured, over
    /// several as the mean and 95% interval of each measure, then the first seed's details.
    pub rows: Vec<(String, String, String)>,
    /// The runs of the study the claims are measured over (`seed 1`, or `run 2` when the
    /// scenarios' seeds differ), the first one the figures are drawn from.
    pub seeds: Vec<String>,
    /// Every measure of every claim, per seed (in the order of `seeds`).
    pub per_seed: Vec<PerSeed>,
}

/// One measure of a claim on each seed.
#[derive(Debug, Clone, PartialEq)]
pub struct PerSeed {
    pub claim: String,
    pub measure: String,
    pub unit: String,
    /// One value per seed (`None`: not measured on that seed, e.g. no recovery in the run).
    pub values: Vec<Option<f64>>,
}

/// One number behind a claim, on one seed's runs.
#[derive(Debug, Clone, PartialEq)]
struct Measure {
    label: String,
    unit: String,
    value: Option<f64>,
}

fn measure(label: impl Into<String>, unit: &str, value: Option<f64>) -> Measure {
    Measure {
        label: label.into(),
        unit: unit.into(),
        value,
    }
}

/// A claim measured on one seed's runs: the table's text and the numbers behind it.
#[derive(Debug, Clone)]
struct Measured {
    claim: String,
    paper: String,
    text: String,
    measures: Vec<Measure>,
}

impl Measured {
    fn new((claim, paper, text): (String, String, String), measures: Vec<Measure>) -> Self {
        Measured {
            claim,
            paper,
            text,
            measures,
        }
    }
}

fn fmt(x: Option<f64>, unit: &str) -> String {
    x.map(|v| format!("{v:.2} {unit}"))
        .unwrap_or_else(|| "n/a".into())
}

/// The claims table from the runs' results (one seed).
pub fn claims(runs: &Runs) -> Result<Claims, ReportError> {
    let m = measured(runs)?;
    Ok(Claims {
        rows: m
            .iter()
            .map(|c| (c.claim.clone(), c.paper.clone(), c.text.clone()))
            .collect(),
        seeds: Vec::new(),
        per_seed: Vec::new(),
    })
}

/// The claims over several seeds, each seed's runs in its own folder (the first seed's are
/// the ones the figures are drawn from): every measure of a claim as its mean and two-sided
/// 95% Student-t interval over the seeds ([`crate::stats::mean_ci95`]), then the first seed's
/// details; and every measure per seed.
pub fn claims_over_seeds(seeds: &[(String, Runs)]) -> Result<Claims, ReportError> {
    let per: Vec<Vec<Measured>> = seeds
        .iter()
        .map(|(_, r)| measured(r))
        .collect::<Result<_, _>>()?;
    let Some(first) = per.first() else {
        return Ok(Claims::default());
    };
    let mut c = Claims {
        seeds: seeds.iter().map(|(s, _)| s.clone()).collect(),
        ..Default::default()
    };
    for (i, claim) in first.iter().enumerate() {
        let mut parts = Vec::new();
        for m in &claim.measures {
            // The same measure on every seed (by claim and label: a sweep may differ).
            let values: Vec<Option<f64>> = per
                .iter()
                .map(|p| {
                    p.get(i)
                        .and_then(|c| c.measures.iter().find(|x| x.label == m.label))
                        .and_then(|x| x.value)
                })
                .collect();
            parts.push(over_seeds(m, &values));
            c.per_seed.push(PerSeed {
                claim: claim.claim.clone(),
                measure: m.label.clone(),
                unit: m.unit.clone(),
                values,
            });
        }
        let text = if seeds.len() == 1 {
            claim.text.clone()
        } else {
            format!(
                "{} (mean [95% interval] over {} seeds); {}: {}",
                parts.join("; "),
                seeds.len(),
                seeds[0].0,
                claim.text
            )
        };
        c.rows
            .push((claim.claim.clone(), claim.paper.clone(), text));
    }
    Ok(c)
}

/// One measure over the seeds: `label mean [lo, hi] unit`, with how many seeds had it when not
/// all did.
fn over_seeds(m: &Measure, values: &[Option<f64>]) -> String {
    let have: Vec<f64> = values.iter().flatten().copied().collect();
    let n = values.len();
    let unit = if m.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", m.unit)
    };
    let body = match crate::stats::mean_ci95(&have) {
        None => "n/a".to_string(),
        Some((mean, None)) => format!("{mean:.2}{unit}"),
        Some((mean, Some((lo, hi)))) => format!("{mean:.2} [{lo:.2}, {hi:.2}]{unit}"),
    };
    let count = if have.len() < n {
        format!(" ({} of {n} seeds)", have.len())
    } else {
        String::new()
    };
    format!("{} {body}{count}", m.label)
}

/// Every claim measured on one seed's runs.
fn measured(runs: &Runs) -> Result<Vec<Measured>, ReportError> {
    let mut c: Vec<Measured> = Vec::new();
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
    for (name, learner, tr, t_pre) in [
        ("fig7-neural-gas", "Neural gas", &ng, t_ng),
        ("fig10-extended-som", "Extended SOM", &som, t_som),
    ] {
        let oracle = runs.oracle(name).and_then(|o| o.average_at(1, t_pre));
        c.push(Measured::new(
            error_claim(runs, name, learner, tr, t_pre),
            vec![
                measure("error", "mm", tr.average_at(1, t_pre)),
                measure("oracle", "mm", oracle),
            ],
        ));
    }
    for (learner, tr, t_pre) in [("Neural gas", &ng, t_ng), ("Extended SOM", &som, t_som)] {
        c.push(last_fine_claim(learner, tr, t_pre));
    }
    for (name, learner, s) in [
        ("fig7-neural-gas", "Neural gas", &ng_s),
        ("fig10-extended-som", "Extended SOM", &som_s),
    ] {
        if let Some(m) = held_out_claim(runs, name, learner, s)? {
            c.push(m);
        }
    }
    // Beyond the paper: the centroid detector (when its run is there).
    if runs.dir("fig7-centroid").is_dir() {
        let ct = runs.trials("fig7-centroid")?;
        let cs = runs.summary("fig7-centroid")?;
        c.push(centroid_claim(runs, &ct, pre(&cs, &ct)));
    }
    let rec = |s: &RunSummary| {
        s.events
            .first()
            .and_then(|e| e.recovery_steps)
            .map(|r| r as f64)
    };
    let rec_last = |s: &RunSummary| {
        s.events
            .first()
            .and_then(|e| e.recovery_steps_last)
            .map(|r| r as f64)
    };
    c.push(Measured::new(
        readaptation_claim(&ng_s, &som_s),
        vec![
            measure("neural gas", "learning steps", rec(&ng_s)),
            measure("SOM", "learning steps", rec(&som_s)),
            measure(
                "neural gas, last fine move",
                "learning steps",
                rec_last(&ng_s),
            ),
            measure("SOM, last fine move", "learning steps", rec_last(&som_s)),
        ],
    ));
    let col = runs.trials("fig8-collective")?;
    let ind = runs.trials("fig8-independent")?;
    let t_end = col.rows.len();
    let bad = |tr: &Trials| 100.0 * (1.0 - tr.p_within(t_end, FIG8_WINDOW, 5.0));
    c.push(Measured::new(
        independent_claim(&col, &ind),
        vec![
            measure("independent", "%", Some(bad(&ind))),
            measure("collective", "%", Some(bad(&col))),
        ],
    ));
    for (name, reading) in [
        ("fig9-units", "lambda, lambda' schedules x N/300"),
        (
            "fig9-units-initial",
            "initial lambda, lambda' x N/300, final 1",
        ),
    ] {
        if name != "fig9-units" && !runs.dir(name).is_dir() {
            continue;
        }
        let by_n = runs.by_units(name)?;
        let coarse = |s: &RunSummary| s.final_mm(0);
        c.push(Measured::new(
            units_claim(&by_n, reading),
            by_n.iter()
                .map(|(n, s)| {
                    measure(
                        format!("N={n}"),
                        "fine moves",
                        fine_moves_to(s, 2.0).map(|k| k as f64),
                    )
                })
                .chain(
                    by_n.iter()
                        .map(|(n, s)| measure(format!("coarse N={n}"), "mm", coarse(s))),
                )
                .collect(),
        ));
    }
    if runs.dir("tight-cooperation").is_dir() {
        c.push(tight_claim(&runs.trials("tight-cooperation")?, &col));
    }
    let ratio = match (som.average_at(1, t_som), ng.average_at(1, t_ng)) {
        (Some(a), Some(b)) => Some(a / b),
        _ => None,
    };
    c.push(Measured::new(
        equivalence_claim(&ng, &som, (t_ng, t_som)),
        vec![measure("SOM / neural gas", "", ratio)],
    ));
    Ok(c)
}

/// The held-out error (`eval.csv`) after one and after the last fine move at the last
/// evaluation before the run's first event (or the run's last evaluation); `None` for a run
/// without an evaluation.
fn held_out_claim(
    runs: &Runs,
    name: &str,
    learner: &str,
    s: &RunSummary,
) -> Result<Option<Measured>, ReportError> {
    let Some(ev) = runs.eval(name)? else {
        return Ok(None);
    };
    let before = s.events.first().map(|e| e.trial);
    let Some(row) = ev
        .rows
        .iter()
        .rev()
        .find(|r| before.is_none_or(|t| r.trial < t))
    else {
        return Ok(None);
    };
    let k = ev.fine_moves;
    let at = |n: usize| row.moves.get(n).copied();
    let fmt_move = |n: usize| {
        at(n)
            .map(|m| {
                format!(
                    "{} (median {}, 90% {}, {} failed)",
                    fmt(m.mean, "mm"),
                    fmt(m.median, "mm"),
                    fmt(m.p90, "mm"),
                    m.failed
                )
            })
            .unwrap_or_else(|| "n/a".into())
    };
    let when = if before.is_some() {
        "before the elongation"
    } else {
        "at the end"
    };
    Ok(Some(Measured::new(
        (
            format!(
                "{learner}, held-out error after 1 and {k} fine moves at step {} ({when})",
                row.step
            ),
            "not in the paper (training-time curves only)".into(),
            format!("1 fine: {}; {k} fine: {}", fmt_move(1), fmt_move(k)),
        ),
        vec![
            measure("1 fine", "mm", at(1).and_then(|m| m.mean)),
            measure(format!("{k} fine"), "mm", at(k).and_then(|m| m.mean)),
        ],
    )))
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
    let rec_last = |s: &RunSummary| {
        s.events
            .first()
            .map(|e| {
                e.recovery_steps_last
                    .map(|r| format!("{r}"))
                    .unwrap_or_else(|| "not within the run".into())
            })
            .unwrap_or_else(|| "no event".into())
    };
    (
        "Re-adaptation after +100 mm (fine move 1 back within 10%)".into(),
        "about 300 trials".into(),
        format!(
            "neural gas {}, SOM {} (last fine move: {}, {})",
            rec(ng_s),
            rec(som_s),
            rec_last(ng_s),
            rec_last(som_s)
        ),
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

/// Section V: tight cooperation against collective output learning (the Fig. 8 collective run,
/// same seed and settings otherwise): the mean fine-move-1 error over the last 500 trials and
/// the moving average at the end.
fn tight_claim(tight: &Trials, col: &Trials) -> Measured {
    let end = tight.rows.len().min(col.rows.len());
    let mean_last = |tr: &Trials| {
        let v: Vec<f64> = tr
            .window(end, 500)
            .filter(|r| r.ok())
            .filter_map(|r| r.fine.first().copied().flatten())
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let (mt, mc) = (mean_last(tight), mean_last(col));
    let (at, ac) = (tight.average_at(1, end), col.average_at(1, end));
    Measured::new(
        (
            format!(
                "Tight cooperation (section V) worse than collective: fine move 1, mean over trials {}-{end}",
                end.saturating_sub(499)
            ),
            "yes".into(),
            format!(
                "tight {} against collective {} (moving average at {end}: {} against {})",
                fmt(mt, "mm"),
                fmt(mc, "mm"),
                fmt(at, "mm"),
                fmt(ac, "mm")
            ),
        ),
        vec![
            measure("tight", "mm", mt),
            measure("collective", "mm", mc),
            measure("tight / collective", "", mt.zip(mc).map(|(t, c)| t / c)),
        ],
    )
}

/// The fine moves a run needs to reach `r` mm (its final moving averages), if any does.
fn fine_moves_to(s: &RunSummary, r: f64) -> Option<usize> {
    (0..s.final_error_mm.len()).find(|&k| s.final_mm(k).is_some_and(|v| v <= r))
}

/// The error after the last fine move at trial `t_pre` (just before the first event): the
/// lowest curve of Figs. 7 and 10, where the paper's 1.3 mm fits (issue 6's note).
fn last_fine_claim(learner: &str, tr: &Trials, t_pre: usize) -> Measured {
    let k = tr.fine_moves;
    let v = tr.average_at(k, t_pre);
    Measured::new(
        (
            format!(
                "{learner}, error after {k} fine moves at trial {t_pre} (before the elongation)"
            ),
            "1.3 mm (the lowest curves of Fig. 7)".into(),
            fmt(v, "mm"),
        ),
        vec![measure(format!("{k} fine"), "mm", v)],
    )
}

/// Beyond the paper: the Fig. 7 run with the centroid detector, after 1 and the last fine move
/// at trial `t_pre`, and its oracle's mean fine-move-1 error over trials 1 to `t_pre`.
fn centroid_claim(runs: &Runs, tr: &Trials, t_pre: usize) -> Measured {
    let k = tr.fine_moves;
    let (f1, fk) = (tr.average_at(1, t_pre), tr.average_at(k, t_pre));
    let oracle = runs.oracle("fig7-centroid").and_then(|o| {
        let v: Vec<f64> = o
            .rows
            .iter()
            .filter(|r| r.ok() && r.trial <= t_pre)
            .filter_map(|r| r.fine.first().copied().flatten())
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    });
    Measured::new(
        (
            format!(
                "Beyond the paper (section V): centroid detector, neural gas, error after 1 and {k} fine moves at trial {t_pre}; oracle's mean fine-move-1 error over trials 1-{t_pre}"
            ),
            "\"limited by the image processing resolution\"".into(),
            format!(
                "1 fine {}, {k} fine {}; oracle {}",
                fmt(f1, "mm"),
                fmt(fk, "mm"),
                fmt(oracle, "mm")
            ),
        ),
        vec![
            measure("1 fine", "mm", f1),
            measure(format!("{k} fine"), "mm", fk),
            measure("oracle", "mm", oracle),
        ],
    )
}

/// Fig. 9: the fine moves each N needs to reach 2 mm, under one reading of the scaling.
fn units_claim(by_n: &[(f64, RunSummary)], reading: &str) -> (String, String, String) {
    let need = fine_moves_to;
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
    let coarse = by_n
        .iter()
        .map(|(n, s)| format!("{n}: {}", fmt(s.final_mm(0), "mm")))
        .collect::<Vec<_>>()
        .join(", ");
    (
        format!("More units need fewer fine moves (fine moves to reach 2 mm; {reading})"),
        "fewer with more units".into(),
        format!("{fig9}; final coarse error {coarse}"),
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
    if c.seeds.len() > 1 {
        let seeds = &c.seeds;
        let _ = writeln!(
            md,
            "\nEach measured value is the mean and its two-sided 95% Student-t interval over \
             the {} seeds (docs/measurement.md), then the details of {}, whose runs the \
             figures show (in `runs/`; run k's in `seeds/<k>/runs/`, each figure scenario with \
             the k-th seed of its `[figures] seeds`).\n",
            c.seeds.len(),
            c.seeds[0]
        );
        let _ = writeln!(md, "## Per-seed values\n");
        let _ = writeln!(
            md,
            "| claim | measure | {} | mean [95% interval] |\n|---|---|{}---|",
            seeds.join(" | "),
            "---|".repeat(seeds.len())
        );
        for p in &c.per_seed {
            let vals: Vec<String> = p
                .values
                .iter()
                .map(|v| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "n/a".into()))
                .collect();
            let m = Measure {
                label: String::new(),
                unit: p.unit.clone(),
                value: None,
            };
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!(" ({})", p.unit)
            };
            let _ = writeln!(
                md,
                "| {} | {}{unit} | {} | {} |",
                p.claim,
                p.measure,
                vals.join(" | "),
                over_seeds(&m, &p.values).trim_start()
            );
        }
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
