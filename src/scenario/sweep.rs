//! Sweeps: several runs of one scenario with one key changed, or several seeds.

use super::error::{ScenarioError, ScenarioErrorKind};
use super::spec::Scenario;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A sweep: `key` (dotted path of a scenario key, e.g. `learner.units`) takes each of `values`,
/// and/or the run is repeated for each of `seeds`. Runs go in parallel into sub-folders.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Sweep {
    pub key: Option<String>,
    pub values: Vec<toml::Value>,
    pub seeds: Vec<u64>,
}

impl Sweep {
    /// Nothing to vary: an empty `[sweep]` table, which is a single run.
    pub fn is_empty(&self) -> bool {
        self.key.is_none() && self.values.is_empty() && self.seeds.is_empty()
    }

    /// A sweep needs `key` with `values`, or `seeds`, or both (or nothing at all: an empty
    /// `[sweep]` is a single run).
    pub fn validate(&self) -> Result<(), crate::validate::ConfigError> {
        use crate::validate::ConfigError;
        if self.is_empty() {
            return Ok(());
        }
        if self.key.is_some() == self.values.is_empty() {
            return Err(ConfigError::new(
                "values",
                "a sweep needs both `key` and a non-empty `values`",
            ));
        }
        if self.key.is_none() && self.seeds.is_empty() {
            return Err(ConfigError::new(
                "",
                "a sweep needs `key` and `values`, or `seeds`",
            ));
        }
        Ok(())
    }
}

fn value_label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Put `value` at the dotted `key` of a scenario tree; the key must exist already (every
/// default is filled in).
fn set_dotted(tree: &mut toml::Value, key: &str, value: toml::Value) -> Result<(), String> {
    let mut node = tree;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        let table = node
            .as_table_mut()
            .ok_or_else(|| format!("`{p}` is not inside a table"))?;
        if i + 1 == parts.len() {
            if !table.contains_key(*p) {
                return Err(format!(
                    "no key `{p}` here (known: {})",
                    table.keys().cloned().collect::<Vec<_>>().join(", ")
                ));
            }
            table.insert(p.to_string(), value);
            return Ok(());
        }
        node = table.get_mut(*p).ok_or_else(|| format!("no table `{p}`"))?;
    }
    Ok(())
}

impl Scenario {
    /// The runs of this scenario: itself, or one per sweep value and seed, each with a label
    /// (its sub-folder name).
    pub fn expand(&self, path: &Path) -> Result<Vec<(String, Scenario)>, ScenarioError> {
        let Some(sw) = self.sweep.as_ref().filter(|sw| !sw.is_empty()) else {
            return Ok(vec![(String::new(), self.clone())]);
        };
        let err = |kind| ScenarioError::nowhere(path, kind);
        let mut base = self.clone();
        base.sweep = None;
        let base_value = toml::Value::try_from(&base)
            .map_err(|e| err(ScenarioErrorKind::Expand(e.to_string())))?;
        let values: Vec<Option<&toml::Value>> = if sw.values.is_empty() {
            vec![None]
        } else {
            sw.values.iter().map(Some).collect()
        };
        let seeds: Vec<Option<u64>> = if sw.seeds.is_empty() {
            vec![None]
        } else {
            sw.seeds.iter().copied().map(Some).collect()
        };
        let mut runs = Vec::new();
        for v in &values {
            for s in &seeds {
                let run = sweep_point(&base_value, sw.key.as_deref(), *v, *s).map_err(err)?;
                runs.push(run);
            }
        }
        Ok(runs)
    }
}

/// One run of a sweep: the base tree with `key = v` and the seed, checked, with its label.
fn sweep_point(
    base: &toml::Value,
    key: Option<&str>,
    v: Option<&toml::Value>,
    seed: Option<u64>,
) -> Result<(String, Scenario), ScenarioErrorKind> {
    let mut tree = base.clone();
    let mut label = Vec::new();
    if let (Some(key), Some(v)) = (key, v) {
        set_dotted(&mut tree, key, v.clone()).map_err(|reason| ScenarioErrorKind::SweepKey {
            key: key.to_string(),
            reason,
        })?;
        label.push(format!(
            "{}={}",
            key.rsplit('.').next().unwrap_or(key),
            value_label(v)
        ));
    }
    if let Some(seed) = seed {
        tree.as_table_mut()
            .expect("table")
            .insert("seed".into(), toml::Value::Integer(seed as i64));
        label.push(format!("seed={seed}"));
    }
    let value = v.map(value_label).unwrap_or_default();
    let wrap = |error| ScenarioErrorKind::SweepValue {
        value: value.clone(),
        error: Box::new(error),
    };
    let run: Scenario = tree
        .try_into()
        .map_err(|e: toml::de::Error| wrap(ScenarioErrorKind::Syntax(e.message().to_string())))?;
    run.validate()
        .map_err(|e| wrap(ScenarioErrorKind::Invalid(e)))?;
    Ok((label.join("_"), run))
}
