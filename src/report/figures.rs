//! `visuomotor figures`: run the figure scenarios, plot the paper's figures and write the
//! paper-vs-measured report.

use super::plot::{self, Plot, Series, Style, palette};
use super::{Trials, error_curves, network_plot, p_curves, read_edges, read_network};
use crate::experiment::{self, RunControl, RunSummary};
use crate::scenario::{RigKind, Scenario};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Options of the figures command.
#[derive(Debug, Clone)]
pub struct FigureOptions {
    /// Output folder: plots, `report.md`, and the runs under `runs/`.
    pub out: PathBuf,
    /// Folder with the figure scenarios.
    pub scenarios: PathBuf,
    /// Run every scenario on this rig instead of the one it names.
    pub rig: Option<RigKind>,
    /// Override the number of trials (for a quick look; the claims need 4000).
    pub trials: Option<usize>,
    /// Reuse runs already in `out/runs/` instead of running them again.
    pub reuse: bool,
}

/// The figure scenarios, by file stem.
pub const FIGURE_SCENARIOS: [&str; 6] = [
    "fig7-neural-gas",
    "fig10-extended-som",
    "fig8-collective",
    "fig8-independent",
    "fig9-units",
    "tight-cooperation",
];

/// Measured values next to the paper's claims.
#[derive(Debug, Clone, Default)]
pub struct Claims {
    pub rows: Vec<(String, String, String)>,
}

fn fmt(x: Option<f64>, unit: &str) -> String {
    x.map(|v| format!("{v:.2} {unit}"))
        .unwrap_or_else(|| "n/a".into())
}

/// Run one figure scenario (with its oracle, if it asks for one) into `dir`.
fn run_one(path: &Path, dir: &Path, opts: &FigureOptions, stop: &AtomicBool) -> Result<()> {
    let mut scn = Scenario::load(path)?;
    if let Some(r) = opts.rig {
        scn.rig = r;
    }
    if let Some(t) = opts.trials {
        scn.trials = t;
    }
    if opts.reuse && dir.join("done").exists() {
        return Ok(());
    }
    let runs = scn.expand(path)?;
    let single = runs.len() == 1;
    use rayon::prelude::*;
    let outcomes = runs
        .par_iter()
        .map(|(label, run)| -> Result<experiment::RunOutcome> {
            let d = if single {
                dir.to_path_buf()
            } else {
                dir.join(label)
            };
            let control = RunControl::new(stop);
            let (s, o) = experiment::run_with_oracle(run, &d, control, Vec::new())
                .with_context(|| format!("{} {label}", scn.name))?;
            Ok((label.clone(), s, o))
        })
        .collect::<Result<Vec<_>>>()?;
    if !single {
        let table = experiment::results_table(&outcomes, scn.fine_moves);
        experiment::output::write_atomic(&dir.join("sweep.csv"), table.as_bytes())?;
    }
    // Marks a finished scenario for `--reuse`.
    std::fs::write(dir.join("done"), "")?;
    Ok(())
}

/// Read a run's `summary.json`.
pub fn read_summary(dir: &Path) -> Result<RunSummary> {
    let p = dir.join("summary.json");
    let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))
}

/// Run everything and write the plots and `report.md`. Returns the claims table.
pub fn figures(
    opts: &FigureOptions,
    stop: &AtomicBool,
    log: &mut dyn FnMut(&str),
) -> Result<Claims> {
    let runs = opts.out.join("runs");
    std::fs::create_dir_all(&runs)?;
    log("fig. 5: straight test move");
    super::testmove::figure5(&opts.out.join("fig5-test-move"))?;
    for name in FIGURE_SCENARIOS {
        log(&format!("running {name}"));
        run_one(
            &opts.scenarios.join(format!("{name}.toml")),
            &runs.join(name),
            opts,
            stop,
        )?;
    }
    let events = |dir: &Path| -> Vec<usize> {
        read_summary(dir)
            .map(|s| s.events.iter().map(|e| e.trial).collect())
            .unwrap_or_default()
    };
    let oracle = |dir: &Path| Trials::read(&dir.join("oracle/trials.csv")).ok();

    // Figs. 7 and 10.
    let ng_dir = runs.join("fig7-neural-gas");
    let som_dir = runs.join("fig10-extended-som");
    let ng = Trials::read(&ng_dir.join("trials.csv"))?;
    let som = Trials::read(&som_dir.join("trials.csv"))?;
    plot::save(
        &error_curves(
            "Fig. 7: neural gas, N = 300",
            &ng,
            oracle(&ng_dir).as_ref(),
            &events(&ng_dir),
        ),
        &opts.out.join("fig7-neural-gas"),
    )?;
    plot::save(
        &error_curves(
            "Fig. 10: extended SOM 7x7x7",
            &som,
            oracle(&som_dir).as_ref(),
            &events(&som_dir),
        ),
        &opts.out.join("fig10-extended-som"),
    )?;

    // Fig. 6: the reference vectors on both camera planes.
    let size = (560.0, 480.0);
    for (dir, name, title) in [
        (&ng_dir, "fig6-neural-gas", "neural gas"),
        (&som_dir, "fig6-extended-som", "SOM"),
    ] {
        let edges = read_edges(&dir.join("network/edges.csv"));
        let mut plots = Vec::new();
        let mut snaps: Vec<PathBuf> = std::fs::read_dir(dir.join("network"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .map(|e| e.path())
                    .filter(|p| {
                        p.file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('t'))
                    })
                    .collect()
            })
            .unwrap_or_default();
        snaps.sort();
        for p in &snaps {
            let t: usize = p
                .file_stem()
                .and_then(|s| s.to_string_lossy()[1..].parse().ok())
                .unwrap_or(0);
            let w = read_network(p)?;
            for cam in 0..2 {
                plots.push(network_plot(
                    &format!("{title}, t = {t}, camera {}", cam + 1),
                    &w,
                    cam,
                    &edges,
                    size,
                ));
            }
        }
        if !plots.is_empty() {
            plot::save_grid(&plots, 2, (560, 500), &opts.out.join(name))?;
        }
    }

    // Fig. 8.
    let col_dir = runs.join("fig8-collective");
    let ind_dir = runs.join("fig8-independent");
    let col = Trials::read(&col_dir.join("trials.csv"))?;
    let ind = Trials::read(&ind_dir.join("trials.csv"))?;
    let last = col.rows.len().max(1);
    let ts: Vec<usize> = [500, 1000, 2000, 4000]
        .into_iter()
        .filter(|&t| t <= last)
        .collect();
    let window = 200;
    plot::save_grid(
        &[
            p_curves(
                "Fig. 8 (a): independent output learning (lambda' = 0)",
                &ind,
                &ts,
                window,
                20.0,
            ),
            p_curves(
                "Fig. 8 (b): collective output learning",
                &col,
                &ts,
                window,
                20.0,
            ),
        ],
        2,
        (700, 480),
        &opts.out.join("fig8-collective-learning"),
    )?;

    // Fig. 9: final error against N.
    let sweep_dir = runs.join("fig9-units");
    let mut by_n: Vec<(f64, RunSummary)> = Vec::new();
    for e in std::fs::read_dir(&sweep_dir)?.filter_map(|e| e.ok()) {
        if let Some(n) = e
            .file_name()
            .to_string_lossy()
            .strip_prefix("units=")
            .and_then(|v| v.parse::<f64>().ok())
        {
            by_n.push((n, read_summary(&e.path())?));
        }
    }
    by_n.sort_by(|a, b| a.0.total_cmp(&b.0));
    let kmax = by_n
        .first()
        .map(|(_, s)| s.final_error_mm.len())
        .unwrap_or(0);
    let mut series = Vec::new();
    for k in 0..kmax {
        let key = if k == 0 {
            "coarse".to_string()
        } else {
            format!("fine{k}")
        };
        series.push(Series {
            label: if k == 0 {
                "coarse".into()
            } else {
                format!("{k} fine")
            },
            points: by_n
                .iter()
                .filter_map(|(n, s)| {
                    s.final_error_mm
                        .get(&key)
                        .copied()
                        .flatten()
                        .map(|v| (*n, v))
                })
                .collect(),
            color: palette(k),
            style: Style::Line {
                width: if k == 1 { 3 } else { 1 },
            },
        });
    }
    plot::save(
        &Plot {
            title: "Fig. 9: final error after 4000 trials against N".into(),
            x_label: "N (units)".into(),
            y_label: "error (mm)".into(),
            log_y: true,
            series,
            ..Default::default()
        },
        &opts.out.join("fig9-units"),
    )?;

    // Beyond the paper: tight cooperation against collective learning.
    let tight_dir = runs.join("tight-cooperation");
    let tight = Trials::read(&tight_dir.join("trials.csv"))?;
    plot::save(
        &Plot {
            title:
                "Section V: tight cooperation (eqs. 20-21) against collective learning, 1 fine move"
                    .into(),
            x_label: "trial".into(),
            y_label: "moving average of the error (mm)".into(),
            log_y: true,
            series: vec![
                Series {
                    label: "collective: coarse".into(),
                    points: col.moving_average(0),
                    color: palette(0),
                    style: Style::Line { width: 1 },
                },
                Series {
                    label: "collective: 1 fine".into(),
                    points: col.moving_average(1),
                    color: palette(0),
                    style: Style::Line { width: 3 },
                },
                Series {
                    label: "tight cooperation: coarse".into(),
                    points: tight.moving_average(0),
                    color: palette(1),
                    style: Style::Line { width: 1 },
                },
                Series {
                    label: "tight cooperation: 1 fine".into(),
                    points: tight.moving_average(1),
                    color: palette(1),
                    style: Style::Line { width: 3 },
                },
            ],
            ..Default::default()
        },
        &opts.out.join("tight-cooperation"),
    )?;

    // The claims.
    let mut c = Claims::default();
    let ng_s = read_summary(&ng_dir)?;
    let som_s = read_summary(&som_dir)?;
    let t_pre = ng_s
        .events
        .first()
        .map(|e| e.trial - 1)
        .unwrap_or(ng.rows.len());
    let q = |tr: &Trials| {
        tr.fine1_quantiles(t_pre, 500)
            .map(|(m, p)| {
                format!(
                    " (median {m:.2}, 90% {p:.2} mm over trials {}-{t_pre})",
                    t_pre.saturating_sub(499)
                )
            })
            .unwrap_or_default()
    };
    c.rows.push((
        format!("Neural gas, error after 1 fine move at trial {t_pre}"),
        "1.3 mm".into(),
        format!(
            "{}{}; oracle {}",
            fmt(ng.average_at(1, t_pre), "mm"),
            q(&ng),
            fmt(oracle(&ng_dir).and_then(|o| o.average_at(1, t_pre)), "mm")
        ),
    ));
    c.rows.push((
        format!("Extended SOM, error after 1 fine move at trial {t_pre}"),
        "1.3 mm".into(),
        format!(
            "{}{}; oracle {}",
            fmt(som.average_at(1, t_pre), "mm"),
            q(&som),
            fmt(oracle(&som_dir).and_then(|o| o.average_at(1, t_pre)), "mm")
        ),
    ));
    let rec = |s: &RunSummary| {
        s.events
            .first()
            .map(|e| {
                e.recovery_trials
                    .map(|r| format!("{r} trials"))
                    .unwrap_or_else(|| "not within the run".into())
            })
            .unwrap_or_else(|| "no event".into())
    };
    c.rows.push((
        "Re-adaptation after +100 mm (fine move 1 back within 10%)".into(),
        "about 300 trials".into(),
        format!("neural gas {}, SOM {}", rec(&ng_s), rec(&som_s)),
    ));
    let t_end = col.rows.len();
    let bad = |tr: &Trials| 1.0 - tr.p_within(t_end, window, 5.0);
    c.rows.push((
        format!("Independent output learning: trials failed or beyond R = 5 mm at t = {t_end} (last {window} trials)"),
        "about one in three".into(),
        format!(
            "independent {:.0}% (failed {:.0}%), collective {:.0}% (failed {:.0}%)",
            100.0 * bad(&ind),
            100.0 * ind.failure_rate(t_end, window),
            100.0 * bad(&col),
            100.0 * col.failure_rate(t_end, window)
        ),
    ));
    let need = |s: &RunSummary, r: f64| {
        (0..s.final_error_mm.len()).find(|&k| {
            let key = if k == 0 {
                "coarse".to_string()
            } else {
                format!("fine{k}")
            };
            s.final_error_mm
                .get(&key)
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
    c.rows.push((
        "More units need fewer fine moves (fine moves to reach 2 mm)".into(),
        "fewer with more units".into(),
        fig9,
    ));
    let ratio = match (som.average_at(1, t_pre), ng.average_at(1, t_pre)) {
        (Some(a), Some(b)) => format!("SOM / neural gas = {:.2}", a / b),
        _ => "n/a".into(),
    };
    c.rows.push((
        "SOM equivalent to the neural gas".into(),
        "equal (1.3 mm both)".into(),
        ratio,
    ));

    let mut md = String::new();
    let _ = writeln!(md, "# Walter & Schulten (1993): paper against measured\n");
    let _ = writeln!(
        md,
        "Generated by `visuomotor figures --out {}`; the runs are in `runs/`.\n",
        opts.out.display()
    );
    let _ = writeln!(md, "| claim | paper | measured |\n|---|---|---|");
    for (a, b, m) in &c.rows {
        let _ = writeln!(md, "| {a} | {b} | {m} |");
    }
    let _ = writeln!(md, "\n## Figures\n");
    for (f, cap) in [
        (
            "fig5-test-move",
            "Fig. 5: straight transversal test move, image coordinates in 0.5-pixel plateaus",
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
        ("fig9-units", "Fig. 9: final error against N"),
        (
            "fig10-extended-som",
            "Fig. 10: extended SOM error curves (dashed: oracle)",
        ),
        (
            "tight-cooperation",
            "Section V: tight cooperation against collective learning",
        ),
    ] {
        let _ = writeln!(md, "### {cap}\n\n![{cap}]({f}.png)\n");
    }
    experiment::output::write_atomic(&opts.out.join("report.md"), md.as_bytes())?;
    Ok(c)
}
