//! Timed events of a scenario: the paper's +100 mm elongation "after 3000 training steps"
//! (section IV-A-3), calibration drift of the cameras and encoders, sensor noise, reflexes and
//! dimming.
//!
//! Every event is timed on one of two clocks: trials (`at_trial`, `from_trial`, `to_trial`,
//! counted from 1; an event at trial k happens before trial k) or learning steps (`at_step`,
//! `from_step`, `to_step`: the number of learning steps completed before a trial, from 0; the
//! paper's clock, on which the learners' schedules run). Failed trials do not learn, so the two
//! drift apart whenever trials fail.

use crate::robot::Segment;
use crate::validate::{ConfigError, all_finite};
use serde::{Deserialize, Serialize};

/// Which clock an event is timed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Clock {
    /// Trials, counted from 1.
    Trial,
    /// Learning steps completed before the trial, counted from 0.
    Step,
}

/// Where a run is on both clocks, before a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Now {
    /// The trial about to run (1-based).
    pub trial: usize,
    /// Learning steps completed before it.
    pub step: usize,
}

/// When an event acts: from `from` (to `to`, inclusive, if given) on `clock`. A one-off event
/// (a segment change) has `to == Some(from)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct When {
    pub clock: Clock,
    pub from: usize,
    pub to: Option<usize>,
}

impl When {
    /// The value of this event's clock at `now`.
    pub fn value(&self, now: Now) -> usize {
        match self.clock {
            Clock::Trial => now.trial,
            Clock::Step => now.step,
        }
    }

    /// In force at `now` (a window: from `from` to `to` inclusive).
    pub fn active(&self, now: Now) -> bool {
        let v = self.value(now);
        v >= self.from && self.to.is_none_or(|to| v <= to)
    }

    /// The fraction of a ramp from `from` to `to` done at `now` (0 before, 1 from `to` on).
    pub fn ramp(&self, now: Now) -> f64 {
        let (v, from, to) = (self.value(now), self.from, self.to.unwrap_or(self.from));
        if v < from {
            0.0
        } else if v >= to || to == from {
            1.0
        } else {
            (v - from) as f64 / (to - from) as f64
        }
    }

    /// Reached at `now` (a one-off event fires the first time this is true).
    pub fn reached(&self, now: Now) -> bool {
        self.value(now) >= self.from
    }

    /// `trial 3001` or `step 3000`, for messages.
    pub fn describe(&self, at: usize) -> String {
        match self.clock {
            Clock::Trial => format!("trial {at}"),
            Clock::Step => format!("learning step {at}"),
        }
    }
}

/// A timed event (see the module docs for its two clocks). Exactly one clock per event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Event {
    /// Before trial `at_trial`, or after `at_step` learning steps, change a segment's length by
    /// `delta_mm`.
    Segment {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at_step: Option<usize>,
        segment: Segment,
        delta_mm: f64,
    },
    /// From trial `from_trial` to `to_trial` (or learning step `from_step` to `to_step`), move
    /// camera `camera` (0 or 1) linearly to a pose rotated by `rotation_deg` (axis-angle,
    /// degrees) and shifted by `translation_mm`, both in the camera's own frame (x right, y
    /// down, z forward), and scale its focal length by `focal_scale`; the drift stays after.
    CameraDrift {
        camera: usize,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_step: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_step: Option<usize>,
        #[serde(default)]
        rotation_deg: [f64; 3],
        #[serde(default)]
        translation_mm: [f64; 3],
        #[serde(default = "one")]
        focal_scale: f64,
    },
    /// From `from_trial` to `to_trial` (or `from_step` to `to_step`), the encoder of joint
    /// `joint` (1-3) drifts linearly to an offset of `offset_deg`: a command of q makes the arm
    /// go to q - offset.
    EncoderDrift {
        joint: usize,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_step: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_step: Option<usize>,
        offset_deg: f64,
    },
    /// From `from_trial` (to `to_trial`, if given, inclusive), or on the step clock, the sensor
    /// noise of both cameras has standard deviation `sigma` (grey levels).
    Noise {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_step: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_step: Option<usize>,
        sigma: f64,
    },
    /// A spurious reflex of brightness `intensity` (grey levels, up to 255) at pixel `pixel` of
    /// camera `camera`, from `from_trial` (to `to_trial`, if given), or on the step clock.
    Reflex {
        camera: usize,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_step: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_step: Option<usize>,
        pixel: [f64; 2],
        intensity: f64,
    },
    /// The lamp's brightness is multiplied by `factor` from `from_trial` (to `to_trial`), or on
    /// the step clock.
    Dimming {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from_step: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        to_step: Option<usize>,
        factor: f64,
    },
}

/// The four optional time keys of a ramp or window event.
type Keys = (Option<usize>, Option<usize>, Option<usize>, Option<usize>);

/// One clock's `(from, to)` out of the four keys: exactly one clock may be used.
fn one_clock(
    (from_trial, to_trial, from_step, to_step): Keys,
) -> Result<(Clock, Option<usize>, Option<usize>), ConfigError> {
    let trial = from_trial.is_some() || to_trial.is_some();
    let step = from_step.is_some() || to_step.is_some();
    match (trial, step) {
        (true, true) => Err(ConfigError::new(
            "from_step",
            "time an event on trials (from_trial, to_trial) or on learning steps (from_step, \
             to_step), not both",
        )),
        (false, true) => Ok((Clock::Step, from_step, to_step)),
        _ => Ok((Clock::Trial, from_trial, to_trial)),
    }
}

/// The keys' names on a clock.
fn names(clock: Clock) -> (&'static str, &'static str) {
    match clock {
        Clock::Trial => ("from_trial", "to_trial"),
        Clock::Step => ("from_step", "to_step"),
    }
}

/// A closed ramp `from..=to` (drift events): both ends needed, trials from 1.
fn ramp_when(keys: Keys) -> Result<When, ConfigError> {
    let (clock, from, to) = one_clock(keys)?;
    let (f, t) = names(clock);
    let first = usize::from(clock == Clock::Trial);
    match (from, to) {
        (Some(from), Some(to)) if from >= first && to >= from => Ok(When {
            clock,
            from,
            to: Some(to),
        }),
        (Some(from), Some(to)) => Err(ConfigError::new(
            t,
            format!("needs {first} <= {f} <= {t}, got {from}..{to}"),
        )),
        (None, _) => Err(ConfigError::new(
            f,
            format!("a drift needs `{f}` and `{t}`"),
        )),
        (_, None) => Err(ConfigError::new(
            t,
            format!("a drift needs `{f}` and `{t}`"),
        )),
    }
}

/// A window from `from` to an optional `to` (noise, reflexes, dimming).
fn window_when(keys: Keys) -> Result<When, ConfigError> {
    let (clock, from, to) = one_clock(keys)?;
    let (f, t) = names(clock);
    let first = usize::from(clock == Clock::Trial);
    let Some(from) = from else {
        return Err(ConfigError::new(f, format!("the event needs `{f}`")));
    };
    if from < first || to.is_some_and(|to| to < from) {
        return Err(ConfigError::new(t, format!("needs {first} <= {f} <= {t}")));
    }
    Ok(When { clock, from, to })
}

impl Event {
    /// When the event acts, on its clock. For an event that [`Event::validate`] refuses, the
    /// first error.
    pub fn when(&self) -> Result<When, ConfigError> {
        match self {
            Event::Segment {
                at_trial, at_step, ..
            } => match (at_trial, at_step) {
                (Some(_), Some(_)) => Err(ConfigError::new(
                    "at_step",
                    "give `at_trial` or `at_step`, not both",
                )),
                (None, None) => Err(ConfigError::new(
                    "at_trial",
                    "a segment event needs `at_trial` or `at_step`",
                )),
                (Some(t), None) if *t < 1 => {
                    Err(ConfigError::new("at_trial", "trials are counted from 1"))
                }
                (Some(t), None) => Ok(When {
                    clock: Clock::Trial,
                    from: *t,
                    to: Some(*t),
                }),
                (None, Some(s)) => Ok(When {
                    clock: Clock::Step,
                    from: *s,
                    to: Some(*s),
                }),
            },
            Event::CameraDrift {
                from_trial,
                to_trial,
                from_step,
                to_step,
                ..
            }
            | Event::EncoderDrift {
                from_trial,
                to_trial,
                from_step,
                to_step,
                ..
            } => ramp_when((*from_trial, *to_trial, *from_step, *to_step)),
            Event::Noise {
                from_trial,
                to_trial,
                from_step,
                to_step,
                ..
            }
            | Event::Reflex {
                from_trial,
                to_trial,
                from_step,
                to_step,
                ..
            }
            | Event::Dimming {
                from_trial,
                to_trial,
                from_step,
                to_step,
                ..
            } => window_when((*from_trial, *to_trial, *from_step, *to_step)),
        }
    }
}

fn one() -> f64 {
    1.0
}

/// `camera` must name one of the two cameras.
fn camera_index(camera: usize) -> Result<(), ConfigError> {
    if camera > 1 {
        return Err(ConfigError::new(
            "camera",
            format!("must be 0 or 1, got {camera}"),
        ));
    }
    Ok(())
}

/// `v` must be finite and inside the open or closed bounds the closure accepts.
fn bounded(key: &str, v: f64, ok: impl Fn(f64) -> bool, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && ok(v) {
        Ok(())
    } else {
        Err(ConfigError::new(key, format!("{what}, got {v}")))
    }
}

impl Event {
    /// Check the event's values; keys are relative to the event (`sigma`, `to_trial`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.when()?;
        match self {
            Event::Segment { delta_mm, .. } => bounded(
                "delta_mm",
                *delta_mm,
                |d| d.abs() <= 300.0,
                "must be finite and within +-300 mm",
            ),
            Event::CameraDrift {
                camera,
                rotation_deg,
                translation_mm,
                focal_scale,
                ..
            } => camera_drift(*camera, rotation_deg, translation_mm, *focal_scale),
            Event::EncoderDrift {
                joint, offset_deg, ..
            } => encoder_drift(*joint, *offset_deg),
            Event::Noise { sigma, .. } => bounded(
                "sigma",
                *sigma,
                |s| (0.0..=100.0).contains(&s),
                "must be in [0, 100] grey levels",
            ),
            Event::Reflex {
                camera,
                pixel,
                intensity,
                ..
            } => reflex(*camera, pixel, *intensity),
            Event::Dimming { factor, .. } => bounded(
                "factor",
                *factor,
                |f| (0.0..=1.0).contains(&f),
                "must be in [0, 1]",
            ),
        }
    }
}

fn camera_drift(
    camera: usize,
    rotation_deg: &[f64; 3],
    translation_mm: &[f64; 3],
    focal_scale: f64,
) -> Result<(), ConfigError> {
    camera_index(camera)?;
    let both = [rotation_deg.as_slice(), translation_mm.as_slice()].concat();
    all_finite("rotation_deg", &both)
        .map_err(|_| ConfigError::new("rotation_deg", "values must be finite"))?;
    bounded(
        "focal_scale",
        focal_scale,
        |f| f > 0.5 && f < 2.0,
        "must be in (0.5, 2)",
    )
}

fn encoder_drift(joint: usize, offset_deg: f64) -> Result<(), ConfigError> {
    if !(1..=3).contains(&joint) {
        return Err(ConfigError::new(
            "joint",
            format!("must be 1, 2 or 3, got {joint}"),
        ));
    }
    bounded(
        "offset_deg",
        offset_deg,
        |o| o.abs() <= 20.0,
        "must be finite and within +-20 deg",
    )
}

fn reflex(camera: usize, pixel: &[f64; 2], intensity: f64) -> Result<(), ConfigError> {
    camera_index(camera)?;
    all_finite("pixel", pixel).map_err(|_| ConfigError::new("pixel", "must be finite"))?;
    bounded(
        "intensity",
        intensity,
        |i| i > 0.0 && i <= 255.0,
        "must be in (0, 255]",
    )
}
