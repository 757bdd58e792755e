//! `visuomotor.Scenario`: a scenario file read and checked by the library (the CLI's
//! validation and messages), its defaults filled in with `resolved()`.

use crate::errors::{bad_argument, scenario_error};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use visuomotor::scenario::{ResolvedScenario, RigKind, Scenario};

/// A scenario (TOML), checked as `visuomotor check` checks it.
#[pyclass(name = "Scenario", module = "visuomotor", frozen)]
#[derive(Clone)]
pub struct PyScenario {
    pub inner: Scenario,
    /// Where it was read from (for messages; `<string>` for text).
    pub path: PathBuf,
}

impl PyScenario {
    /// The scenario as it runs (every default filled in).
    pub fn resolve(&self) -> ResolvedScenario {
        self.inner.resolve()
    }
}

/// A scenario given as a `Scenario` or as the path of a file.
pub fn scenario_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<PyScenario> {
    if let Ok(s) = obj.cast::<PyScenario>() {
        return Ok(s.get().clone());
    }
    let path: PathBuf = obj
        .extract()
        .map_err(|_| bad_argument("scenario", "expected a visuomotor.Scenario or a path"))?;
    load(py, &path)
}

fn load(py: Python<'_>, path: &Path) -> PyResult<PyScenario> {
    let inner = Scenario::load(path).map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario {
        inner,
        path: path.to_path_buf(),
    })
}

#[pymethods]
impl PyScenario {
    /// Read and check a scenario file; raises ScenarioError (with .path, .line, .column, .key).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        load(py, &path)
    }

    /// Parse and check scenario text; `path` names it in messages (and gives the default
    /// name). Raises ScenarioError.
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_toml(py: Python<'_>, text: &str, path: Option<PathBuf>) -> PyResult<Self> {
        let path = path.unwrap_or_else(|| PathBuf::from("<string>"));
        let inner = Scenario::from_str_at(text, &path).map_err(|e| scenario_error(py, &e))?;
        Ok(PyScenario { inner, path })
    }

    /// The scenario with every default filled in (the derived ones too), as `visuomotor
    /// check` prints it and a run writes it to `scenario.toml`.
    fn resolved(&self) -> Self {
        PyScenario {
            inner: self.resolve().scenario().clone(),
            path: self.path.clone(),
        }
    }

    /// The scenario as TOML with every default filled in (`scenario.toml` of a run).
    fn to_toml(&self) -> String {
        self.resolve().to_toml()
    }

    /// A copy with the seed, the trial count or the rig ("kinematic", "rapier", "hardware")
    /// changed, as `visuomotor run --seed/--trials` change them.
    #[pyo3(signature = (*, seed = None, trials = None, rig = None))]
    fn replace(
        &self,
        seed: Option<u64>,
        trials: Option<usize>,
        rig: Option<&str>,
    ) -> PyResult<Self> {
        let mut s = self.clone();
        if let Some(seed) = seed {
            s.inner.seed = seed;
        }
        if let Some(t) = trials {
            if t == 0 {
                return Err(bad_argument("trials", "must be at least 1"));
            }
            s.inner.trials = t;
        }
        if let Some(r) = rig {
            s.inner.rig = match r {
                "kinematic" => RigKind::Kinematic,
                "rapier" => RigKind::Rapier,
                "hardware" => RigKind::Hardware,
                other => {
                    return Err(bad_argument(
                        "rig",
                        format!("`{other}`: expected \"kinematic\", \"rapier\" or \"hardware\""),
                    ));
                }
            };
        }
        Ok(s)
    }

    /// The scenario's name (the default results folder is out/<name>).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The seed of its random streams.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The number of trials.
    #[getter]
    fn trials(&self) -> usize {
        self.inner.trials
    }

    /// Fine moves per trial.
    #[getter]
    fn fine_moves(&self) -> usize {
        self.inner.fine_moves
    }

    /// "kinematic", "rapier" or "hardware".
    #[getter]
    fn rig(&self) -> &'static str {
        match self.inner.rig {
            RigKind::Kinematic => "kinematic",
            RigKind::Rapier => "rapier",
            RigKind::Hardware => "hardware",
        }
    }

    /// Where it was read from (`<string>` for text).
    #[getter]
    fn path(&self) -> String {
        self.path.display().to_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, rig={:?}, trials={}, seed={})",
            self.inner.name,
            self.rig(),
            self.inner.trials,
            self.inner.seed
        )
    }
}
