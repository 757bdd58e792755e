//! The two cameras and the paper's lamp detector (sections III-A, III-B; Fig. 5).
//!
//! The learner sees the world only through [`StereoCameras::observe`]: the lamp's true position
//! is rendered into two 560x480 8-bit monochrome images as a small saturated spot over a noisy
//! background, and the detector of section III-B extracts `u = (u1, u2, u3, u4)`, the centres
//! of the rectangles enclosing each camera's maximally bright pixels, on the 0.5-pixel grid.
//! Accuracy is therefore limited by resolution and that quantisation, as in the paper, not by
//! an exact projection with noise added.
//!
//! Conventions. Base frame: z up, robot at the origin facing +x (see [`crate::robot`]).
//! Camera frame: x right, y down, z forward. Image coordinates: the centre of pixel
//! `(column i, row j)` is at `(i, j)`, origin at the centre of the top-left pixel, x right,
//! y down; [`PinholeCamera::project`] and the detector use the same convention, so a detected
//! position and an exact projection compare directly.
//!
//! Default placement ([`StereoConfig::default`]): both cameras 2.67 m from their aim point, in
//! front of the robot at (2.90, +-1.30, 1.40) m, aimed at (0.55, +-0.17, 0.82) m, optical axes
//! 50.0 degrees apart, f = 740 px (about 3.7 mm per pixel at the workspace centre). The whole
//! workspace (the sphere segment of radius 1 m around the shoulder with x >= 0.3 m and
//! z >= 0.15 m) projects into both images with a margin of at least 14 pixels.
//!
//! Speed. [`StereoCameras::observe`] renders only the regions that can hold the brightest
//! pixels: the lamp's spot and each reflex. Elsewhere the image holds background, the arm's
//! faint silhouette and noise, which stay below `background + arm_contrast + 6 sigma + 1`;
//! whenever the rendered regions are brighter than that bound, the detector's result is the one
//! it would give on the full frame. Within the regions the arm's shading (at most
//! `arm_contrast`) is ray cast only for pixels within `arm_contrast` of the regions' maximum,
//! the only ones it could lift into the brightest set. When the regions are not brighter than
//! the bound (a lamp dimmed almost to darkness), the full frame is rendered and searched
//! instead. [`StereoCameras::render_full`] renders the whole frame, with the arm, for export and
//! visualisation; with the same noise draws both give the same detection.
//!
//! Simplifications, documented: occlusion is decided by the ray to the lamp's centre (a lamp
//! partly hidden is either wholly visible or hidden); a hidden or out-of-image lamp is reported
//! as [`DetectError::NotVisible`] from geometry before any image is searched (a real detector
//! would report a spurious reflex or ambiguity there, or be fooled by a lamp-like reflex); the
//! lens has no distortion; reflexes do not respond to the lamp.
//!
//! Randomness: every noise draw comes from the RNG passed in.
//!
//! Files: `config` (the configuration), `pinhole` ([`PinholeCamera`]), `stereo`
//! ([`StereoCameras`]: calibration, projection, visibility, the disturbances' setters),
//! `observe` (the region render and the full frame), `render` (spots and noise), `occlusion`
//! (ray casts against the arm), `detect` (the paper's [`Detector`]), `frame` ([`Frame`], PNG
//! export), `disturbance` ([`Disturbances`] and their checks), `reflex` ([`Reflex`]), `snapshot`
//! ([`Snapshot`]), `error` ([`CameraError`]).

mod config;
mod detect;
mod disturbance;
mod error;
mod frame;
mod observe;
mod occlusion;
mod pinhole;
mod reflex;
mod render;
mod snapshot;
mod stereo;

pub use config::{
    CameraConfig, DetectionMethod, DetectorConfig, LampConfig, NUM_CAMERAS, NoiseConfig,
    StereoConfig,
};
pub use detect::{DetectError, Detection, Detector, NotVisibleCause};
pub use disturbance::Disturbances;
pub use error::CameraError;
pub use frame::{Frame, save_png};
pub use pinhole::PinholeCamera;
pub use reflex::{DEFAULT_REFLEX_SIGMA_PX, Reflex};
pub use snapshot::Snapshot;
pub use stereo::StereoCameras;
