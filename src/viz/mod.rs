//! Rerun visualisation of a run: watch the network unfold (the paper's Fig. 6) and the arm move
//! while it learns, live in the Rerun viewer or saved to an `.rrd` file for later.
//!
//! The experiment shows its state through its [`crate::experiment::TrialObserver`] hook; [`Viz`]
//! is the observer that logs it to Rerun. It reads state, it never changes it: a run with
//! `--rerun` gives the same `trials.csv` as one without.
//!
//! # What is logged, on the `trial` timeline (trial 0: before the first trial)
//!
//! | entity | archetype | when |
//! |---|---|---|
//! | `world` | view coordinates (Z up) | static |
//! | `world/table`, `world/safety`, `world/workspace` | boxes, wire boxes, line strips | static |
//! | `world/camera0`, `world/camera1` | `Transform3D` + `Pinhole` (frustum) | trial 0, and whenever a camera drifts |
//! | `world/cameraK/image` | `Image` (L8), rendered at the trial's last pose | every [`VizConfig::image_every`] trials |
//! | `world/cameraK/network` | `Points2D`: `(w1, w2)` on camera 0, `(w3, w4)` on camera 1 (Fig. 6) | every [`VizConfig::network_every`] trials, trial 0, 1, the last and the scenario's snapshot trials |
//! | `world/cameraK/network/lattice` | `LineStrips2D`: SOM lattice edges | with the network (SOM only) |
//! | `world/network`, `world/network/lattice` | the network triangulated from both cameras | with the network |
//! | `world/cameraK/target`, `world/cameraK/lamp` (+ `/path`) | `Points2D`: target as seen, the lamp after the coarse and each fine move | every trial |
//! | `world/target`, `world/lamp` (+ `/path`) | `Points3D`: the same in 3-D | every trial |
//! | `world/arm/{boxes,cylinders,capsules,spheres}` | the URDF collision shapes at the trial's last pose | every trial |
//! | `error/raw/{coarse,fine1..K}` | `Scalars` (mm): the errors of each successful trial | every trial |
//! | `error/avg/{coarse,fine1..K}` | `Scalars` (mm): their moving averages (alpha = 0.03) | every trial |
//! | `failed/total` | `Scalars`: failed trials so far | every trial |
//! | `log/events`, `log/failures` | `TextLog`: elongations, drift start and end; failed trials | when they happen |
//!
//! Image coordinates: the crate puts pixel centres at integer coordinates, Rerun at `+0.5`;
//! every 2-D position is shifted by half a pixel so that it lies on the right pixel of the
//! image.
//!
//! # Layout
//! | file | what |
//! |---|---|
//! | `target.rs` | [`RerunTarget`]: the `--rerun` option |
//! | `config.rs` | [`VizConfig`]: how often images and the network are logged |
//! | `open.rs` | [`open`]: a recording opened for a viewer or a file; [`VizError`] |
//! | `recorder.rs` | [`Viz`]: the recording stream and what is remembered between trials |
//! | `observer.rs` | `Viz` as the experiment's observer: what is logged when |
//! | `blueprint.rs` | the viewer layout |
//! | `scene.rs` | the static scene: table, safety zones, workspace |
//! | `cameras.rs` | the cameras as pinholes, their rendered images |
//! | `network.rs` | the network on the image planes and triangulated |
//! | `positions.rs` | the target and the lamp after each move |
//! | `arm.rs` | the arm's collision shapes |
//! | `scalars.rs` | the error curves and the failure count |
//! | `schedule.rs` | the texts of the timed disturbances |
//! | `convert.rs`, `style.rs` | conversions to Rerun's types; colours |

mod arm;
mod blueprint;
mod cameras;
mod config;
mod convert;
mod network;
mod observer;
mod open;
mod positions;
mod recorder;
mod scalars;
mod scene;
mod schedule;
mod style;
mod target;

pub use config::VizConfig;
pub use open::{NO_VIEWER, RERUN_VERSION, VizError, open, viewer_on_path};
pub use recorder::Viz;
pub use target::{DEFAULT_CONNECT_URL, DEFAULT_RRD, RerunTarget, RerunTargetError};
