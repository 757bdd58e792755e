//! The lamp detector of paper section III-B, on image regions, so that a hardware frame source
//! can use it as it is.
//!
//! 1. `Pi_max`: the set of maximally bright pixels over all regions.
//! 2. `Pi_rect`: the smallest axis-aligned rectangle enclosing `Pi_max`; its centre is the lamp's
//!    image position. With pixel centres at integer coordinates the centre lies on the
//!    0.5-pixel grid.
//! 3. Consistency tests: the size of `Pi_max` and the covering ratio `|Pi_max| / |Pi_rect|`.
//! 4. In dubious cases (a failed shape test, an unsaturated maximum, or always if so
//!    configured) the response to turning the lamp off, `beta_on^max - beta_off^max`: the level
//!    of `Pi_max` with the lamp on minus the brightest level of the same pixels with the lamp
//!    off (a reflex stays as bright as it was; the lamp's pixels drop to the background). Only
//!    then is the lamp-off frame requested (lazily, through a closure); it must cover the
//!    pixels of `Pi_max`.
//!
//! Decision: shape passes and not dubious: the lamp. Dubious: a response below the minimum
//! means the brightest thing is not the lamp ([`DetectError::SpuriousReflex`]); a sufficient
//! response with a failed shape test means the lamp is there but its image is not a clean spot
//! ([`DetectError::Ambiguous`]); otherwise the lamp.
//!
//! With [`DetectorConfig::mask_reflexes`] (beyond the paper, off by default) a dubious case that
//! would fail is looked at once more: `Pi_max` becomes the brightest set among the pixels whose
//! level drops by at least `min_on_off_difference` when the lamp is turned off, and the shape
//! tests decide. A reflex as bright as the lamp (both saturated, one brightest set too large) or
//! brighter than a dimmed lamp is then masked, and the lamp is reported where it is.

use super::config::DetectorConfig;
use super::error::CameraError;
use super::frame::Frame;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Why the lamp is not visible to a camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum NotVisibleCause {
    /// The lamp's centre projects outside the image or lies behind the camera.
    OutOfImage,
    /// A link of the arm blocks the line of sight to the lamp's centre.
    Occluded {
        /// The link's name (see [`crate::robot::LINK_NAMES`]).
        link: String,
        /// The collision shape's name in the URDF.
        shape: String,
    },
}

impl std::fmt::Display for NotVisibleCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotVisibleCause::OutOfImage => write!(f, "out of the image"),
            NotVisibleCause::Occluded { link, shape } => {
                write!(f, "occluded by {link} (shape {shape})")
            }
        }
    }
}

/// Why no image coordinates were reported.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum DetectError {
    /// The lamp cannot be seen by this camera.
    #[error("lamp not visible in camera {camera}: {cause}")]
    NotVisible {
        camera: usize,
        cause: NotVisibleCause,
    },
    /// The brightest spot does not respond to turning the lamp off: a spurious reflex.
    #[error(
        "spurious reflex in camera {camera}: brightest level {brightness}, on/off response {response:.0} gray levels"
    )]
    SpuriousReflex {
        camera: usize,
        /// Gray level of the brightest set with the lamp on.
        brightness: u8,
        /// `beta_on^max - beta_off^max`.
        response: f64,
        /// The centre of the brightest set's rectangle (where the reflex is).
        position: [f64; 2],
    },
    /// The lamp responds to on/off, but its brightest set fails the shape tests.
    #[error(
        "ambiguous lamp image in camera {camera}: {set_size} brightest pixels, covering ratio {covering:.2}"
    )]
    Ambiguous {
        camera: usize,
        set_size: usize,
        covering: f64,
    },
    /// The frames handed to the detector are unusable (empty, inconsistent, or the lamp-off
    /// frame could not be had).
    #[error("bad frame from camera {camera}: {problem}")]
    BadFrame { camera: usize, problem: String },
}

impl DetectError {
    /// The camera the failure concerns.
    pub fn camera(&self) -> usize {
        match self {
            DetectError::NotVisible { camera, .. }
            | DetectError::SpuriousReflex { camera, .. }
            | DetectError::Ambiguous { camera, .. }
            | DetectError::BadFrame { camera, .. } => *camera,
        }
    }
}

/// A successful detection in one camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Detection {
    /// Centre of the rectangle enclosing the brightest set (pixels, on the 0.5-pixel grid).
    pub position: Vector2<f64>,
    /// Gray level of the brightest set.
    pub brightness: u8,
    /// Number of pixels in the brightest set.
    pub set_size: usize,
    /// The enclosing rectangle, inclusive: `[x_min, y_min, x_max, y_max]`.
    pub rect: [u32; 4],
    /// `set_size` / rectangle area.
    pub covering: f64,
    /// `beta_on^max - beta_off^max`, if the lamp-off frame was needed.
    pub on_off_response: Option<f64>,
}

/// The lamp detector (paper section III-B).
#[derive(Debug, Clone, PartialEq)]
pub struct Detector {
    pub config: DetectorConfig,
}

/// A set of pixels and its enclosing rectangle: `Pi_max` and `Pi_rect` of section III-B.
#[derive(Debug, Clone, Copy)]
struct PixelSet {
    n: usize,
    x_min: u32,
    y_min: u32,
    x_max: u32,
    y_max: u32,
}

impl PixelSet {
    fn new() -> Self {
        PixelSet {
            n: 0,
            x_min: u32::MAX,
            y_min: u32::MAX,
            x_max: 0,
            y_max: 0,
        }
    }

    fn add(&mut self, x: u32, y: u32) {
        self.n += 1;
        self.x_min = self.x_min.min(x);
        self.x_max = self.x_max.max(x);
        self.y_min = self.y_min.min(y);
        self.y_max = self.y_max.max(y);
    }

    /// `|Pi_max| / |Pi_rect|`.
    fn covering(&self) -> f64 {
        let area = (self.x_max - self.x_min + 1) as f64 * (self.y_max - self.y_min + 1) as f64;
        self.n as f64 / area
    }

    /// The centre of `Pi_rect`, on the 0.5-pixel grid.
    fn centre(&self) -> Vector2<f64> {
        Vector2::new(
            0.5 * (self.x_min as f64 + self.x_max as f64),
            0.5 * (self.y_min as f64 + self.y_max as f64),
        )
    }

    /// The consistency tests: size of the set and covering ratio.
    fn shape_ok(&self, c: &DetectorConfig) -> bool {
        self.n >= c.min_set_size && self.n <= c.max_set_size && self.covering() >= c.min_covering
    }

    fn detection(&self, brightness: u8, on_off_response: Option<f64>) -> Detection {
        Detection {
            position: self.centre(),
            brightness,
            set_size: self.n,
            rect: [self.x_min, self.y_min, self.x_max, self.y_max],
            covering: self.covering(),
            on_off_response,
        }
    }
}

fn max_level(frames: &[Frame]) -> Option<u8> {
    frames.iter().flat_map(|f| f.data.iter().copied()).max()
}

impl Detector {
    pub fn new(config: DetectorConfig) -> Self {
        Detector { config }
    }

    /// Detect the lamp in `on` (disjoint regions of one camera's lamp-on image; a single full
    /// frame from a hardware source). `off` supplies the same regions with the lamp off and is
    /// called only in dubious cases; its error (e.g. [`CameraError::FrameSource`]) is reported
    /// as [`DetectError::BadFrame`]. `camera` is used to label errors.
    pub fn detect<F>(&self, camera: usize, on: &[Frame], off: F) -> Result<Detection, DetectError>
    where
        F: FnOnce() -> Result<Vec<Frame>, CameraError>,
    {
        let bad = |problem: String| DetectError::BadFrame { camera, problem };
        if let Some(f) = on.iter().find(|f| !f.is_consistent()) {
            return Err(bad(format!(
                "region at ({}, {}) has {} bytes for {}x{} pixels",
                f.x0,
                f.y0,
                f.data.len(),
                f.width,
                f.height
            )));
        }
        let beta_on = max_level(on).ok_or_else(|| bad("no pixels".into()))?;
        // Pi_max and its enclosing rectangle.
        let mut set = PixelSet::new();
        for f in on {
            for (k, _) in f.data.iter().enumerate().filter(|(_, v)| **v == beta_on) {
                set.add(f.x0 + k as u32 % f.width, f.y0 + k as u32 / f.width);
            }
        }
        let position = set.centre();
        let c = &self.config;
        let shape_ok = set.shape_ok(c);
        let dubious = !shape_ok || beta_on < c.dubious_below || c.always_check_on_off;
        if !dubious {
            return Ok(set.detection(beta_on, None));
        }
        let off = off().map_err(|e| bad(format!("lamp-off frame: {e}")))?;
        if off.iter().any(|f| !f.is_consistent()) {
            return Err(bad("inconsistent lamp-off region".into()));
        }
        // beta_off^max: the brightest of Pi_max's pixels in the lamp-off frame.
        let mut beta_off = 0u8;
        for f in on {
            for (k, _) in f.data.iter().enumerate().filter(|(_, v)| **v == beta_on) {
                let x = f.x0 + k as u32 % f.width;
                let y = f.y0 + k as u32 / f.width;
                let v = off.iter().find_map(|o| o.get(x, y)).ok_or_else(|| {
                    bad(format!("lamp-off frame does not cover pixel ({x}, {y})"))
                })?;
                beta_off = beta_off.max(v);
            }
        }
        let response = beta_on as f64 - beta_off as f64;
        if c.mask_reflexes && (response < c.min_on_off_difference || !shape_ok) {
            return self.detect_responding(camera, on, &off, beta_on, response, position);
        }
        if response < c.min_on_off_difference {
            return Err(DetectError::SpuriousReflex {
                camera,
                brightness: beta_on,
                response,
                position: [position.x, position.y],
            });
        }
        if !shape_ok {
            return Err(DetectError::Ambiguous {
                camera,
                set_size: set.n,
                covering: set.covering(),
            });
        }
        Ok(set.detection(beta_on, Some(response)))
    }

    /// The second look of [`DetectorConfig::mask_reflexes`]: `Pi_max` among the pixels that
    /// respond to the lamp being turned off. `beta_on`, `response` and `position` are those of
    /// the first look, reported if no pixel responds.
    fn detect_responding(
        &self,
        camera: usize,
        on: &[Frame],
        off: &[Frame],
        beta_on: u8,
        response: f64,
        position: Vector2<f64>,
    ) -> Result<Detection, DetectError> {
        let c = &self.config;
        // (x, y, on level, off level) of every responding pixel.
        let mut responding = Vec::new();
        for f in on {
            for (k, &v) in f.data.iter().enumerate() {
                let x = f.x0 + k as u32 % f.width;
                let y = f.y0 + k as u32 / f.width;
                let o =
                    off.iter()
                        .find_map(|o| o.get(x, y))
                        .ok_or_else(|| DetectError::BadFrame {
                            camera,
                            problem: format!("lamp-off frame does not cover pixel ({x}, {y})"),
                        })?;
                if v as f64 - o as f64 >= c.min_on_off_difference {
                    responding.push((x, y, v, o));
                }
            }
        }
        let Some(beta) = responding.iter().map(|p| p.2).max() else {
            return Err(DetectError::SpuriousReflex {
                camera,
                brightness: beta_on,
                response,
                position: [position.x, position.y],
            });
        };
        let mut set = PixelSet::new();
        let mut beta_off = 0u8;
        for &(x, y, _, o) in responding.iter().filter(|p| p.2 == beta) {
            set.add(x, y);
            beta_off = beta_off.max(o);
        }
        if !set.shape_ok(c) {
            return Err(DetectError::Ambiguous {
                camera,
                set_size: set.n,
                covering: set.covering(),
            });
        }
        Ok(set.detection(beta, Some(beta as f64 - beta_off as f64)))
    }
}
