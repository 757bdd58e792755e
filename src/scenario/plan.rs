//! The points of a sweep: their order (a stable 0-based index), their labels (sub-folder
//! names), the scenario of each, and the plan file `sweep-plan.json` that `visuomotor collect`
//! and the tasks of a Slurm array job read.
//!
//! Order: the swept keys in the order the file writes them (the one `key`, or the keys of
//! `[sweep.grid]`), the first one varying slowest, then the `seeds` fastest; each key's values
//! in the order written. Point `index` is the position in that order.
//!
//! Labels: `<key>=<value>` joined by `_`, then `seed=<seed>`. The one-key form names the key by
//! its last part (`units=50_seed=1`, as it always has); the grid names every key in full
//! (`learner.units=50_learner.lambda.initial=150.0_seed=1`), so that `eps.initial` and
//! `lambda.initial` stay apart. A value's label is its TOML text (a string without quotes, the
//! elements of an array joined by `+`) with any character other than letters, digits, `.`,
//! `+` and `-` replaced by `-`: no label holds a comma, a slash or a space. Two points with one
//! label are refused.

use super::error::{ScenarioError, ScenarioErrorKind};
use super::event::{WrittenEvents, timing_error};
use super::spec::Scenario;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The points of a sweep, as written to `OUT/sweep-plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPlan {
    /// The scenario's name.
    pub scenario: String,
    /// The swept keys (dotted, in full), in the order of the points' `values`.
    pub keys: Vec<String>,
    pub points: Vec<SweepPoint>,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Its position in the sweep's order (0-based): `--point K`, the Slurm array task id.
    pub index: usize,
    /// Its sub-folder of the output folder (empty for a scenario without a sweep).
    pub label: String,
    /// The value of each swept key (TOML text; a string without quotes), as in `sweep.csv`.
    pub values: Vec<String>,
    /// The seed of the point's run.
    pub seed: u64,
    /// Its fine moves (the `final_fine_mm` column of `sweep.csv` is the last one's error).
    pub fine_moves: usize,
}

/// Why a plan file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{path}: {source}")]
    Io {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a sweep plan: {source}")]
    Json {
        path: std::path::PathBuf,
        source: serde_json::Error,
    },
}

impl SweepPlan {
    /// Whether this is the plan of a sweep (not of a scenario without one: one point, "").
    pub fn is_sweep(&self) -> bool {
        !(self.points.len() == 1 && self.points[0].label.is_empty())
    }

    /// The plan's file in an output folder.
    pub fn path_in(out: &Path) -> std::path::PathBuf {
        out.join("sweep-plan.json")
    }

    /// Read `OUT/sweep-plan.json`.
    pub fn read(out: &Path) -> Result<SweepPlan, PlanError> {
        let path = Self::path_in(out);
        let text = std::fs::read_to_string(&path).map_err(|source| PlanError::Io {
            path: path.clone(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| PlanError::Json { path, source })
    }

    /// Write `OUT/sweep-plan.json` (atomically: a temporary file of this process, renamed, so
    /// that tasks starting at once do not write into one another's file; and durably: the
    /// temporary file synced before the rename, `OUT` synced after it, as
    /// `experiment::output::write_atomic` does, which this module cannot use).
    pub fn write(&self, out: &Path) -> Result<(), PlanError> {
        use std::io::Write;
        let path = Self::path_in(out);
        let io = |source| PlanError::Io {
            path: path.clone(),
            source,
        };
        std::fs::create_dir_all(out).map_err(io)?;
        let mut text = serde_json::to_string_pretty(self).expect("a plan is JSON");
        text.push('\n');
        let tmp = out.join(format!(".sweep-plan.json.{}.tmp", std::process::id()));
        let renamed = std::fs::File::create(&tmp)
            .and_then(|mut f| {
                f.write_all(text.as_bytes())?;
                f.sync_data()
            })
            .and_then(|()| std::fs::rename(&tmp, &path));
        if let Err(e) = renamed {
            let _ = std::fs::remove_file(&tmp);
            return Err(io(e));
        }
        std::fs::File::open(out)
            .and_then(|d| d.sync_all())
            .map_err(io)
    }
}

/// The text of a value in `sweep.csv` and the plan: TOML's, a string without its quotes.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The text of a value in a label (see the module's doc).
fn value_label(v: &toml::Value) -> String {
    let text = match v {
        toml::Value::Array(a) => a.iter().map(value_label).collect::<Vec<_>>().join("+"),
        other => value_text(other),
    };
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-') {
                c
            } else {
                '-'
            }
        })
        .collect()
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

/// Every combination of one value per axis, the first axis varying slowest.
fn product(axes: &[(String, Vec<toml::Value>)]) -> Vec<Vec<&toml::Value>> {
    let mut combos: Vec<Vec<&toml::Value>> = vec![Vec::new()];
    for (_, values) in axes {
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push(v);
                    c
                })
            })
            .collect();
    }
    combos
}

impl Scenario {
    /// The runs of this scenario: itself, or one per point of the sweep, each with a label
    /// (its sub-folder name), in the sweep's order.
    pub fn expand(&self, path: &Path) -> Result<Vec<(String, Scenario)>, ScenarioError> {
        let (plan, runs) = self.sweep_plan(path)?;
        Ok(plan.points.into_iter().map(|p| p.label).zip(runs).collect())
    }

    /// The plan of this scenario's sweep and the scenario of each point, in the sweep's order
    /// (for a scenario without a sweep, one point labelled ""). Every point is checked; an
    /// unknown swept key, or a value that makes an invalid scenario, is an error naming it.
    pub fn sweep_plan(&self, path: &Path) -> Result<(SweepPlan, Vec<Scenario>), ScenarioError> {
        let err = |kind| ScenarioError::nowhere(path, kind);
        let Some(sw) = self.sweep.as_ref().filter(|sw| !sw.is_empty()) else {
            let point = SweepPoint {
                index: 0,
                label: String::new(),
                values: Vec::new(),
                seed: self.seed,
                fine_moves: self.fine_moves,
            };
            let plan = SweepPlan {
                scenario: self.name.clone(),
                keys: Vec::new(),
                points: vec![point],
            };
            return Ok((plan, vec![self.clone()]));
        };
        let mut base = self.clone();
        base.sweep = None;
        let base_value = toml::Value::try_from(&base)
            .map_err(|e| err(ScenarioErrorKind::Expand(e.to_string())))?;
        let axes = sw.axes();
        let full_keys = sw.key.is_none();
        let seeds: Vec<Option<u64>> = if sw.seeds.is_empty() {
            vec![None]
        } else {
            sw.seeds.iter().copied().map(Some).collect()
        };
        let mut plan = SweepPlan {
            scenario: self.name.clone(),
            keys: axes.iter().map(|(k, _)| k.clone()).collect(),
            points: Vec::new(),
        };
        let mut runs = Vec::new();
        for combo in product(&axes) {
            for s in &seeds {
                let (point, run) =
                    sweep_point(&base_value, &axes, &combo, *s, full_keys).map_err(err)?;
                if let Some(other) = plan.points.iter().find(|p| p.label == point.label) {
                    return Err(err(ScenarioErrorKind::SweepLabel {
                        label: point.label,
                        first: other.index,
                        second: plan.points.len(),
                    }));
                }
                plan.points.push(SweepPoint {
                    index: plan.points.len(),
                    ..point
                });
                runs.push(run);
            }
        }
        Ok((plan, runs))
    }
}

/// One run of a sweep: the base tree with each axis' key at its value in `combo` and the
/// seed, checked, with its point (index 0: the caller numbers it).
fn sweep_point(
    base: &toml::Value,
    axes: &[(String, Vec<toml::Value>)],
    combo: &[&toml::Value],
    seed: Option<u64>,
    full_keys: bool,
) -> Result<(SweepPoint, Scenario), ScenarioErrorKind> {
    let mut tree = base.clone();
    let mut label = Vec::new();
    for ((key, _), v) in axes.iter().zip(combo) {
        set_dotted(&mut tree, key, (*v).clone()).map_err(|reason| {
            if full_keys {
                ScenarioErrorKind::SweepGridKey {
                    key: key.clone(),
                    reason,
                }
            } else {
                ScenarioErrorKind::SweepKey {
                    key: key.clone(),
                    reason,
                }
            }
        })?;
        let name = if full_keys {
            key.as_str()
        } else {
            key.rsplit('.').next().unwrap_or(key)
        };
        label.push(format!("{name}={}", value_label(v)));
    }
    if let Some(seed) = seed {
        tree.as_table_mut()
            .expect("table")
            .insert("seed".into(), toml::Value::Integer(seed as i64));
        label.push(format!("seed={seed}"));
    }
    let value = axes
        .iter()
        .zip(combo)
        .map(|((k, _), v)| {
            if full_keys {
                format!("{k} = {}", value_text(v))
            } else {
                value_text(v)
            }
        })
        .collect::<Vec<_>>()
        .join(", ");
    let wrap = |error| ScenarioErrorKind::SweepValue {
        value: value.clone(),
        error: Box::new(error),
    };
    let run: Scenario = tree.clone().try_into().map_err(|e: toml::de::Error| {
        // An event's refused timing (a sweep over `events`) is a value out of range, as it is
        // in the file.
        let timing = tree
            .try_into::<WrittenEvents>()
            .ok()
            .and_then(|w| timing_error(&w, e.message()));
        wrap(match timing {
            Some(err) => ScenarioErrorKind::Invalid(err),
            None => ScenarioErrorKind::Syntax(e.message().to_string()),
        })
    })?;
    run.validate()
        .map_err(|e| wrap(ScenarioErrorKind::Invalid(e)))?;
    let point = SweepPoint {
        index: 0,
        label: label.join("_"),
        values: combo.iter().map(|v| value_text(v)).collect(),
        seed: run.seed,
        fine_moves: run.fine_moves,
    };
    Ok((point, run))
}
