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

#[cfg(test)]
mod tests {
    use super::super::{Scenario, ScenarioErrorKind};
    use std::path::Path;

    fn plan_of(text: &str) -> Result<super::super::SweepPlan, super::super::ScenarioError> {
        let p = Path::new("t.toml");
        Scenario::from_str_at(text, p)?
            .sweep_plan(p)
            .map(|(plan, _)| plan)
    }

    fn labels(text: &str) -> Vec<String> {
        plan_of(text)
            .unwrap()
            .points
            .into_iter()
            .map(|p| p.label)
            .collect()
    }

    #[test]
    fn the_grid_keeps_the_files_order_and_the_first_key_varies_slowest() {
        let text = "[sweep]\nseeds = [7]\n[sweep.grid]\n\"sampler.seed_offset\" = [1]\n";
        // (A key the scenario does not have is refused; see below.)
        assert!(plan_of(text).is_err());
        let text = "[sweep.grid]\n\"trials\" = [10, 20]\n\"fine_moves\" = [2, 1]\n";
        assert_eq!(
            labels(text),
            [
                "trials=10_fine_moves=2",
                "trials=10_fine_moves=1",
                "trials=20_fine_moves=2",
                "trials=20_fine_moves=1"
            ]
        );
        let swapped = "[sweep.grid]\n\"fine_moves\" = [2, 1]\n\"trials\" = [10, 20]\n";
        assert_eq!(labels(swapped)[1], "fine_moves=2_trials=20");
        let plan = plan_of(swapped).unwrap();
        assert_eq!(plan.keys, ["fine_moves", "trials"]);
        assert_eq!(plan.points[1].fine_moves, 2);
    }

    #[test]
    fn the_one_key_form_keeps_its_short_labels() {
        let text = "[sweep]\nkey = \"learner.units\"\nvalues = [20, 40]\nseeds = [1, 2]\n";
        assert_eq!(
            labels(text),
            [
                "units=20_seed=1",
                "units=20_seed=2",
                "units=40_seed=1",
                "units=40_seed=2"
            ]
        );
    }

    #[test]
    fn labels_hold_no_comma_slash_or_space_and_must_differ() {
        let text =
            "[sweep.grid]\n\"name\" = [\"a, b/c\", \"d e\"]\n\"cameras.noise.sigma\" = [0.5]\n";
        assert_eq!(
            labels(text),
            [
                "name=a--b-c_cameras.noise.sigma=0.5",
                "name=d-e_cameras.noise.sigma=0.5"
            ]
        );
        let plan = plan_of(text).unwrap();
        assert_eq!(plan.points[0].values, ["a, b/c", "0.5"]);
        let same = "[sweep.grid]\n\"name\" = [\"a b\", \"a/b\"]\n";
        let e = plan_of(same).unwrap_err();
        assert!(
            matches!(
                e.kind,
                ScenarioErrorKind::SweepLabel {
                    first: 0,
                    second: 1,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn bad_grids_are_refused_naming_the_key() {
        let e = plan_of("[sweep.grid]\n\"learner.unit\" = [1]\n").unwrap_err();
        assert!(
            e.to_string().contains("sweep.grid key `learner.unit`"),
            "{e}"
        );
        let e =
            plan_of("[sweep]\nkey = \"trials\"\nvalues = [1]\n[sweep.grid]\n\"trials\" = [2]\n")
                .unwrap_err();
        assert_eq!(e.key(), Some("sweep.grid"), "{e}");
        let e = plan_of("[sweep.grid]\n\"trials\" = []\n").unwrap_err();
        assert_eq!(e.key(), Some("sweep.grid.\"trials\""), "{e}");
        let e = plan_of("[sweep.grid]\n\"seed\" = [1, 2]\n").unwrap_err();
        assert!(e.to_string().contains("seeds = [...]"), "{e}");
        // A sweep over the events: each point's timing is checked, and a refused one names
        // its key as in a file.
        let events = "[sweep]\nkey = \"events\"\nvalues = [[], [{kind = \"noise\", \
                      from_step = 9, to_step = 3, sigma = 1.0}]]\n";
        let e = plan_of(events).unwrap_err();
        let ScenarioErrorKind::SweepValue { error, .. } = &e.kind else {
            panic!("{e}")
        };
        assert!(
            matches!(&**error, ScenarioErrorKind::Invalid(c) if c.key == "events[0].to_step"),
            "{e}"
        );
        assert!(
            e.to_string()
                .ends_with("events[0].to_step: needs 0 <= from_step <= to_step"),
            "{e}"
        );
        assert_eq!(
            labels(&events.replace("to_step = 3", "to_step = 30")).len(),
            2
        );
        let e = plan_of("[sweep.grid]\n\"learner.units\" = [20, 0]\n").unwrap_err();
        assert!(
            e.to_string().contains("sweep value learner.units = 0"),
            "{e}"
        );
    }
}
