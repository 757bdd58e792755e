//! Sweeps: several runs of one scenario: one key over its values (`key`, `values`), or a grid
//! of several keys (`[sweep.grid]`, their cartesian product), each times the `seeds`. The
//! points, their order, labels and the plan file are in `plan.rs`.

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A sweep: `key` (dotted path of a scenario key, e.g. `learner.units`) takes each of `values`;
/// or every combination of the `grid`'s keys and values; and/or the run is repeated for each of
/// `seeds`. Runs go in parallel into sub-folders (see [`super::SweepPlan`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Sweep {
    pub key: Option<String>,
    pub values: Vec<toml::Value>,
    pub seeds: Vec<u64>,
    /// `[sweep.grid]`: dotted keys (quoted in TOML: `"learner.units" = [50, 100]`), each with
    /// its values, in the order the file writes them (see [`Grid`]).
    #[serde(skip_serializing_if = "Grid::is_empty")]
    pub grid: Grid,
}

/// The keys of a grid sweep and their values, in the order the scenario file writes them. (The
/// TOML reader gives a table's keys sorted; [`super::Scenario::from_str_at`] puts them back in
/// the file's order with [`Grid::order_as_in`]. A grid built in code keeps its own order.)
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Grid(pub Vec<(String, Vec<toml::Value>)>);

impl Grid {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Put the keys in the order in which `text` (the scenario file) writes them under
    /// `[sweep.grid]`.
    pub fn order_as_in(&mut self, text: &str) {
        use std::collections::BTreeMap;
        #[derive(Deserialize, Default)]
        #[serde(default)]
        struct File {
            sweep: Option<SweepKeys>,
        }
        #[derive(Deserialize, Default)]
        #[serde(default)]
        struct SweepKeys {
            grid: BTreeMap<toml::Spanned<String>, serde::de::IgnoredAny>,
        }
        let Ok(file) = toml::from_str::<File>(text) else {
            return;
        };
        let Some(sw) = file.sweep else { return };
        let at = |key: &str| {
            sw.grid
                .keys()
                .find(|k| k.get_ref() == key)
                .map_or(usize::MAX, |k| k.span().start)
        };
        self.0.sort_by_key(|(k, _)| at(k));
    }
}

impl Serialize for Grid {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for Grid {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Grid;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of dotted keys, each with an array of values")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Grid, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, Vec<toml::Value>>()? {
                    out.push((k, v));
                }
                Ok(Grid(out))
            }
        }
        d.deserialize_map(V)
    }
}

impl Sweep {
    /// Nothing to vary: an empty `[sweep]` table, which is a single run.
    pub fn is_empty(&self) -> bool {
        self.key.is_none()
            && self.values.is_empty()
            && self.seeds.is_empty()
            && self.grid.is_empty()
    }

    /// A sweep needs `key` with `values`, or a `grid`, or `seeds`, or a key or grid and seeds
    /// (or nothing at all: an empty `[sweep]` is a single run). `key` and `grid` exclude each
    /// other; every grid key has at least one value; the seed is swept with `seeds`.
    pub fn validate(&self) -> Result<(), crate::validate::ConfigError> {
        use crate::validate::ConfigError;
        if self.is_empty() {
            return Ok(());
        }
        if !self.grid.is_empty() {
            if self.key.is_some() || !self.values.is_empty() {
                return Err(ConfigError::new(
                    "grid",
                    "a sweep has either `key` and `values` or a `[sweep.grid]`, not both",
                ));
            }
            for (k, v) in &self.grid.0 {
                if v.is_empty() {
                    return Err(ConfigError::new(
                        format!("grid.\"{k}\""),
                        "needs at least one value",
                    ));
                }
                if k == "seed" {
                    return Err(ConfigError::new(
                        "grid.\"seed\"",
                        "the seed is swept with `seeds = [...]`",
                    ));
                }
            }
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
                "a sweep needs `key` and `values`, a `[sweep.grid]`, or `seeds`",
            ));
        }
        Ok(())
    }

    /// The swept keys (dotted) and, for each, its values: the grid's, or the one `key`'s.
    pub fn axes(&self) -> Vec<(String, Vec<toml::Value>)> {
        match &self.key {
            Some(k) if self.grid.is_empty() => vec![(k.clone(), self.values.clone())],
            _ => self.grid.0.clone(),
        }
    }
}
