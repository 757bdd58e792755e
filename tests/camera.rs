//! The cameras and the lamp detector: placement, detection accuracy against the exact
//! projection, consistency tests against reflexes, occlusion, the paper's Fig. 5 plateaus,
//! disturbances, and PNG export.
//!
//! One test binary; each concern is a file in `tests/camera/`.

mod common;

#[path = "camera/support.rs"]
mod support;

#[path = "camera/config.rs"]
mod config;
#[path = "camera/detection.rs"]
mod detection;
#[path = "camera/disturbances.rs"]
mod disturbances;
#[path = "camera/fig5.rs"]
mod fig5;
#[path = "camera/placement.rs"]
mod placement;
#[path = "camera/reflexes.rs"]
mod reflexes;
#[path = "camera/snapshot.rs"]
mod snapshot;
#[path = "camera/visibility.rs"]
mod visibility;
