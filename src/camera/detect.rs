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
//! With [`DetectionMethod::Centroid`] (beyond the paper, as its section V proposes; off by
//! default) step 2 puts the lamp at the grey-value centroid of its pixel set instead: the
//! 8-connected pixels around `Pi_max` brighter than a level between the background (the median
//! of a ring of pixels [`CENTROID_RING_PX`] outside `Pi_rect`) and the peak, weighted by their excess over that
//! level. The consistency tests of step 3 judge that set (its own size bounds, the same
//! covering ratio); steps 4 and the decision are the paper's. An unsaturated lamp, whose
//! `Pi_max` is one pixel and fails the paper's size test, is so found where it is.
//!
//! With [`DetectorConfig::mask_reflexes`] (beyond the paper, off by default) a dubious case that
//! would fail is looked at once more: `Pi_max` becomes the brightest set among the pixels whose
//! level drops by at least `min_on_off_difference` when the lamp is turned off, and the shape
//! tests decide. A reflex as bright as the lamp (both saturated, one brightest set too large) or
//! brighter than a dimmed lamp is then masked, and the lamp is reported where it is.

use super::config::{DetectionMethod, DetectorConfig};
use super::error::CameraError;
use super::frame::Frame;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Why the lamp is not visible to a camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum NotVisibleCause {
    /// The lamp's centre projects outside the image or lies behind the camera.
    OutOfImage,
    /// The arm covers all of the lamp's disk and the detector did not find it in the image
    /// (from [`crate::camera::StereoCameras::observe`]: the detector decides on the image, the
    /// simulator names what covered the lamp; a failure on a partly covered lamp is the
    /// detector's own error). From
    /// [`crate::camera::StereoCameras::visibility`], the geometric query: a link blocks the ray
    /// to the lamp's centre (no detector ran: `detector` is `None`).
    Occluded {
        /// The link's name (see [`crate::robot::LINK_NAMES`]).
        link: String,
        /// The collision shape's name in the URDF (the one that covers most of the lamp).
        shape: String,
        /// The covered fraction of the lamp's disk (of its
        /// [`LAMP_SAMPLES`](crate::camera::LAMP_SAMPLES) rays).
        covered: f64,
        /// What the detector reported on the image.
        detector: Option<Box<DetectError>>,
    },
}

impl std::fmt::Display for NotVisibleCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotVisibleCause::OutOfImage => write!(f, "out of the image"),
            NotVisibleCause::Occluded {
                link,
                shape,
                covered,
                detector,
            } => {
                write!(
                    f,
                    "occluded by {link} (shape {shape}), {:.0}% of the lamp's disk covered",
                    100.0 * covered
                )?;
                match detector {
                    Some(d) => write!(f, "; the detector: {d}"),
                    None => Ok(()),
                }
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
    /// The lamp's image position (pixels): the centre of the rectangle enclosing the brightest
    /// set, on the 0.5-pixel grid (the paper's method), or the lamp's grey-value centroid
    /// ([`DetectionMethod::Centroid`]).
    pub position: Vector2<f64>,
    /// Gray level of the brightest set.
    pub brightness: u8,
    /// Number of pixels in the brightest set (the lamp's pixel set with the centroid method).
    pub set_size: usize,
    /// The set's enclosing rectangle, inclusive: `[x_min, y_min, x_max, y_max]`.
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

    fn detection(
        &self,
        position: Vector2<f64>,
        brightness: u8,
        on_off_response: Option<f64>,
    ) -> Detection {
        Detection {
            position,
            brightness,
            set_size: self.n,
            rect: [self.x_min, self.y_min, self.x_max, self.y_max],
            covering: self.covering(),
            on_off_response,
        }
    }
}

/// Where the lamp is put and the pixel set the consistency tests judge: `Pi_max` and its
/// rectangle's centre (the paper's method), or the lamp's pixel set and its grey-value
/// centroid ([`DetectionMethod::Centroid`]).
#[derive(Debug, Clone, Copy)]
struct Located {
    set: PixelSet,
    position: Vector2<f64>,
}

impl Located {
    fn shape_ok(&self, c: &DetectorConfig) -> bool {
        match c.method {
            DetectionMethod::Rectangle => self.set.shape_ok(c),
            DetectionMethod::Centroid => {
                self.set.n >= c.centroid_min_set_size
                    && self.set.n <= c.centroid_max_set_size
                    && self.set.covering() >= c.min_covering
            }
        }
    }

    fn detection(&self, brightness: u8, on_off_response: Option<f64>) -> Detection {
        self.set
            .detection(self.position, brightness, on_off_response)
    }
}

/// Distance (pixels, Chebyshev) from the brightest set's rectangle of the ring whose median is
/// the centroid detector's background: past the lamp's halo (its saturated core's edge is about
/// 2 pixels inside the point where it adds less than a gray level), near enough to see the arm
/// behind the lamp as the lamp's pixels do. The region render covers it.
pub const CENTROID_RING_PX: u32 = 4;

fn median(mut v: Vec<u8>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_unstable();
    let m = v.len() / 2;
    Some(if v.len().is_multiple_of(2) {
        0.5 * (v[m - 1] as f64 + v[m] as f64)
    } else {
        v[m] as f64
    })
}

/// The background level around the lamp: the median of the pixels on the ring at
/// [`CENTROID_RING_PX`] from the brightest set's rectangle `around`, as far as the frames
/// cover it; where they cover none of it, the median of the frames' border pixels.
fn local_background(frames: &[Frame], around: &PixelSet) -> Option<f64> {
    let d = CENTROID_RING_PX as i64;
    let (x0, y0) = (around.x_min as i64 - d, around.y_min as i64 - d);
    let (x1, y1) = (around.x_max as i64 + d, around.y_max as i64 + d);
    let mut ring: Vec<u8> = Vec::new();
    let mut border: Vec<u8> = Vec::new();
    for f in frames {
        let (w, h) = (f.width as usize, f.height as usize);
        for y in 0..h {
            for x in 0..w {
                let (gx, gy) = (f.x0 as i64 + x as i64, f.y0 as i64 + y as i64);
                let on_ring = (gx == x0 || gx == x1) && (y0..=y1).contains(&gy)
                    || (gy == y0 || gy == y1) && (x0..=x1).contains(&gx);
                if on_ring {
                    ring.push(f.data[y * w + x]);
                }
                if x == 0 || y == 0 || x + 1 == w || y + 1 == h {
                    border.push(f.data[y * w + x]);
                }
            }
        }
    }
    median(ring).or_else(|| median(border))
}

/// [`DetectionMethod::Centroid`]: the lamp's pixel set, grown (8-connected, within each
/// region) from the seed pixels over the pixels brighter than `level = background +
/// centroid_level * (peak - background)`, and its grey-value centroid with the weights
/// `v - level` (zero at the set's edge, so a pixel that crosses the level moves the centroid
/// continuously). `seeds` is the brightest set, `seed(x, y, v)` tells its pixels.
fn centroid(
    c: &DetectorConfig,
    frames: &[Frame],
    peak: u8,
    seeds: &PixelSet,
    seed: impl Fn(u32, u32, u8) -> bool,
) -> Located {
    let background = local_background(frames, seeds)
        .unwrap_or(0.0)
        .min(peak as f64);
    let level = background + c.centroid_level * (peak as f64 - background);
    let mut set = PixelSet::new();
    let (mut sw, mut sx, mut sy) = (0.0f64, 0.0f64, 0.0f64);
    for f in frames {
        let (w, h) = (f.width as usize, f.height as usize);
        let mut seen = vec![false; w * h];
        let mut stack: Vec<usize> = Vec::new();
        for (k, &v) in f.data.iter().enumerate() {
            if seed(f.x0 + (k % w) as u32, f.y0 + (k / w) as u32, v) {
                seen[k] = true;
                stack.push(k);
            }
        }
        while let Some(k) = stack.pop() {
            let (x, y) = (k % w, k / w);
            let v = f.data[k] as f64;
            let (gx, gy) = (f.x0 + x as u32, f.y0 + y as u32);
            set.add(gx, gy);
            let wgt = (v - level).max(0.0);
            sw += wgt;
            sx += wgt * gx as f64;
            sy += wgt * gy as f64;
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                        continue;
                    }
                    let n = ny as usize * w + nx as usize;
                    if !seen[n] && f.data[n] as f64 > level {
                        seen[n] = true;
                        stack.push(n);
                    }
                }
            }
        }
    }
    let position = if sw > 0.0 {
        Vector2::new(sx / sw, sy / sw)
    } else {
        // A flat set (peak at the background): the rectangle's centre.
        set.centre()
    };
    Located { set, position }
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
        let located = match c.method {
            DetectionMethod::Rectangle => Located { set, position },
            DetectionMethod::Centroid => centroid(c, on, beta_on, &set, |_, _, v| v == beta_on),
        };
        let shape_ok = located.shape_ok(c);
        let dubious = !shape_ok || beta_on < c.dubious_below || c.always_check_on_off;
        if !dubious {
            return Ok(located.detection(beta_on, None));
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
                set_size: located.set.n,
                covering: located.set.covering(),
            });
        }
        Ok(located.detection(beta_on, Some(response)))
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
        let located = match c.method {
            DetectionMethod::Rectangle => Located {
                set,
                position: set.centre(),
            },
            DetectionMethod::Centroid => centroid(c, on, beta, &set, |x, y, _| {
                responding
                    .iter()
                    .any(|p| p.2 == beta && p.0 == x && p.1 == y)
            }),
        };
        if !located.shape_ok(c) {
            return Err(DetectError::Ambiguous {
                camera,
                set_size: located.set.n,
                covering: located.set.covering(),
            });
        }
        Ok(located.detection(beta, Some(beta as f64 - beta_off as f64)))
    }
}
