//! Scenario files (TOML): which rig, which learner with which parameters (defaults = the paper),
//! how many trials, the seed, the cameras, the safety zones, and timed events (the paper's
//! +100 mm elongation at trial 3000, calibration drift, camera noise, reflexes, dimming).
//!
//! Every key is documented in `docs/scenarios.md`. Unknown keys and bad values are rejected
//! with the file, line and column.

use crate::camera::StereoConfig;
use crate::learn::LearnerConfig;
use crate::robot::{MotionLimits, Segment};
use crate::safety::{SafetyConfig, SamplerConfig};
use crate::sim::ServoConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which arm runs the experiment.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum RigKind {
    /// Exact forward kinematics, instantaneous moves.
    Kinematic,
    /// The rapier3d multibody with joint servos.
    #[default]
    Rapier,
    /// A real controller (or its emulator) over the wire protocol of `docs/protocol.md`.
    Hardware,
}

/// A scenario: one experiment, or a sweep of experiments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name of the scenario; results go to `out/<name>/` by default. Default: the file name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seed of every random draw (targets, camera noise, the learner's initial values).
    pub seed: u64,
    /// Number of trials (learning steps attempted).
    pub trials: usize,
    /// Fine moves per trial (at least 1: learning needs one; the paper's Fig. 7 shows 5).
    pub fine_moves: usize,
    /// Which arm.
    pub rig: RigKind,
    /// After the set-target move, move back to the rest pose before the coarse move (the
    /// paper's "the arm returns to its previous configuration or any other configuration").
    pub return_to_rest: bool,
    /// Also run the oracle baseline (true inverse kinematics, same cameras and fine moves) on the
    /// same targets.
    pub oracle: bool,
    /// Trials after which the learner's reference vectors are saved (Fig. 6), 1-based.
    pub snapshots: Vec<usize>,
    pub learner: LearnerConfig,
    pub cameras: StereoConfig,
    pub safety: SafetyConfig,
    pub sampler: SamplerConfig,
    pub servo: ServoConfig,
    pub motion: MotionLimits,
    /// The controller link, for `rig = "hardware"` (see `docs/protocol.md`).
    pub hardware: crate::hardware::HardwareConfig,
    /// Timed events.
    pub events: Vec<Event>,
    /// Several runs of this scenario with one parameter changed, or several seeds.
    pub sweep: Option<Sweep>,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "scenario".into(),
            description: String::new(),
            seed: 1,
            trials: 4000,
            fine_moves: 1,
            rig: RigKind::Rapier,
            return_to_rest: true,
            oracle: false,
            snapshots: Vec::new(),
            learner: LearnerConfig::default(),
            cameras: StereoConfig::default(),
            safety: SafetyConfig::default(),
            sampler: SamplerConfig::default(),
            servo: ServoConfig::default(),
            motion: MotionLimits::default(),
            hardware: crate::hardware::HardwareConfig::default(),
            events: Vec::new(),
            sweep: None,
        }
    }
}

/// A timed event. Trials are counted from 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Event {
    /// Before trial `at_trial`, change a segment's length by `delta_mm`.
    Segment {
        at_trial: usize,
        segment: Segment,
        delta_mm: f64,
    },
    /// From trial `from_trial` to `to_trial`, move camera `camera` (0 or 1) linearly to a pose
    /// rotated by `rotation_deg` (axis-angle, degrees) and shifted by `translation_mm`, both in
    /// the camera's own frame (x right, y down, z forward), and scale its focal length by
    /// `focal_scale`; the drift stays after `to_trial`.
    CameraDrift {
        camera: usize,
        from_trial: usize,
        to_trial: usize,
        #[serde(default)]
        rotation_deg: [f64; 3],
        #[serde(default)]
        translation_mm: [f64; 3],
        #[serde(default = "one")]
        focal_scale: f64,
    },
    /// From `from_trial` to `to_trial`, the encoder of joint `joint` (1-3) drifts linearly to an
    /// offset of `offset_deg`: a command of q makes the arm go to q - offset.
    EncoderDrift {
        joint: usize,
        from_trial: usize,
        to_trial: usize,
        offset_deg: f64,
    },
    /// From `from_trial` (to `to_trial`, if given, inclusive) the sensor noise of both cameras
    /// has standard deviation `sigma` (grey levels).
    Noise {
        from_trial: usize,
        #[serde(default)]
        to_trial: Option<usize>,
        sigma: f64,
    },
    /// A spurious reflex of brightness `intensity` (grey levels, up to 255) at pixel `pixel` of
    /// camera `camera`, from `from_trial` (to `to_trial`, if given).
    Reflex {
        camera: usize,
        from_trial: usize,
        #[serde(default)]
        to_trial: Option<usize>,
        pixel: [f64; 2],
        intensity: f64,
    },
    /// The lamp's brightness is multiplied by `factor` from `from_trial` (to `to_trial`).
    Dimming {
        from_trial: usize,
        #[serde(default)]
        to_trial: Option<usize>,
        factor: f64,
    },
}

fn one() -> f64 {
    1.0
}

/// A sweep: `key` (dotted path of a scenario key, e.g. `learner.units`) takes each of `values`,
/// and/or the run is repeated for each of `seeds`. Runs go in parallel into sub-folders.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Sweep {
    pub key: Option<String>,
    pub values: Vec<toml::Value>,
    pub seeds: Vec<u64>,
}

/// A scenario that could not be read, with where the problem is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), location(*line, *column))]
pub struct ScenarioError {
    pub path: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub message: String,
}

fn location(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

/// Line and column (1-based) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rfind('\n')
        .map_or(before.len(), |i| before.len() - i - 1)
        + 1;
    (line, col)
}

/// Where a dotted key (`learner.units`, `events[1].sigma`) is written in the file, if it can be
/// found: the line of `units =` inside the `[learner]` table; for a key inside an inline table
/// (`noise = { sigma = 1 }`), the line of its parent.
pub fn find_key(text: &str, dotted: &str) -> Option<(usize, usize)> {
    let mut key = dotted;
    loop {
        if let Some(found) = find_exact_key(text, key) {
            return Some(found);
        }
        key = &key[..key.rfind('.')?];
    }
}

fn find_exact_key(text: &str, dotted: &str) -> Option<(usize, usize)> {
    let parts: Vec<&str> = dotted.split('.').collect();
    let (table, leaf) = parts.split_at(parts.len().saturating_sub(1));
    let leaf = leaf.first()?;
    let leaf = leaf.split('[').next()?;
    let want_table: Vec<String> = table
        .iter()
        .map(|t| t.split('[').next().unwrap_or(t).to_string())
        .collect();
    let mut current: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            let name = line.trim_matches(|c| c == '[' || c == ']').trim();
            current = name.split('.').map(|s| s.trim().to_string()).collect();
            continue;
        }
        if let Some((k, _)) = line.split_once('=') {
            let k = k.trim();
            // Also `a.b = ` dotted keys inside the root table.
            let mut path = current.clone();
            let ks: Vec<&str> = k.split('.').map(str::trim).collect();
            path.extend(ks[..ks.len() - 1].iter().map(|s| s.to_string()));
            if ks[ks.len() - 1] == leaf && path == want_table {
                let col = raw.find(ks[ks.len() - 1]).unwrap_or(0) + 1;
                return Some((i + 1, col));
            }
        }
    }
    None
}

impl Scenario {
    /// Read, parse and validate a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            path: path.to_path_buf(),
            line: None,
            column: None,
            message: format!("cannot read the scenario: {e}"),
        })?;
        Self::from_str_at(&text, path)
    }

    /// Parse and validate scenario text; `path` names it in errors and gives the default name.
    pub fn from_str_at(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            let (line, column) = e.span().map(|sp| line_col(text, sp.start)).unzip();
            ScenarioError {
                path: path.to_path_buf(),
                line,
                column,
                message: e.message().trim().to_string(),
            }
        })?;
        let has_name = toml::from_str::<toml::Table>(text)
            .map(|t| t.contains_key("name"))
            .unwrap_or(false);
        if !has_name {
            s.name = path
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".into());
        }
        s.validate().map_err(|(key, message)| {
            let (line, column) = find_key(text, &key).unzip();
            ScenarioError {
                path: path.to_path_buf(),
                line,
                column,
                message: format!("{key}: {message}"),
            }
        })?;
        Ok(s)
    }

    /// Check every value; the error is (dotted key, problem).
    pub fn validate(&self) -> Result<(), (String, String)> {
        let e = |k: &str, m: String| Err((k.to_string(), m));
        if self.trials == 0 {
            return e("trials", "must be at least 1".into());
        }
        if self.fine_moves == 0 || self.fine_moves > 50 {
            return e(
                "fine_moves",
                format!(
                    "must be in 1..=50 (learning needs one fine move), got {}",
                    self.fine_moves
                ),
            );
        }
        if let Err(err) = self.learner.validate() {
            return match err {
                crate::learn::LearnError::InvalidConfig { field, reason } => {
                    e(&format!("learner.{field}"), reason)
                }
                other => e("learner", other.to_string()),
            };
        }
        self.cameras
            .validate()
            .map_err(|m| (format!("cameras.{}", first_word(&m)), m))?;
        self.safety.validate().map_err(|e| {
            let e = e.under("safety");
            (e.key, e.reason)
        })?;
        self.sampler.validate().map_err(|e| {
            let e = e.under("sampler");
            (e.key, e.reason)
        })?;
        self.servo
            .validate()
            .map_err(|m| (format!("servo.{}", first_word(&m)), m))?;
        for j in 0..3 {
            for (name, v) in [
                ("max_velocity", self.motion.max_velocity[j]),
                ("max_acceleration", self.motion.max_acceleration[j]),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return e(
                        &format!("motion.{name}"),
                        format!("must be positive and finite, got {v}"),
                    );
                }
            }
        }
        for (i, ev) in self.events.iter().enumerate() {
            let key = |k: &str| format!("events[{i}].{k}");
            let trial_ok = |t: usize| t >= 1;
            match ev {
                Event::Segment {
                    at_trial, delta_mm, ..
                } => {
                    if !trial_ok(*at_trial) {
                        return e(&key("at_trial"), "trials are counted from 1".into());
                    }
                    if !delta_mm.is_finite() || delta_mm.abs() > 300.0 {
                        return e(
                            &key("delta_mm"),
                            format!("must be finite and within +-300 mm, got {delta_mm}"),
                        );
                    }
                }
                Event::CameraDrift {
                    camera,
                    from_trial,
                    to_trial,
                    rotation_deg,
                    translation_mm,
                    focal_scale,
                } => {
                    if *camera > 1 {
                        return e(&key("camera"), format!("must be 0 or 1, got {camera}"));
                    }
                    if !trial_ok(*from_trial) || to_trial < from_trial {
                        return e(
                            &key("to_trial"),
                            format!(
                                "needs 1 <= from_trial <= to_trial, got {from_trial}..{to_trial}"
                            ),
                        );
                    }
                    if !rotation_deg
                        .iter()
                        .chain(translation_mm.iter())
                        .all(|v| v.is_finite())
                    {
                        return e(&key("rotation_deg"), "values must be finite".into());
                    }
                    if !(focal_scale.is_finite() && *focal_scale > 0.5 && *focal_scale < 2.0) {
                        return e(
                            &key("focal_scale"),
                            format!("must be in (0.5, 2), got {focal_scale}"),
                        );
                    }
                }
                Event::EncoderDrift {
                    joint,
                    from_trial,
                    to_trial,
                    offset_deg,
                } => {
                    if !(1..=3).contains(joint) {
                        return e(&key("joint"), format!("must be 1, 2 or 3, got {joint}"));
                    }
                    if !trial_ok(*from_trial) || to_trial < from_trial {
                        return e(
                            &key("to_trial"),
                            format!(
                                "needs 1 <= from_trial <= to_trial, got {from_trial}..{to_trial}"
                            ),
                        );
                    }
                    if !offset_deg.is_finite() || offset_deg.abs() > 20.0 {
                        return e(
                            &key("offset_deg"),
                            format!("must be finite and within +-20 deg, got {offset_deg}"),
                        );
                    }
                }
                Event::Noise {
                    from_trial,
                    to_trial,
                    sigma,
                } => {
                    if !trial_ok(*from_trial) || to_trial.is_some_and(|t| t < *from_trial) {
                        return e(&key("to_trial"), "needs 1 <= from_trial <= to_trial".into());
                    }
                    if !(sigma.is_finite() && *sigma >= 0.0 && *sigma <= 100.0) {
                        return e(
                            &key("sigma"),
                            format!("must be in [0, 100] grey levels, got {sigma}"),
                        );
                    }
                }
                Event::Reflex {
                    camera,
                    from_trial,
                    to_trial,
                    pixel,
                    intensity,
                } => {
                    if *camera > 1 {
                        return e(&key("camera"), format!("must be 0 or 1, got {camera}"));
                    }
                    if !trial_ok(*from_trial) || to_trial.is_some_and(|t| t < *from_trial) {
                        return e(&key("to_trial"), "needs 1 <= from_trial <= to_trial".into());
                    }
                    if !pixel.iter().all(|v| v.is_finite()) {
                        return e(&key("pixel"), "must be finite".into());
                    }
                    if !(intensity.is_finite() && *intensity > 0.0 && *intensity <= 255.0) {
                        return e(
                            &key("intensity"),
                            format!("must be in (0, 255], got {intensity}"),
                        );
                    }
                }
                Event::Dimming {
                    from_trial,
                    to_trial,
                    factor,
                } => {
                    if !trial_ok(*from_trial) || to_trial.is_some_and(|t| t < *from_trial) {
                        return e(&key("to_trial"), "needs 1 <= from_trial <= to_trial".into());
                    }
                    if !(factor.is_finite() && *factor >= 0.0 && *factor <= 1.0) {
                        return e(&key("factor"), format!("must be in [0, 1], got {factor}"));
                    }
                }
            }
        }
        if let Some(sw) = &self.sweep {
            if sw.key.is_some() == sw.values.is_empty() {
                return e(
                    "sweep.values",
                    "a sweep needs both `key` and a non-empty `values`".into(),
                );
            }
            if sw.key.is_none() && sw.seeds.is_empty() {
                return e(
                    "sweep",
                    "a sweep needs `key` and `values`, or `seeds`".into(),
                );
            }
        }
        Ok(())
    }

    /// The runs of this scenario: itself, or one per sweep value and seed, each with a label
    /// (its sub-folder name).
    pub fn expand(&self, path: &Path) -> Result<Vec<(String, Scenario)>, ScenarioError> {
        let Some(sw) = &self.sweep else {
            return Ok(vec![(String::new(), self.clone())]);
        };
        let err = |message: String| ScenarioError {
            path: path.to_path_buf(),
            line: None,
            column: None,
            message,
        };
        let mut base = self.clone();
        base.sweep = None;
        let base_value = toml::Value::try_from(&base)
            .map_err(|e| err(format!("cannot expand the sweep: {e}")))?;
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
                let mut tree = base_value.clone();
                let mut label = Vec::new();
                if let (Some(key), Some(v)) = (&sw.key, v) {
                    set_dotted(&mut tree, key, (*v).clone())
                        .map_err(|m| err(format!("sweep.key `{key}`: {m}")))?;
                    label.push(format!(
                        "{}={}",
                        key.rsplit('.').next().unwrap_or(key),
                        value_label(v)
                    ));
                }
                if let Some(seed) = s {
                    tree.as_table_mut()
                        .expect("table")
                        .insert("seed".into(), toml::Value::Integer(*seed as i64));
                    label.push(format!("seed={seed}"));
                }
                let run: Scenario = tree.try_into().map_err(|e: toml::de::Error| {
                    err(format!(
                        "sweep value {}: {}",
                        v.map(value_label).unwrap_or_default(),
                        e.message()
                    ))
                })?;
                run.validate().map_err(|(k, m)| {
                    err(format!(
                        "sweep value {}: {k}: {m}",
                        v.map(value_label).unwrap_or_default()
                    ))
                })?;
                runs.push((label.join("_"), run));
            }
        }
        Ok(runs)
    }

    /// The scenario as it is run, with every default filled in, as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self)
            .unwrap_or_else(|e| format!("# could not serialise the scenario: {e}\n"))
    }
}

fn value_label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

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

fn first_word(m: &str) -> String {
    // Config validators start their messages with the key they reject ("focal_px must be ...",
    // "cameras[1].focal_px must be ..."); keep that key.
    let w = m.split_whitespace().next().unwrap_or("");
    let w = w.trim_end_matches(':');
    w.split_once('.')
        .map(|(_, rest)| rest.to_string())
        .filter(|_| {
            w.starts_with("cameras")
                || w.starts_with("servo")
                || w.starts_with("safety")
                || w.starts_with("sampler")
        })
        .unwrap_or_else(|| w.to_string())
}
