//! Timed events of a scenario: the paper's +100 mm elongation at trial 3000 (section IV-A-3),
//! calibration drift of the cameras and encoders, sensor noise, reflexes and dimming.

use crate::robot::Segment;
use crate::validate::{ConfigError, all_finite};
use serde::{Deserialize, Serialize};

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

/// A closed ramp `from..=to` of trials (drift events).
fn ramp(from: usize, to: usize) -> Result<(), ConfigError> {
    if from < 1 || to < from {
        return Err(ConfigError::new(
            "to_trial",
            format!("needs 1 <= from_trial <= to_trial, got {from}..{to}"),
        ));
    }
    Ok(())
}

/// A window from `from` to an optional `to` (noise, reflexes, dimming).
fn window(from: usize, to: Option<usize>) -> Result<(), ConfigError> {
    if from < 1 || to.is_some_and(|t| t < from) {
        return Err(ConfigError::new(
            "to_trial",
            "needs 1 <= from_trial <= to_trial",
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
        match self {
            Event::Segment {
                at_trial, delta_mm, ..
            } => {
                if *at_trial < 1 {
                    return Err(ConfigError::new("at_trial", "trials are counted from 1"));
                }
                bounded(
                    "delta_mm",
                    *delta_mm,
                    |d| d.abs() <= 300.0,
                    "must be finite and within +-300 mm",
                )
            }
            Event::CameraDrift {
                camera,
                from_trial,
                to_trial,
                rotation_deg,
                translation_mm,
                focal_scale,
            } => camera_drift(
                *camera,
                (*from_trial, *to_trial),
                rotation_deg,
                translation_mm,
                *focal_scale,
            ),
            Event::EncoderDrift {
                joint,
                from_trial,
                to_trial,
                offset_deg,
            } => encoder_drift(*joint, (*from_trial, *to_trial), *offset_deg),
            Event::Noise {
                from_trial,
                to_trial,
                sigma,
            } => {
                window(*from_trial, *to_trial)?;
                bounded(
                    "sigma",
                    *sigma,
                    |s| (0.0..=100.0).contains(&s),
                    "must be in [0, 100] grey levels",
                )
            }
            Event::Reflex {
                camera,
                from_trial,
                to_trial,
                pixel,
                intensity,
            } => reflex(*camera, (*from_trial, *to_trial), pixel, *intensity),
            Event::Dimming {
                from_trial,
                to_trial,
                factor,
            } => {
                window(*from_trial, *to_trial)?;
                bounded(
                    "factor",
                    *factor,
                    |f| (0.0..=1.0).contains(&f),
                    "must be in [0, 1]",
                )
            }
        }
    }
}

fn camera_drift(
    camera: usize,
    (from, to): (usize, usize),
    rotation_deg: &[f64; 3],
    translation_mm: &[f64; 3],
    focal_scale: f64,
) -> Result<(), ConfigError> {
    camera_index(camera)?;
    ramp(from, to)?;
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

fn encoder_drift(
    joint: usize,
    (from, to): (usize, usize),
    offset_deg: f64,
) -> Result<(), ConfigError> {
    if !(1..=3).contains(&joint) {
        return Err(ConfigError::new(
            "joint",
            format!("must be 1, 2 or 3, got {joint}"),
        ));
    }
    ramp(from, to)?;
    bounded(
        "offset_deg",
        offset_deg,
        |o| o.abs() <= 20.0,
        "must be finite and within +-20 deg",
    )
}

fn reflex(
    camera: usize,
    (from, to): (usize, Option<usize>),
    pixel: &[f64; 2],
    intensity: f64,
) -> Result<(), ConfigError> {
    camera_index(camera)?;
    window(from, to)?;
    all_finite("pixel", pixel).map_err(|_| ConfigError::new("pixel", "must be finite"))?;
    bounded(
        "intensity",
        intensity,
        |i| i > 0.0 && i <= 255.0,
        "must be in (0, 255]",
    )
}
