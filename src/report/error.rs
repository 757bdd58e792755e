//! What can go wrong while reading results files and drawing the plots.

use std::path::PathBuf;

/// An error of `report`: a results file that cannot be read or parsed, or a plot that cannot
/// be drawn or written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or folder could not be read.
    #[error("reading {}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("writing {}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A results file of a schema version this build does not read.
    #[error("{}: schema_version {found}, this build reads versions {supported}", path.display())]
    Schema {
        path: PathBuf,
        found: String,
        supported: String,
    },
    /// The file's header has no `trial`, `status` or `coarse_mm` column.
    #[error("{}: not a trials.csv (header {header:?})", path.display())]
    NotTrials { path: PathBuf, header: Vec<String> },
    /// The file's header is not that of an `eval.csv`.
    #[error("{}: not an eval.csv (header {header:?})", path.display())]
    NotEval { path: PathBuf, header: Vec<String> },
    /// A row of `eval.csv` whose step or trial is missing or not a number.
    #[error("{}:{line}: bad step or trial number", path.display())]
    EvalRow { path: PathBuf, line: usize },
    /// A row of `trials.csv` whose trial number is missing or not a number.
    #[error("{}:{line}: bad trial number", path.display())]
    TrialNumber { path: PathBuf, line: usize },
    /// `summary.json` is not a run summary.
    #[error("parsing {}", path.display())]
    Summary {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    /// A coordinate of a network snapshot (`network/t<t>.csv`) is not a number.
    #[error("{}:{line}: bad coordinate", path.display())]
    Coordinate {
        path: PathBuf,
        line: usize,
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A row of a network snapshot without exactly four coordinates.
    #[error("{}: expected 4 coordinates per unit", path.display())]
    Coordinates { path: PathBuf },
    /// plotters could not draw or write a plot.
    #[error("plot {}: {reason}", path.display())]
    Plot { path: PathBuf, reason: String },
}
