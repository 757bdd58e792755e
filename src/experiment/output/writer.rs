//! The files of one run, written as it goes.

use super::averages::Averages;
use super::fault::{self, When};
use super::provenance::{Provenance, SUMMARY_SCHEMA_VERSION, TRIALS_SCHEMA_VERSION};
use super::record::{TrialRecord, move_key, move_keys};
use super::summary::{RunSummary, recovery};
use crate::experiment::error::ExperimentError;
use crate::learn::Learner;
use crate::scenario::{ResolvedScenario, Scenario};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The saved state of a policy that is not one of this crate's learners (see
/// [`ResultsWriter::policy_state`]).
pub const POLICY_STATE_FILE: &str = "policy_state.json";

/// The `schema_version` of `policy_state.json`.
pub const POLICY_STATE_SCHEMA_VERSION: u32 = 1;

/// Writes the result files of one run.
pub struct ResultsWriter {
    dir: PathBuf,
    csv: File,
    /// `dir/trials.csv`.
    csv_path: PathBuf,
    fine_moves: usize,
    scenario: String,
    seed: u64,
    rig: String,
    trials_planned: usize,
    events: Vec<(usize, String, bool)>,
    trials_done: usize,
    pub interrupted: bool,
    provenance: Provenance,
    /// Bytes of `trials.csv` written so far (a checkpoint records it; a resumed run cuts the
    /// file back to it).
    csv_len: u64,
}

/// The error of an io operation on `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `bytes` to `path` atomically and durably: a temporary file beside it
/// (`<name>.tmp`) written and synced (`fdatasync`), renamed over `path`, then the folder
/// synced (`fsync` of the directory), so that after a crash or a power loss `path` holds either
/// its old bytes or all of the new ones, and a rename that returned stays done. On an error
/// the temporary file is removed (it would hold space on a full disk) and `path` is as it was.
/// Every file replaced whole goes through here (`checkpoint.json`, `summary.json`,
/// `learner_state.json`, `provenance.json`, `point.json`, a resume's cut-back of the
/// as-you-go files, ...); the test-only kill hook ([`super::fault`]) sits just before and just
/// after the rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    let tmp = path.with_file_name(name);
    let written = File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_data()
    });
    let renamed = written
        .and_then(|()| fault::at(When::BeforeRename, path))
        .and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = renamed {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    fault::at(When::AfterRename, path)?;
    sync_folder_of(path)
}

/// Sync the folder that holds `path` (its entries: a file created or renamed there stays).
pub fn sync_folder_of(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => sync_folder(dir),
        _ => sync_folder(Path::new(".")),
    }
}

/// Sync the folder `dir` itself (`fsync` of the directory: its entries reach the disk).
pub fn sync_folder(dir: &Path) -> std::io::Result<()> {
    File::open(dir)?.sync_all()
}

/// Write `value` as pretty JSON to `path`, atomically.
fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), ExperimentError> {
    let json = serde_json::to_string_pretty(value).map_err(|source| ExperimentError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, json.as_bytes()).map_err(io_error(path))
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| format!("{v:.4}")).unwrap_or_default()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

impl ResultsWriter {
    /// Create the folder and start `trials.csv`; write `scenario.toml`.
    pub fn create(dir: &Path, scn: &ResolvedScenario) -> Result<Self, ExperimentError> {
        // The folder, and its entry in its parent, made to last.
        std::fs::create_dir_all(dir)
            .and_then(|()| sync_folder_of(dir))
            .map_err(|source| ExperimentError::OutputFolder {
                path: dir.to_path_buf(),
                source,
            })?;
        let provenance = Provenance::start();
        let prov_path = dir.join("provenance.json");
        write_json(&prov_path, &provenance)?;
        let scenario_toml = dir.join("scenario.toml");
        write_atomic(&scenario_toml, scn.to_toml().as_bytes()).map_err(io_error(&scenario_toml))?;
        let csv_path = dir.join("trials.csv");
        let mut csv = File::create(&csv_path).map_err(io_error(&csv_path))?;
        let mut header = String::from("trial,status");
        for m in move_keys(scn.fine_moves) {
            header += &format!(",{m}_mm");
        }
        header += ",target_x_m,target_y_m,target_z_m,u1,u2,u3,u4,dv_px,jacobian_skipped,note,detail,\
             learning_step,executed,schema_version\n";
        csv.write_all(header.as_bytes())
            .and_then(|()| csv.flush())
            .map_err(io_error(&csv_path))?;
        Ok(Self::with(dir, csv, scn, provenance, header.len() as u64))
    }

    /// The writer of a run resumed from its checkpoint: the files written as the run goes
    /// (`as_you_go`: name and length at the checkpoint) cut back to those lengths, each
    /// atomically (the kept bytes into a temporary file, renamed), `trials.csv` then appended
    /// to; the events and trials done of the checkpoint; the resumption in `provenance.json`.
    pub fn resume(
        dir: &Path,
        scn: &Scenario,
        as_you_go: &BTreeMap<String, u64>,
        events: Vec<(usize, String, bool)>,
        trials_done: usize,
    ) -> Result<Self, ExperimentError> {
        for (name, len) in as_you_go {
            let path = dir.join(name);
            let bytes = std::fs::read(&path).map_err(io_error(&path))?;
            let Some(kept) = bytes.get(..*len as usize) else {
                return Err(ExperimentError::Checkpoint {
                    path: path.clone(),
                    problem: format!(
                        "has {} bytes, fewer than the {len} it had at the checkpoint (trial {trials_done})",
                        bytes.len()
                    ),
                });
            };
            write_atomic(&path, kept).map_err(io_error(&path))?;
        }
        let prov_path = dir.join("provenance.json");
        let old = std::fs::read_to_string(&prov_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        let provenance = Provenance::resume(old, trials_done);
        write_json(&prov_path, &provenance)?;
        let csv_path = dir.join("trials.csv");
        let csv = std::fs::OpenOptions::new()
            .append(true)
            .open(&csv_path)
            .map_err(io_error(&csv_path))?;
        let csv_len = as_you_go.get("trials.csv").copied().unwrap_or(0);
        let mut w = Self::with(dir, csv, scn, provenance, csv_len);
        w.events = events;
        w.trials_done = trials_done;
        Ok(w)
    }

    /// The files written as the run goes that this writer writes, and their lengths now (for
    /// a checkpoint; the run adds `eval.csv`, which the evaluation writes).
    pub fn as_you_go(&self) -> BTreeMap<String, u64> {
        BTreeMap::from([("trials.csv".to_string(), self.csv_len)])
    }

    /// Sync `trials.csv` (`fdatasync`): the bytes [`ResultsWriter::as_you_go`] names are on
    /// the disk. Called before each checkpoint, which names that length.
    pub fn sync(&self) -> Result<(), ExperimentError> {
        self.csv.sync_data().map_err(io_error(&self.csv_path))
    }

    /// The events recorded so far: (trial, what, whether a geometry event).
    pub fn events(&self) -> &[(usize, String, bool)] {
        &self.events
    }

    fn with(dir: &Path, csv: File, scn: &Scenario, provenance: Provenance, csv_len: u64) -> Self {
        let rig = format!("{:?}", scn.rig).to_lowercase();
        ResultsWriter {
            dir: dir.to_path_buf(),
            csv,
            csv_path: dir.join("trials.csv"),
            fine_moves: scn.fine_moves,
            scenario: scn.name.clone(),
            seed: scn.seed,
            rig,
            trials_planned: scn.trials,
            events: Vec::new(),
            trials_done: 0,
            interrupted: false,
            provenance,
            csv_len,
        }
    }

    /// The trials written so far (the last one's number).
    pub fn trials_done(&self) -> usize {
        self.trials_done
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Record an event (geometry events get a recovery figure).
    pub fn event(&mut self, trial: usize, what: &str, geometry: bool) {
        self.events.push((trial, what.to_string(), geometry));
    }

    /// Append one trial's row (one write of a whole line, then flush; synced by [`Self::sync`]
    /// before the next checkpoint).
    pub fn trial(&mut self, rec: &TrialRecord, _avg: &Averages) -> Result<(), ExperimentError> {
        let mut row = format!(
            "{},{},{}",
            rec.trial,
            csv_field(&rec.status.to_string()),
            opt(rec.coarse_mm)
        );
        for n in 0..self.fine_moves {
            row += &format!(",{}", opt(rec.fine_mm.get(n).copied().flatten()));
        }
        match rec.target {
            Some(p) => row += &format!(",{:.6},{:.6},{:.6}", p.x, p.y, p.z),
            None => row += ",,,",
        }
        match rec.u_target {
            Some(u) => row += &format!(",{},{},{},{}", u[0], u[1], u[2], u[3]),
            None => row += ",,,,",
        }
        row += &format!(
            ",{},{},{},{},{},{},{TRIALS_SCHEMA_VERSION}\n",
            opt(rec.dv_px),
            rec.jacobian_skipped as u8,
            csv_field(rec.note.as_deref().unwrap_or("")),
            csv_field(&rec.detail),
            rec.learning_step,
            rec.executed.as_str()
        );
        fault::at(When::BeforeAppend, &self.csv_path)
            .and_then(|()| self.csv.write_all(row.as_bytes()))
            .and_then(|()| self.csv.flush())
            .and_then(|()| fault::at(When::AfterAppend, &self.csv_path))
            .map_err(io_error(&self.csv_path))?;
        self.csv_len += row.len() as u64;
        self.trials_done = rec.trial;
        Ok(())
    }

    /// Save the reference vectors after trial `t` (Fig. 6): `network/t<t>.csv` with w1..w4,
    /// and for the SOM `network/edges.csv`.
    pub fn snapshot(&mut self, t: usize, net: &dyn Learner) -> Result<(), ExperimentError> {
        let dir = self.dir.join("network");
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        let mut s = String::from("unit,w1,w2,w3,w4\n");
        for (i, w) in net.reference_vectors().iter().enumerate() {
            s += &format!("{i},{},{},{},{}\n", w[0], w[1], w[2], w[3]);
        }
        let file = dir.join(format!("t{t:05}.csv"));
        write_atomic(&file, s.as_bytes()).map_err(io_error(&file))?;
        if let Some(edges) = net.lattice_edges() {
            let mut e = String::from("a,b\n");
            for (a, b) in edges {
                e += &format!("{a},{b}\n");
            }
            let file = dir.join("edges.csv");
            write_atomic(&file, e.as_bytes()).map_err(io_error(&file))?;
        }
        Ok(())
    }

    /// Save the learner's whole state (`learner_state.json`, the learn module's versioned format).
    /// A state with a non-finite value (a learner that broke its contract) is an error naming
    /// the value: JSON has no number for it.
    pub fn learner_state(&mut self, net: &dyn Learner) -> Result<(), ExperimentError> {
        let file = self.dir.join("learner_state.json");
        let json_error = |source| ExperimentError::Json {
            path: file.clone(),
            source,
        };
        let state = net.save_state();
        if let Some((at, x)) = state.non_finite() {
            return Err(json_error(
                <serde_json::Error as serde::ser::Error>::custom(format!(
                    "{at} = {x} is not finite, and JSON numbers are"
                )),
            ));
        }
        let json = serde_json::to_vec(&state).map_err(json_error)?;
        write_atomic(&file, &json).map_err(io_error(&file))
    }

    /// `policy_state.json`: the saved state of a policy that is not one of this crate's
    /// learners, `{"schema_version": 1, "policy": <its name>, "state": <its JSON>}`.
    pub fn policy_state(
        &mut self,
        name: &str,
        state: &serde_json::Value,
    ) -> Result<(), ExperimentError> {
        let file = self.dir.join(POLICY_STATE_FILE);
        let doc = serde_json::json!({
            "schema_version": POLICY_STATE_SCHEMA_VERSION,
            "policy": name,
            "state": state,
        });
        let json = serde_json::to_vec(&doc).map_err(|source| ExperimentError::Json {
            path: file.clone(),
            source,
        })?;
        write_atomic(&file, &json).map_err(io_error(&file))
    }

    /// The run ended (finished or interrupted): its end time into `provenance.json`.
    pub fn finish_provenance(&mut self) -> Result<(), ExperimentError> {
        self.provenance.finished_utc = Some(super::utc_now());
        write_json(&self.dir.join("provenance.json"), &self.provenance)
    }

    /// Rewrite `summary.json` atomically from the averages so far.
    pub fn summary(
        &mut self,
        avg: &Averages,
        arm_time_s: f64,
        wall_time_s: f64,
    ) -> Result<RunSummary, ExperimentError> {
        let final_error_mm: BTreeMap<String, Option<f64>> = std::iter::once(avg.coarse)
            .chain(avg.fine.iter().copied())
            .enumerate()
            .map(|(m, e)| (move_key(m), e))
            .collect();
        let events = self
            .events
            .iter()
            .filter(|e| e.2)
            .map(|(t, what, _)| recovery(&avg.fine1_history, &avg.step_errors, *t, what))
            .collect();
        let s = RunSummary {
            schema_version: SUMMARY_SCHEMA_VERSION,
            scenario: self.scenario.clone(),
            seed: self.seed,
            rig: self.rig.clone(),
            trials_planned: self.trials_planned,
            trials_done: self.trials_done,
            interrupted: self.interrupted,
            final_error_mm,
            ok_trials: avg.ok,
            learning_steps: avg.learning_steps,
            failed: avg.failed.clone(),
            executed: avg.executed.clone(),
            events,
            arm_time_s,
            wall_time_s,
        };
        let file = self.dir.join("summary.json");
        let json = serde_json::to_string_pretty(&s).map_err(|source| ExperimentError::Json {
            path: file.clone(),
            source,
        })?;
        write_atomic(&file, json.as_bytes()).map_err(io_error(&file))?;
        Ok(s)
    }
}
