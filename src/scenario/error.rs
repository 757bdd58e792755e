//! Why a scenario could not be read, and where in the file.

use crate::validate::ConfigError;
use std::path::PathBuf;

/// A scenario that could not be read: the file, the place in it (1-based line and column, when
/// known) and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {kind}", path.display(), location(*line, *column))]
pub struct ScenarioError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub kind: ScenarioErrorKind,
}

/// What is wrong with a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioErrorKind {
    /// The file cannot be read (the operating system's reason).
    #[error("cannot read the scenario: {0}")]
    Read(String),
    /// Not TOML, an unknown key, a value of the wrong type (the TOML reader's message).
    #[error("{0}")]
    Syntax(String),
    /// A value is out of range: the dotted key and the reason.
    #[error(transparent)]
    Invalid(#[from] ConfigError),
    /// The sweep's key does not name a scenario key.
    #[error("sweep.key `{key}`: {reason}")]
    SweepKey { key: String, reason: String },
    /// A key of `[sweep.grid]` does not name a scenario key.
    #[error("sweep.grid key `{key}`: {reason}")]
    SweepGridKey { key: String, reason: String },
    /// Two points of the sweep would share one label (one sub-folder).
    #[error("sweep points {first} and {second} would both be labelled `{label}`")]
    SweepLabel {
        label: String,
        first: usize,
        second: usize,
    },
    /// One value of the sweep makes an invalid scenario.
    #[error("sweep value {value}: {error}")]
    SweepValue {
        value: String,
        error: Box<ScenarioErrorKind>,
    },
    /// The scenario cannot be turned into TOML to expand the sweep.
    #[error("cannot expand the sweep: {0}")]
    Expand(String),
}

impl ScenarioError {
    /// An error that has no place in the file.
    pub fn nowhere(path: impl Into<PathBuf>, kind: ScenarioErrorKind) -> Self {
        ScenarioError {
            path: path.into(),
            line: None,
            column: None,
            kind,
        }
    }

    /// A value out of range in the scenario `text` read from `path`, placed at its key.
    pub fn at_key(path: impl Into<PathBuf>, text: &str, e: ConfigError) -> Self {
        let (line, column) = super::span::key_location(text, &e.key).unzip();
        ScenarioError {
            path: path.into(),
            line,
            column,
            kind: ScenarioErrorKind::Invalid(e),
        }
    }

    /// The rejected key, for a value out of range.
    pub fn key(&self) -> Option<&str> {
        match &self.kind {
            ScenarioErrorKind::Invalid(e) => Some(&e.key),
            _ => None,
        }
    }
}

fn location(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}
