//! The scenario's `[learner]` table: the learner's configuration, and what the trial loop does
//! with a command the safety checker refuses (a setting of the run, not of the learner, so it
//! is kept apart from [`LearnerConfig`] and out of `learner_state.json`).

use crate::learn::LearnerConfig;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// What a trial does when the safety checker refuses the coarse move or the first fine move
/// (outside the joint limits, or a path into a zone).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnRejected {
    /// The paper's behaviour: nothing moves, the trial fails (`status`
    /// `coarse_rejected_limits`, `fine1_rejected_table`, ...) and teaches nothing. What the
    /// figure scenarios say.
    Skip,
    /// Beyond the paper: the arm executes the nearest command the checker accepts (outside the
    /// limits: clamped into them; a path into a zone: stopped at the last safe point of the
    /// path), the trial goes on from there and learns from what was executed (`θ0_out` is the
    /// executed command, `v0` as seen, so eqs. (8)-(10) hold for it). `trials.csv` marks such
    /// trials in `executed` (`clamped`, `stopped_short`). The default (measured: see
    /// docs/scenarios.md): with a good start it changes little, with a bad one it keeps every
    /// trial teaching where `Skip` fails most of them for the whole run.
    #[default]
    NearestSafe,
}

impl OnRejected {
    /// The value as written in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            OnRejected::Skip => "skip",
            OnRejected::NearestSafe => "nearest_safe",
        }
    }
}

/// `[learner]`: `algorithm` and its parameters (see [`LearnerConfig`]), `on_rejected`, and
/// where the network starts (`from`, `restart_schedules`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LearnerSection {
    /// The learner's configuration (all keys but the three below).
    pub config: LearnerConfig,
    /// What a trial does with a refused command.
    pub on_rejected: OnRejected,
    /// Start from a saved network (`learner_state.json` of an earlier run) instead of random
    /// units: its algorithm and size must be the scenario's; the scenario's other learner
    /// parameters (schedules, widths) govern the training from there. A relative path is
    /// relative to the scenario file's folder (made absolute on reading).
    pub from: Option<std::path::PathBuf>,
    /// With `from`: start the schedules p(t) again at t = 0 instead of going on from the saved
    /// network's step count. Default false.
    pub restart_schedules: bool,
}

impl From<LearnerConfig> for LearnerSection {
    fn from(config: LearnerConfig) -> Self {
        LearnerSection {
            config,
            ..LearnerSection::default()
        }
    }
}

/// Written as one flat table: the configuration's keys, then `on_rejected`.
impl Serialize for LearnerSection {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Flat<'a> {
            #[serde(flatten)]
            config: &'a LearnerConfig,
            on_rejected: OnRejected,
            #[serde(skip_serializing_if = "Option::is_none")]
            from: &'a Option<std::path::PathBuf>,
            #[serde(skip_serializing_if = "std::ops::Not::not")]
            restart_schedules: bool,
        }
        Flat {
            config: &self.config,
            on_rejected: self.on_rejected,
            from: &self.from,
            restart_schedules: self.restart_schedules,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for LearnerSection {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(d)?;
        let on_rejected = match table.remove("on_rejected") {
            None => OnRejected::default(),
            Some(v) => v.try_into().map_err(|e: toml::de::Error| {
                D::Error::custom(format!("on_rejected: {}", e.message().trim()))
            })?,
        };
        let from = match table.remove("from") {
            None => None,
            Some(toml::Value::String(p)) => Some(std::path::PathBuf::from(p)),
            Some(v) => {
                return Err(D::Error::custom(format!(
                    "from: expected the path of a learner_state.json, got {v}"
                )));
            }
        };
        let restart_schedules = match table.remove("restart_schedules") {
            None => false,
            Some(toml::Value::Boolean(b)) => b,
            Some(v) => {
                return Err(D::Error::custom(format!(
                    "restart_schedules: expected true or false, got {v}"
                )));
            }
        };
        let config = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| D::Error::custom(e.message().trim()))?;
        Ok(LearnerSection {
            config,
            on_rejected,
            from,
            restart_schedules,
        })
    }
}
