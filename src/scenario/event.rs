//! Timed events of a scenario: the paper's +100 mm elongation "after 3000 training steps"
//! (section IV-A-3), calibration drift of the cameras and encoders, sensor noise, reflexes and
//! dimming.
//!
//! Every event is timed on one of two clocks: trials (`at_trial`, `from_trial`, `to_trial`,
//! counted from 1; an event at trial k happens before trial k) or learning steps (`at_step`,
//! `from_step`, `to_step`: the number of learning steps completed before a trial, from 0; the
//! paper's clock, on which the learners' schedules run). Failed trials do not learn, so the two
//! drift apart whenever trials fail.
//!
//! The time keys are read once, into a [`When`] per event (through the written form
//! `RawEvent`, by serde's `try_from`), and written back from it in the same keys: the run only
//! asks a `When` where it stands, it never checks the keys again.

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
/// (a segment change) has `to == Some(from)`; a drift has both ends. Made once, when the
/// scenario is read (or in code with [`When::at_trial`], [`When::trials`], ...), so that the
/// run asks it only where it stands.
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

impl When {
    /// A one-off event before trial `t` (`at_trial = t`).
    pub fn at_trial(t: usize) -> When {
        When {
            clock: Clock::Trial,
            from: t,
            to: Some(t),
        }
    }

    /// A one-off event after `s` learning steps (`at_step = s`).
    pub fn at_step(s: usize) -> When {
        When {
            clock: Clock::Step,
            from: s,
            to: Some(s),
        }
    }

    /// Trials `from` to `to`, inclusive (`from_trial`, `to_trial`): a drift's ramp, or a
    /// window that ends.
    pub fn trials(from: usize, to: usize) -> When {
        When {
            clock: Clock::Trial,
            from,
            to: Some(to),
        }
    }

    /// Learning steps `from` to `to`, inclusive (`from_step`, `to_step`).
    pub fn steps(from: usize, to: usize) -> When {
        When {
            clock: Clock::Step,
            from,
            to: Some(to),
        }
    }

    /// From trial `from` on, to the end of the run (`from_trial` alone: a window).
    pub fn from_trial(from: usize) -> When {
        When {
            clock: Clock::Trial,
            from,
            to: None,
        }
    }

    /// From learning step `from` on (`from_step` alone: a window).
    pub fn from_step(from: usize) -> When {
        When {
            clock: Clock::Step,
            from,
            to: None,
        }
    }

    /// Whether this timing fits an event of `shape`: the clock's first value (trial 1, step
    /// 0), `from <= to`, a ramp's end, a one-off's single time. The error names the key of the
    /// written form (`to_trial`, `at_step`), relative to the event.
    fn check(&self, shape: Shape) -> Result<(), ConfigError> {
        let first = usize::from(self.clock == Clock::Trial);
        let (f, t) = names(self.clock);
        match shape {
            Shape::Once => {
                let key = match self.clock {
                    Clock::Trial => "at_trial",
                    Clock::Step => "at_step",
                };
                if self.to != Some(self.from) {
                    Err(ConfigError::new(
                        key,
                        format!(
                            "a segment change happens once: its end must be its start {}, \
                             got {:?}",
                            self.from, self.to
                        ),
                    ))
                } else if self.from < first {
                    Err(ConfigError::new(key, "trials are counted from 1"))
                } else {
                    Ok(())
                }
            }
            Shape::Ramp => match self.to {
                None => Err(ConfigError::new(
                    t,
                    format!("a drift needs `{f}` and `{t}`"),
                )),
                Some(to) if self.from < first || to < self.from => Err(ConfigError::new(
                    t,
                    format!("needs {first} <= {f} <= {t}, got {}..{to}", self.from),
                )),
                Some(_) => Ok(()),
            },
            Shape::Window => {
                if self.from < first || self.to.is_some_and(|to| to < self.from) {
                    Err(ConfigError::new(t, format!("needs {first} <= {f} <= {t}")))
                } else {
                    Ok(())
                }
            }
        }
    }
}

/// What timing an event takes: a one-off (`at_trial`/`at_step`: a segment change), a closed
/// ramp (both ends: the drifts), or a window whose end may be open (noise, reflexes, dimming).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Once,
    Ramp,
    Window,
}

/// A timed event (see the module docs for its two clocks), its timing typed and checked.
///
/// Read and written in the form a scenario file writes it ([`RawEvent`]: `kind`, then
/// `at_trial`/`at_step` or `from_*`/`to_*` of one clock, then the event's values), so that
/// `scenario.toml`, `visuomotor check` and the scenario inside `checkpoint.json` are the text
/// they always were. Reading turns the time keys into a [`When`] once and refuses a timing that
/// does not fit the event, naming the key; [`Event::validate`] checks the same of an event
/// built in code.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawEvent", into = "RawEvent")]
pub enum Event {
    /// At `when` (a one-off: [`When::at_trial`], before that trial, or [`When::at_step`],
    /// after that many learning steps), change a segment's length by `delta_mm`.
    Segment {
        when: When,
        segment: Segment,
        delta_mm: f64,
    },
    /// Over `when` (a ramp: [`When::trials`] or [`When::steps`]), move camera `camera` (0 or 1)
    /// linearly to a pose rotated by `rotation_deg` (axis-angle, degrees) and shifted by
    /// `translation_mm`, both in the camera's own frame (x right, y down, z forward), and scale
    /// its focal length by `focal_scale`; the drift stays after. (Written: `rotation_deg` and
    /// `translation_mm` default to zeros, `focal_scale` to 1.)
    CameraDrift {
        camera: usize,
        when: When,
        rotation_deg: [f64; 3],
        translation_mm: [f64; 3],
        focal_scale: f64,
    },
    /// Over `when` (a ramp), the encoder of joint `joint` (1-3) drifts linearly to an offset of
    /// `offset_deg`: a command of q makes the arm go to q - offset.
    EncoderDrift {
        joint: usize,
        when: When,
        offset_deg: f64,
    },
    /// In the window `when` (its end included, or open: [`When::from_trial`]), the sensor noise
    /// of both cameras has standard deviation `sigma` (grey levels).
    Noise { when: When, sigma: f64 },
    /// In the window `when`, a spurious reflex of brightness `intensity` (grey levels, up to
    /// 255) at pixel `pixel` of camera `camera`.
    Reflex {
        camera: usize,
        when: When,
        pixel: [f64; 2],
        intensity: f64,
    },
    /// In the window `when`, the lamp's brightness is multiplied by `factor`.
    Dimming { when: When, factor: f64 },
}

/// An event as a scenario file writes it: the time keys of both clocks as given. Only the serde
/// form of [`Event`] (its `try_from` and `into`); the order of the fields is the order of the
/// keys in a written scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(super) enum RawEvent {
    Segment {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at_trial: Option<usize>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        at_step: Option<usize>,
        segment: Segment,
        delta_mm: f64,
    },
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

/// The four optional time keys of a ramp or window event, as written: `(from_trial, to_trial,
/// from_step, to_step)`.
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

/// The timing of a one-off event from its written keys, checked.
fn once_when(at_trial: Option<usize>, at_step: Option<usize>) -> Result<When, ConfigError> {
    let when = match (at_trial, at_step) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::new(
                "at_step",
                "give `at_trial` or `at_step`, not both",
            ));
        }
        (None, None) => {
            return Err(ConfigError::new(
                "at_trial",
                "a segment event needs `at_trial` or `at_step`",
            ));
        }
        (Some(t), None) => When::at_trial(t),
        (None, Some(s)) => When::at_step(s),
    };
    when.check(Shape::Once)?;
    Ok(when)
}

/// The timing of a ramp or window event from its four written keys, checked.
fn span_when(keys: Keys, shape: Shape) -> Result<When, ConfigError> {
    let (clock, from, to) = one_clock(keys)?;
    let (f, t) = names(clock);
    let Some(from) = from else {
        return Err(match shape {
            Shape::Ramp => ConfigError::new(f, format!("a drift needs `{f}` and `{t}`")),
            _ => ConfigError::new(f, format!("the event needs `{f}`")),
        });
    };
    let when = When { clock, from, to };
    when.check(shape)?;
    Ok(when)
}

/// The written keys of a ramp or window, on its clock only.
fn span_keys(when: When) -> Keys {
    match when.clock {
        Clock::Trial => (Some(when.from), when.to, None, None),
        Clock::Step => (None, None, Some(when.from), when.to),
    }
}

impl TryFrom<RawEvent> for Event {
    type Error = ConfigError;

    /// The event with its timing typed; the error names the key relative to the event
    /// (`to_trial`) and says why (see [`timing_error`] for how the scenario reader puts it
    /// back at `events[i].to_trial`).
    fn try_from(raw: RawEvent) -> Result<Event, ConfigError> {
        Ok(match raw {
            RawEvent::Segment {
                at_trial,
                at_step,
                segment,
                delta_mm,
            } => Event::Segment {
                when: once_when(at_trial, at_step)?,
                segment,
                delta_mm,
            },
            RawEvent::CameraDrift {
                camera,
                from_trial,
                to_trial,
                from_step,
                to_step,
                rotation_deg,
                translation_mm,
                focal_scale,
            } => Event::CameraDrift {
                camera,
                when: span_when((from_trial, to_trial, from_step, to_step), Shape::Ramp)?,
                rotation_deg,
                translation_mm,
                focal_scale,
            },
            RawEvent::EncoderDrift {
                joint,
                from_trial,
                to_trial,
                from_step,
                to_step,
                offset_deg,
            } => Event::EncoderDrift {
                joint,
                when: span_when((from_trial, to_trial, from_step, to_step), Shape::Ramp)?,
                offset_deg,
            },
            RawEvent::Noise {
                from_trial,
                to_trial,
                from_step,
                to_step,
                sigma,
            } => Event::Noise {
                when: span_when((from_trial, to_trial, from_step, to_step), Shape::Window)?,
                sigma,
            },
            RawEvent::Reflex {
                camera,
                from_trial,
                to_trial,
                from_step,
                to_step,
                pixel,
                intensity,
            } => Event::Reflex {
                camera,
                when: span_when((from_trial, to_trial, from_step, to_step), Shape::Window)?,
                pixel,
                intensity,
            },
            RawEvent::Dimming {
                from_trial,
                to_trial,
                from_step,
                to_step,
                factor,
            } => Event::Dimming {
                when: span_when((from_trial, to_trial, from_step, to_step), Shape::Window)?,
                factor,
            },
        })
    }
}

impl From<Event> for RawEvent {
    /// The written form: the keys of the event's clock only, a window's `to_*` only if it ends.
    fn from(ev: Event) -> RawEvent {
        match ev {
            Event::Segment {
                when,
                segment,
                delta_mm,
            } => {
                let (at_trial, at_step) = match when.clock {
                    Clock::Trial => (Some(when.from), None),
                    Clock::Step => (None, Some(when.from)),
                };
                RawEvent::Segment {
                    at_trial,
                    at_step,
                    segment,
                    delta_mm,
                }
            }
            Event::CameraDrift {
                camera,
                when,
                rotation_deg,
                translation_mm,
                focal_scale,
            } => {
                let (from_trial, to_trial, from_step, to_step) = span_keys(when);
                RawEvent::CameraDrift {
                    camera,
                    from_trial,
                    to_trial,
                    from_step,
                    to_step,
                    rotation_deg,
                    translation_mm,
                    focal_scale,
                }
            }
            Event::EncoderDrift {
                joint,
                when,
                offset_deg,
            } => {
                let (from_trial, to_trial, from_step, to_step) = span_keys(when);
                RawEvent::EncoderDrift {
                    joint,
                    from_trial,
                    to_trial,
                    from_step,
                    to_step,
                    offset_deg,
                }
            }
            Event::Noise { when, sigma } => {
                let (from_trial, to_trial, from_step, to_step) = span_keys(when);
                RawEvent::Noise {
                    from_trial,
                    to_trial,
                    from_step,
                    to_step,
                    sigma,
                }
            }
            Event::Reflex {
                camera,
                when,
                pixel,
                intensity,
            } => {
                let (from_trial, to_trial, from_step, to_step) = span_keys(when);
                RawEvent::Reflex {
                    camera,
                    from_trial,
                    to_trial,
                    from_step,
                    to_step,
                    pixel,
                    intensity,
                }
            }
            Event::Dimming { when, factor } => {
                let (from_trial, to_trial, from_step, to_step) = span_keys(when);
                RawEvent::Dimming {
                    from_trial,
                    to_trial,
                    from_step,
                    to_step,
                    factor,
                }
            }
        }
    }
}

/// The `events` of a scenario in their written form, every other key of the scenario ignored:
/// what [`timing_error`] reads again when reading the whole scenario failed.
#[derive(Debug, Deserialize)]
pub(super) struct WrittenEvents {
    #[serde(default)]
    events: Vec<RawEvent>,
}

/// Whether the TOML reader's failure `message` is an event's refused timing: then that error,
/// keyed `events[i].<key>`, so that the scenario reader places it at its key's line as it does
/// every value it refuses. (The reader itself knows only the error's text and the span of the
/// event's table.) `None` for any other failure.
pub(super) fn timing_error(written: &WrittenEvents, message: &str) -> Option<ConfigError> {
    written.events.iter().enumerate().find_map(|(i, raw)| {
        Event::try_from(raw.clone())
            .err()
            .filter(|e| e.to_string() == message.trim())
            .map(|e| e.under(&format!("events[{i}]")))
    })
}

impl Event {
    /// When the event acts, on its clock (checked when the event was read).
    pub fn when(&self) -> When {
        match self {
            Event::Segment { when, .. }
            | Event::CameraDrift { when, .. }
            | Event::EncoderDrift { when, .. }
            | Event::Noise { when, .. }
            | Event::Reflex { when, .. }
            | Event::Dimming { when, .. } => *when,
        }
    }

    /// What timing the event's kind takes.
    fn shape(&self) -> Shape {
        match self {
            Event::Segment { .. } => Shape::Once,
            Event::CameraDrift { .. } | Event::EncoderDrift { .. } => Shape::Ramp,
            Event::Noise { .. } | Event::Reflex { .. } | Event::Dimming { .. } => Shape::Window,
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
    /// Check the event's values; keys are relative to the event (`sigma`, `to_trial`). The
    /// timing of an event read from a file was checked on reading; this checks it again for an
    /// event built in code (a [`When`] that does not fit the event's kind).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.when().check(self.shape())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A scenario's events alone, to read and write them as a scenario file does.
    #[derive(Debug, Serialize, Deserialize)]
    struct Events {
        events: Vec<Event>,
    }

    /// Every kind of event on both clocks, as `toml` writes them (the keys a scenario file has).
    const WRITTEN: &str = r#"[[events]]
kind = "segment"
at_trial = 30
segment = "tool"
delta_mm = 100.0

[[events]]
kind = "segment"
at_step = 0
segment = "forearm"
delta_mm = -5.0

[[events]]
kind = "camera_drift"
camera = 1
from_trial = 1
to_trial = 11
rotation_deg = [0.0, 1.0, 0.0]
translation_mm = [0.0, 0.0, 0.0]
focal_scale = 1.02

[[events]]
kind = "encoder_drift"
joint = 2
from_step = 5
to_step = 50
offset_deg = 1.5

[[events]]
kind = "noise"
from_trial = 90
to_trial = 170
sigma = 3.0

[[events]]
kind = "reflex"
camera = 0
from_step = 7
pixel = [100.0, 100.0]
intensity = 250.0

[[events]]
kind = "dimming"
from_trial = 41
factor = 0.5
"#;

    #[test]
    fn the_time_keys_are_read_into_a_when_and_written_back_as_they_were() {
        let read: Events = toml::from_str(WRITTEN).unwrap();
        let when: Vec<When> = read.events.iter().map(Event::when).collect();
        assert_eq!(
            when,
            [
                When::at_trial(30),
                When::at_step(0),
                When::trials(1, 11),
                When::steps(5, 50),
                When::trials(90, 170),
                When::from_step(7),
                When::from_trial(41),
            ]
        );
        assert_eq!(
            when[2],
            When {
                clock: Clock::Trial,
                from: 1,
                to: Some(11)
            }
        );
        // Written in the same keys, in the same order (the text of scenario.toml and of the
        // scenario in checkpoint.json).
        let written = toml::to_string(&read).unwrap();
        assert_eq!(written, WRITTEN);
        let again: Events = toml::from_str(&written).unwrap();
        assert_eq!(again.events, read.events);
        assert!(read.events.iter().all(|e| e.validate().is_ok()));
    }

    #[test]
    fn a_timing_that_does_not_fit_the_event_is_refused_when_read() {
        let err = |text: &str| {
            toml::from_str::<Events>(&format!("[[events]]\n{text}"))
                .unwrap_err()
                .message()
                .to_string()
        };
        assert_eq!(
            err("kind = \"noise\"\nfrom_trial = 9\nto_trial = 3\nsigma = 1.0\n"),
            "to_trial: needs 1 <= from_trial <= to_trial"
        );
        assert_eq!(
            err("kind = \"encoder_drift\"\njoint = 1\nfrom_step = 9\noffset_deg = 1.0\n"),
            "to_step: a drift needs `from_step` and `to_step`"
        );
        assert_eq!(
            err("kind = \"segment\"\nat_trial = 0\nsegment = \"tool\"\ndelta_mm = 1.0\n"),
            "at_trial: trials are counted from 1"
        );
    }

    #[test]
    fn an_event_built_in_code_is_checked_by_validate() {
        let segment = |when| Event::Segment {
            when,
            segment: Segment::Tool,
            delta_mm: 10.0,
        };
        assert!(segment(When::at_step(0)).validate().is_ok());
        let e = segment(When::trials(3, 5)).validate().unwrap_err();
        assert_eq!(e.key, "at_trial", "{e}");
        let e = segment(When::at_trial(0)).validate().unwrap_err();
        assert_eq!(e.to_string(), "at_trial: trials are counted from 1");
        let drift = |when| Event::EncoderDrift {
            joint: 1,
            when,
            offset_deg: 1.0,
        };
        let e = drift(When::from_trial(3)).validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "to_trial: a drift needs `from_trial` and `to_trial`"
        );
        let e = drift(When::steps(9, 3)).validate().unwrap_err();
        assert_eq!(
            e.to_string(),
            "to_step: needs 0 <= from_step <= to_step, got 9..3"
        );
        let noise = |when| Event::Noise { when, sigma: 1.0 };
        assert!(noise(When::from_step(0)).validate().is_ok());
        let e = noise(When::from_trial(0)).validate().unwrap_err();
        assert_eq!(e.to_string(), "to_trial: needs 1 <= from_trial <= to_trial");
    }
}
