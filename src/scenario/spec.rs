//! The scenario itself: its keys and defaults (the paper's), reading it from a file, and the
//! check of every value.

use super::error::{ScenarioError, ScenarioErrorKind};
use super::evaluation::{Evaluation, Figures};
use super::event::{Event, WrittenEvents, timing_error};
use super::kind::RigKind;
use super::learner::LearnerSection;
use super::policy::PolicySection;
use super::span::line_col;
use super::sweep::Sweep;
use crate::camera::StereoConfig;
use crate::robot::MotionLimits;
use crate::safety::{SafetyConfig, SamplerConfig};
use crate::sim::ServoConfig;
use crate::validate::{ConfigError, positive};
use serde::{Deserialize, Serialize};
use std::path::Path;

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
    /// Trials after which the learner's reference vectors are saved (Fig. 6), 1-based; 0 saves
    /// the network as initialised, before the first trial.
    pub snapshots: Vec<usize>,
    /// Write the run's checkpoint (`checkpoint.json`, what `visuomotor run --resume` goes on
    /// from) after every this many trials; it is written also when the run is interrupted and
    /// when it ends. 0: only then. Default 100.
    pub checkpoint_every: usize,
    /// `[learner]`: the algorithm, its parameters, and what a trial does with a refused command.
    pub learner: LearnerSection,
    /// `[policy]`: a built-in policy that is not a learner (`kind = "broyden"`), run instead of
    /// `[learner]` (whose `on_rejected` still applies). Absent: the scenario runs its learner.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub policy: Option<PolicySection>,
    pub cameras: StereoConfig,
    pub safety: SafetyConfig,
    pub sampler: SamplerConfig,
    pub servo: ServoConfig,
    pub motion: MotionLimits,
    /// The controller link, for `rig = "hardware"` (see `docs/protocol.md`).
    pub hardware: crate::hardware::HardwareConfig,
    /// Timed events.
    pub events: Vec<Event>,
    /// Several runs of this scenario: one key over its values, or a grid of keys (their
    /// cartesian product), and/or several seeds (docs/scenarios.md, `[sweep]`).
    pub sweep: Option<Sweep>,
    /// `[evaluation]`: held-out measurement of the frozen network during the run (`eval.csv`).
    /// Absent: no evaluation (and no trace of one in the run's files).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluation: Option<Evaluation>,
    /// `[figures]`: the seeds `visuomotor figures` runs this scenario with (ignored by `run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub figures: Option<Figures>,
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
            checkpoint_every: 100,
            learner: LearnerSection::default(),
            policy: None,
            cameras: StereoConfig::default(),
            safety: SafetyConfig::default(),
            sampler: SamplerConfig::default(),
            servo: ServoConfig::default(),
            motion: MotionLimits::default(),
            hardware: crate::hardware::HardwareConfig::default(),
            events: Vec::new(),
            sweep: None,
            evaluation: None,
            figures: None,
        }
    }
}

impl Scenario {
    /// Read, parse and validate a scenario file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::nowhere(path, ScenarioErrorKind::Read(e.to_string())))?;
        Self::from_str_at(&text, path)
    }

    /// Parse and validate scenario text; `path` names it in errors and gives the default name.
    pub fn from_str_at(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            // An event's refused timing (its `try_from`) comes with the span of the event's
            // table and without our key: placed at its key, as every other refused value is.
            if let Some(err) = toml::from_str::<WrittenEvents>(text)
                .ok()
                .and_then(|w| timing_error(&w, e.message()))
            {
                return ScenarioError::at_key(path, text, err);
            }
            let (line, column) = e.span().map(|sp| line_col(text, sp.start)).unzip();
            ScenarioError {
                path: path.to_path_buf(),
                line,
                column,
                kind: ScenarioErrorKind::Syntax(e.message().trim().to_string()),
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
        // Whether this machine holds the run is the run's question (budget.rs), not the file's.
        s.validate()
            .map_err(|e| ScenarioError::at_key(path, text, e))?;
        // `[learner] from` is relative to the scenario's folder.
        if let Some(from) = &s.learner.from
            && from.is_relative()
        {
            let dir = path.parent().unwrap_or(Path::new(""));
            s.learner.from = Some(dir.join(from));
        }
        if s.sweep.as_ref().is_some_and(|sw| sw.is_empty()) {
            s.sweep = None;
        }
        if let Some(sw) = s.sweep.as_mut() {
            sw.grid.order_as_in(text);
        }
        Ok(s)
    }

    /// Check every value; the error names the dotted key (`learner.units`, `events[1].sigma`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_counts()?;
        self.validate_sections()?;
        for (i, ev) in self.events.iter().enumerate() {
            ev.validate()
                .map_err(|e| e.under(&format!("events[{i}]")))?;
        }
        if let Some(sw) = &self.sweep {
            sw.validate().map_err(|e| e.under("sweep"))?;
        }
        if let Some(ev) = &self.evaluation {
            ev.validate().map_err(|e| e.under("evaluation"))?;
            if self.rig == RigKind::Hardware {
                return Err(ConfigError::new(
                    "evaluation",
                    "is not possible on rig = \"hardware\": the evaluation runs on a rig of its \
                     own, so as not to change the training rig's state, and there is one arm",
                ));
            }
        }
        if let Some(f) = &self.figures {
            f.validate().map_err(|e| e.under("figures"))?;
        }
        Ok(())
    }

    /// The top-level counts: trials and fine moves.
    fn validate_counts(&self) -> Result<(), ConfigError> {
        if self.trials == 0 {
            return Err(ConfigError::new("trials", "must be at least 1"));
        }
        if self.fine_moves == 0 || self.fine_moves > 50 {
            return Err(ConfigError::new(
                "fine_moves",
                format!(
                    "must be in 1..=50 (learning needs one fine move), got {}",
                    self.fine_moves
                ),
            ));
        }
        Ok(())
    }

    /// The sections, each checked by its own type, its keys prefixed with the section's name.
    fn validate_sections(&self) -> Result<(), ConfigError> {
        self.learner.config.validate().map_err(|err| match err {
            crate::learn::LearnError::InvalidConfig { field, reason } => {
                ConfigError::new(field, reason).under("learner")
            }
            other => ConfigError::new("learner", other),
        })?;
        if let Some(p) = &self.policy {
            p.validate().map_err(|e| e.under("policy"))?;
            if !self.return_to_rest {
                return Err(ConfigError::new(
                    "return_to_rest",
                    format!(
                        "must be true with [policy] kind = \"{}\": the servo starts every trial \
                         at the rest pose and looks at the lamp there, so that no trial starts at \
                         its own target",
                        p.kind()
                    ),
                ));
            }
        }
        self.cameras.validate().map_err(|e| e.under("cameras"))?;
        self.safety.validate().map_err(|e| e.under("safety"))?;
        self.sampler.validate().map_err(|e| e.under("sampler"))?;
        self.servo.validate().map_err(|e| e.under("servo"))?;
        for j in 0..3 {
            positive("max_velocity", self.motion.max_velocity[j])
                .and(positive(
                    "max_acceleration",
                    self.motion.max_acceleration[j],
                ))
                .map_err(|e| e.under("motion"))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(text: &str) -> ScenarioError {
        Scenario::from_str_at(text, Path::new("t.toml")).unwrap_err()
    }

    #[test]
    fn an_error_in_the_second_event_is_reported_at_its_line() {
        let text = "trials = 10\n\n[[events]]\nkind = \"noise\"\nfrom_trial = 1\nsigma = 1.0\n\n\
                    [[events]]\nkind = \"noise\"\nfrom_trial = 5\nsigma = nan\n";
        let e = error_of(text);
        assert_eq!(e.key(), Some("events[1].sigma"));
        assert_eq!((e.line, e.column), (Some(11), Some(1)), "{e}");
        assert!(
            e.to_string()
                .starts_with("t.toml:11:1: events[1].sigma: must be in"),
            "{e}"
        );
        // The first event's line is not the second's.
        let first = error_of(&text.replacen("sigma = 1.0", "sigma = -1.0", 1));
        assert_eq!(
            (first.key(), first.line),
            (Some("events[0].sigma"), Some(6))
        );
    }

    #[test]
    fn a_refused_event_timing_is_reported_at_its_key() {
        // Read into a `When` by the TOML reader, which knows only the event's table: placed
        // at the key, as a value out of range is.
        let text = "trials = 10\n\n[[events]]\nkind = \"noise\"\nfrom_trial = 1\nsigma = 1.0\n\n\
                    [[events]]\nkind = \"dimming\"\nfrom_trial = 9\nto_trial = 3\nfactor = 0.5\n";
        let e = error_of(text);
        assert_eq!(e.key(), Some("events[1].to_trial"));
        assert_eq!(
            e.to_string(),
            "t.toml:11:1: events[1].to_trial: needs 1 <= from_trial <= to_trial"
        );
        // In an inline table: the key itself.
        let inline = "events = [\n  { kind = \"noise\", from_trial = 1, sigma = 1.0 },\n  \
                      { kind = \"segment\", at_trial = 3, at_step = 2, segment = \"tool\", \
                      delta_mm = 1.0 },\n]\n";
        let e = error_of(inline);
        assert_eq!(
            e.to_string(),
            "t.toml:3:37: events[1].at_step: give `at_trial` or `at_step`, not both"
        );
        // Another fault of the same event's table stays the reader's own message.
        let e = error_of(&text.replace("factor = 0.5", "factor = 0.5\nfactr = 1"));
        assert_eq!(e.key(), None);
        assert!(e.to_string().contains("unknown field `factr`"), "{e}");
        let e = error_of(&text.replace("factor = 0.5", "factor = \"x\""));
        assert!(e.to_string().contains("invalid type"), "{e}");
    }

    #[test]
    fn errors_name_the_key_of_each_section() {
        let cases = [
            ("trials = 0\n", "trials", Some(1)),
            (
                "[learner]\nalgorithm = \"neural_gas\"\nunits = 0\n",
                "learner.units",
                Some(3),
            ),
            (
                "[cameras]\nnoise = { sigma = -1.0 }\n",
                "cameras.noise.sigma",
                Some(2),
            ),
            (
                "[motion]\nmax_velocity = [1.0, 0.0, 1.0]\nmax_acceleration = [1.0, 1.0, 1.0]\n",
                "motion.max_velocity",
                Some(2),
            ),
            ("[sweep]\nkey = \"seed\"\n", "sweep.values", Some(1)),
        ];
        for (text, key, line) in cases {
            let e = error_of(text);
            assert_eq!(e.key(), Some(key), "{text}: {e}");
            assert_eq!(e.line, line, "{text}: {e}");
        }
    }
}
