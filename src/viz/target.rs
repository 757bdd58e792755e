//! Where the Rerun data goes: the `--rerun spawn | connect[=ADDR] | save[=PATH]` option.

use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The file name of a saved recording in the run's output folder (`--rerun save`).
pub const DEFAULT_RRD: &str = "rerun.rrd";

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

/// Why a `--rerun` value is not a mode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RerunTargetError {
    /// `spawn=...`: spawn takes no argument.
    #[error("`spawn` takes no argument")]
    SpawnArgument,
    /// Neither `spawn`, `connect` nor `save`.
    #[error("unknown Rerun mode `{0}`: use spawn, connect[=ADDR] or save[=PATH]")]
    UnknownMode(String),
}

impl FromStr for RerunTarget {
    type Err = RerunTargetError;
    fn from_str(s: &str) -> Result<Self, RerunTargetError> {
        let (mode, arg) = match s.split_once('=') {
            Some((m, a)) => (m, Some(a)),
            None => (s, None),
        };
        let arg = arg.filter(|a| !a.is_empty());
        match (mode, arg) {
            ("spawn", None) => Ok(RerunTarget::Spawn),
            ("spawn", Some(_)) => Err(RerunTargetError::SpawnArgument),
            ("connect", a) => Ok(RerunTarget::Connect(a.map(str::to_string))),
            ("save", a) => Ok(RerunTarget::Save(a.map(PathBuf::from))),
            _ => Err(RerunTargetError::UnknownMode(s.to_string())),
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
