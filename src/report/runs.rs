//! The folder of the figure runs (`<out>/runs/<scenario>/`), and what the figures read from it.

use super::{Eval, ReportError, Trials, read_summary};
use crate::experiment::RunSummary;
use std::path::{Path, PathBuf};

/// The figure scenarios, by file stem: each one's results are in `runs/<stem>/`.
pub const FIGURE_SCENARIOS: [&str; 8] = [
    "fig7-neural-gas",
    "fig10-extended-som",
    "fig8-collective",
    "fig8-independent",
    "fig9-units",
    "fig9-units-initial",
    "tight-cooperation",
    "fig7-centroid",
];

/// The output folder of the figures command: the plots and `report.md` go into `out`, the runs
/// are read from `out/runs/`.
#[derive(Debug, Clone)]
pub struct Runs {
    out: PathBuf,
    runs: PathBuf,
}

impl Runs {
    /// The runs under `out/runs/`.
    pub fn new(out: &Path) -> Runs {
        Runs {
            out: out.to_path_buf(),
            runs: out.join("runs"),
        }
    }

    /// The output folder.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// The output file `<out>/<name>` (a plot's base name, `report.md`).
    pub fn output(&self, name: &str) -> PathBuf {
        self.out.join(name)
    }

    /// The folder of the scenario `name`'s run (or sweep).
    pub fn dir(&self, name: &str) -> PathBuf {
        self.runs.join(name)
    }

    /// The run's `trials.csv`.
    pub fn trials(&self, name: &str) -> Result<Trials, ReportError> {
        Trials::read(&self.dir(name).join("trials.csv"))
    }

    /// The oracle's `trials.csv` beside the run, if there is one.
    pub fn oracle(&self, name: &str) -> Option<Trials> {
        Trials::read(&self.dir(name).join("oracle/trials.csv")).ok()
    }

    /// The run's held-out evaluation (`eval.csv`), `None` if the run had none; a file that is
    /// there but unreadable (an unknown schema version) is an error.
    pub fn eval(&self, name: &str) -> Result<Option<Eval>, ReportError> {
        let path = self.dir(name).join("eval.csv");
        if !path.exists() {
            return Ok(None);
        }
        Eval::read(&path).map(Some)
    }

    /// The run's `summary.json`.
    pub fn summary(&self, name: &str) -> Result<RunSummary, ReportError> {
        read_summary(&self.dir(name))
    }

    /// The trials of the run's events (none if its summary cannot be read).
    pub fn events(&self, name: &str) -> Vec<usize> {
        self.summary(name)
            .map(|s| s.events.iter().map(|e| e.trial).collect())
            .unwrap_or_default()
    }

    /// The summaries of the sweep `name` over the number of units (folders `units=<N>`),
    /// by ascending N.
    pub fn by_units(&self, name: &str) -> Result<Vec<(f64, RunSummary)>, ReportError> {
        let sweep_dir = self.dir(name);
        let entries = std::fs::read_dir(&sweep_dir).map_err(|source| ReportError::Read {
            path: sweep_dir.clone(),
            source,
        })?;
        let mut by_n: Vec<(f64, RunSummary)> = Vec::new();
        for e in entries.filter_map(|e| e.ok()) {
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
        Ok(by_n)
    }
}
