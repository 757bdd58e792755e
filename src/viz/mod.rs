//! Rerun visualisation of a run: watch the network unfold (the paper's Fig. 6) and the arm move
//! while it learns, live in the Rerun viewer or saved to an `.rrd` file for later.
//!
//! The experiment shows its state through its [`crate::experiment::TrialObserver`] hook; [`Viz`] is the observer
//! that logs it to Rerun. It reads state, it never changes it: a run with `--rerun` gives the
//! same `trials.csv` as one without.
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

mod recorder;

pub use recorder::Viz;

use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The Rerun version this crate logs with; the viewer must match it.
pub const RERUN_VERSION: &str = "0.36.3";

/// The file name of a saved recording in the run's output folder (`--rerun save`).
pub const DEFAULT_RRD: &str = "rerun.rrd";

/// What `--rerun spawn` says when no viewer is installed.
pub const NO_VIEWER: &str = "no Rerun viewer found; install the matching one with `pip install rerun-sdk==0.36.3` (or `cargo install rerun-cli --version 0.36.3 --locked`), or use --rerun save";

/// The default address of a running viewer (`--rerun connect`).
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Where the Rerun data goes (the `--rerun` option).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RerunTarget {
    /// `spawn`: start a viewer and stream to it.
    Spawn,
    /// `connect[=ADDR]`: stream to a viewer already running (`HOST:PORT` or a
    /// `rerun+http://.../proxy` URL; default [`DEFAULT_CONNECT_URL`]).
    Connect(Option<String>),
    /// `save[=PATH]`: write an `.rrd` file (default: [`DEFAULT_RRD`] in the run's output folder).
    Save(Option<PathBuf>),
}

impl FromStr for RerunTarget {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (mode, arg) = match s.split_once('=') {
            Some((m, a)) => (m, Some(a)),
            None => (s, None),
        };
        let arg = arg.filter(|a| !a.is_empty());
        match (mode, arg) {
            ("spawn", None) => Ok(RerunTarget::Spawn),
            ("spawn", Some(_)) => Err("`spawn` takes no argument".into()),
            ("connect", a) => Ok(RerunTarget::Connect(a.map(str::to_string))),
            ("save", a) => Ok(RerunTarget::Save(a.map(PathBuf::from))),
            _ => Err(format!(
                "unknown Rerun mode `{s}`: use spawn, connect[=ADDR] or save[=PATH]"
            )),
        }
    }
}

impl RerunTarget {
    /// The gRPC URL for `connect`.
    pub fn connect_url(addr: Option<&str>) -> String {
        match addr {
            None => DEFAULT_CONNECT_URL.to_string(),
            Some(a) if a.contains("://") => a.to_string(),
            Some(a) => format!("rerun+http://{a}/proxy"),
        }
    }

    /// The file `save` writes for a run whose output folder is `out_dir`. With an explicit
    /// `PATH` and a sweep (`label` non-empty) the label goes into the file name.
    pub fn save_path(path: Option<&Path>, out_dir: &Path, label: &str) -> PathBuf {
        match path {
            None => out_dir.join(DEFAULT_RRD),
            Some(p) if label.is_empty() => p.to_path_buf(),
            Some(p) => {
                let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("rerun");
                let ext = p.extension().and_then(|s| s.to_str()).unwrap_or("rrd");
                p.with_file_name(format!("{stem}-{}.{ext}", label.replace('/', "_")))
            }
        }
    }
}

/// How often the heavy parts are logged.
///
/// With the defaults a 4000-trial run of the neural gas with N = 300 makes an `.rrd` of about
/// 35 MB (measured, see `docs/rerun.md`), about 60 % of it the camera images.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VizConfig {
    /// Log both rendered camera images every this many trials, and at trials 0 and 1
    /// (0: never). Default 100 (two 560 x 480 8-bit images, about 0.5 MB).
    pub image_every: usize,
    /// Log the whole network (reference vectors on both image planes, in 3-D, SOM lattice)
    /// every this many trials, and at trials 0, 1, the last and the scenario's snapshot trials
    /// (0: only those). Default 20.
    pub network_every: usize,
}

impl Default for VizConfig {
    fn default() -> Self {
        VizConfig {
            image_every: 100,
            network_every: 20,
        }
    }
}

/// Why a recording could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum VizError {
    /// `spawn` without a `rerun` executable on `PATH`.
    #[error("{NO_VIEWER}")]
    NoViewer,
    /// The Rerun SDK refused (e.g. a bad address, the viewer did not start, the file could not
    /// be created).
    #[error("rerun: {0}")]
    Rerun(String),
}

/// The `rerun` executable on `PATH`, if any.
pub fn viewer_on_path() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("rerun"))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata()
            .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
            .unwrap_or(false)
    }
    #[cfg(not(unix))]
    {
        p.is_file() || p.with_extension("exe").is_file()
    }
}

/// Whether something accepts TCP connections at the host and port of a `rerun+http://` URL.
fn listening(url: &str) -> bool {
    use std::net::{TcpStream, ToSocketAddrs};
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let hostport = rest.split('/').next().unwrap_or(rest);
    let Ok(addrs) = hostport.to_socket_addrs() else {
        return false;
    };
    addrs
        .into_iter()
        .any(|a| TcpStream::connect_timeout(&a, std::time::Duration::from_secs(2)).is_ok())
}

/// Open a recording named `name` for a run whose output folder is `out_dir` (created for
/// `save` if needed). `label` is the sweep label ("" for a single run).
pub fn open(
    target: &RerunTarget,
    out_dir: &Path,
    name: &str,
    label: &str,
    config: VizConfig,
) -> Result<Viz, VizError> {
    let builder = rerun::RecordingStreamBuilder::new("visuomotor")
        .recording_name(if label.is_empty() {
            name.to_string()
        } else {
            format!("{name} {label}")
        })
        .with_default_blueprint(recorder::blueprint());
    let err = |e: rerun::RecordingStreamError| VizError::Rerun(e.to_string());
    let (rec, file) = match target {
        RerunTarget::Spawn => {
            if viewer_on_path().is_none() {
                return Err(VizError::NoViewer);
            }
            (builder.spawn().map_err(err)?, None)
        }
        RerunTarget::Connect(addr) => {
            // Rerun's gRPC sink waits for a viewer for ever (and so would the end of the run):
            // look for one first.
            let url = RerunTarget::connect_url(addr.as_deref());
            if !listening(&url) {
                return Err(VizError::Rerun(format!(
                    "no Rerun viewer listening at {url}; start one with `rerun` (version {RERUN_VERSION})"
                )));
            }
            (builder.connect_grpc_opts(url).map_err(err)?, None)
        }
        RerunTarget::Save(path) => {
            let file = RerunTarget::save_path(path.as_deref(), out_dir, label);
            if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| {
                    VizError::Rerun(format!("cannot create {}: {e}", dir.display()))
                })?;
            }
            (builder.save(&file).map_err(err)?, Some(file))
        }
    };
    Ok(Viz::new(rec, config, file))
}
