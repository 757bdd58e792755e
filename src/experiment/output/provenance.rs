//! `provenance.json`: which build, command and machine made a run folder, so that a folder
//! copied elsewhere can be traced once the formats have changed; and the schema versions of the
//! files a run writes.

use serde::{Deserialize, Serialize};

/// Schema version of `trials.csv` (its `schema_version` column). 2: the `learning_step` and
/// `executed` columns; files without the column are version 1.
pub const TRIALS_SCHEMA_VERSION: u32 = 2;

/// Schema version of `summary.json`. 2: `learning_steps`, `executed`, and the robust recovery
/// figures in `events`; files without the field are version 1.
pub const SUMMARY_SCHEMA_VERSION: u32 = 2;

/// Schema version of `provenance.json`.
pub const PROVENANCE_SCHEMA_VERSION: u32 = 1;

/// Schema version of `checkpoint.json` (`experiment::Checkpoint`), which this build writes; it
/// reads this one and version 1 (2: every float a plain JSON number, 1: bit patterns; see
/// `experiment/run/checkpoint.rs`). Here with the other files' versions, which
/// `provenance.json` lists.
pub const CHECKPOINT_SCHEMA_VERSION: u32 = 2;

/// `provenance.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub schema_version: u32,
    /// The crate's version (Cargo.toml).
    pub crate_version: String,
    /// The git commit the binary was built from ("unknown" outside a repository).
    pub git_commit: String,
    /// Whether the built tree had uncommitted changes to tracked files ("unknown" without git).
    pub git_dirty: String,
    /// The cargo profile of the build (`release`, `debug`).
    pub build_profile: String,
    /// The crate's cargo features enabled in the build (none are defined today).
    pub features: Vec<String>,
    /// The process's command line, as given.
    pub command_line: Vec<String>,
    /// The working directory the command ran in.
    pub working_directory: String,
    /// Cores of the host (`available_parallelism`).
    pub host_cores: usize,
    /// The operating system and architecture.
    pub host: String,
    /// UTC, RFC 3339, when the run started.
    pub started_utc: String,
    /// UTC, RFC 3339, when it ended (None while it runs, or if it was killed).
    pub finished_utc: Option<String>,
    /// The schema version of each file the run writes.
    pub schemas: std::collections::BTreeMap<String, u32>,
    /// Each time the run was resumed from its checkpoint (`visuomotor run --resume`, or a
    /// requeued Slurm task): when, by which command, from which trial. Absent if never.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub resumed: Vec<Resumption>,
}

/// One resumption of a run, in `provenance.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resumption {
    /// UTC, RFC 3339, when it was resumed.
    pub utc: String,
    /// The trials done at the checkpoint it went on from.
    pub from_trial: usize,
    /// The command line of the process that resumed it.
    pub command_line: Vec<String>,
    /// The git commit of that build.
    pub git_commit: String,
}

/// Now, UTC, RFC 3339 with seconds.
pub fn utc_now() -> String {
    chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true)
}

impl Provenance {
    /// The provenance of a run starting now in this process.
    pub fn start() -> Self {
        let schemas = [
            ("trials.csv", TRIALS_SCHEMA_VERSION),
            ("summary.json", SUMMARY_SCHEMA_VERSION),
            ("learner_state.json", crate::learn::STATE_FORMAT_VERSION),
            ("provenance.json", PROVENANCE_SCHEMA_VERSION),
            ("checkpoint.json", CHECKPOINT_SCHEMA_VERSION),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        Provenance {
            schema_version: PROVENANCE_SCHEMA_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            git_commit: env!("VISUOMOTOR_GIT_COMMIT").into(),
            git_dirty: env!("VISUOMOTOR_GIT_DIRTY").into(),
            build_profile: env!("VISUOMOTOR_BUILD_PROFILE").into(),
            features: Vec::new(),
            command_line: std::env::args().collect(),
            working_directory: std::env::current_dir()
                .map(|d| d.display().to_string())
                .unwrap_or_default(),
            host_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            host: format!("{}-{}", std::env::consts::OS, std::env::consts::ARCH),
            started_utc: utc_now(),
            finished_utc: None,
            schemas,
            resumed: Vec::new(),
        }
    }

    /// The provenance of a run resumed now from its checkpoint at `from_trial`: the one it
    /// had (`old`, if it could be read; else this process's) with this resumption added.
    pub fn resume(old: Option<Provenance>, from_trial: usize) -> Self {
        let now = Provenance::start();
        let mut p = old.unwrap_or_else(|| now.clone());
        p.finished_utc = None;
        p.resumed.push(Resumption {
            utc: now.started_utc,
            from_trial,
            command_line: now.command_line,
            git_commit: now.git_commit,
        });
        p
    }
}
