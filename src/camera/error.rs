//! Errors of the camera rig at run time: a camera index that does not exist, a disturbance out of
//! range, a frame source that could not deliver. (A configuration that is not accepted is a
//! [`ConfigError`]; a lamp that is not seen is a [`DetectError`](super::DetectError).)

use crate::validate::ConfigError;

/// What went wrong changing the cameras at run time or getting a frame.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// There is no camera with this index (the rig has
    /// [`NUM_CAMERAS`](super::NUM_CAMERAS)).
    #[error("no camera {camera}")]
    NoCamera { camera: usize },
    /// A disturbance outside its accepted range. The key names it within
    /// [`Disturbances`](super::Disturbances): `noise_sigma`, `lamp_dimming`, `focal_scales[1]`,
    /// `pose_offsets[0]`, `reflexes[1][0]`.
    #[error("{0}")]
    Disturbance(ConfigError),
    /// A frame source could not deliver a frame (for instance a hardware frame grabber's
    /// timeout, or a lamp-off frame that cannot be had).
    #[error("frame source: {0}")]
    FrameSource(String),
}
