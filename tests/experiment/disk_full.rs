//! A disk that fills up mid-run (issue 26): the run stops with one error that names the file
//! it could not write and exit code 2, its last checkpoint intact, no temporary file left
//! behind; once there is space again, `visuomotor run --resume` goes on and ends with the
//! files of a run on a normal disk. Both when the disk fills while a row of `trials.csv` is
//! appended and while a checkpoint is written.
//!
//! The small disk is a 256 KiB tmpfs the test mounts (and unmounts at its end, on a failure
//! too); the run is filled up by a file of the test's beside it at a chosen trial. The test
//! needs root: without it, it says it is skipped, except under CI (`CI=true`, where the tests
//! run as root), where it fails.

use super::faults::assert_same_files;
use crate::common::{self, bin};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A tmpfs mounted on a folder, unmounted when dropped (at the end of the test, or when it
/// fails).
struct Tmpfs(PathBuf);

impl Tmpfs {
    /// Mount a tmpfs of `size` (`mount`'s syntax: `256k`) on `dir`; None if this machine does
    /// not let the test (it says so on stderr), a failure under CI.
    fn mount(dir: &Path, size: &str, test: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output();
        let why = match o {
            Ok(o) if o.status.success() => return Some(Tmpfs(dir.to_path_buf())),
            Ok(o) => format!(
                "cannot mount a tmpfs (not root?): {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ),
            Err(e) => format!("no `mount` command: {e}"),
        };
        assert_ne!(
            std::env::var("CI").as_deref(),
            Ok("true"),
            "{test}: CI=true but {why}"
        );
        let _ = writeln!(std::io::stderr(), "SKIPPED {test}: {why}");
        None
    }

    /// Make it `size` large (its files stay).
    fn resize(&self, size: &str) {
        let o = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let umount = |lazy: bool| {
            let mut c = Command::new("umount");
            if lazy {
                c.arg("-l");
            }
            c.arg(&self.0).status().is_ok_and(|s| s.success())
        };
        // Lazily if a process of a failed test still holds it.
        if !umount(false) {
            umount(true);
        }
    }
}

/// Rows written to `dir/trials.csv` so far.
fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("trials.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Fill the file system of `path` with the file `path` until it is full, then give back
/// `keep` bytes of it (0: keep it full).
fn fill(path: &Path, keep: u64) {
    let mut f = std::fs::File::create(path).unwrap();
    let chunk = vec![0u8; 16 * 1024];
    while f.write_all(&chunk).is_ok() {}
    let len = f.metadata().unwrap().len();
    f.set_len(len.saturating_sub(keep)).unwrap();
}

/// `visuomotor run SCN --out DIR`, filled up by `fill` once `trials.csv` has more than
/// `after` rows (and no more than `before`): its output.
fn run_filled(scn: &Path, dir: &Path, after: usize, before: usize, fill: impl FnOnce()) -> Output {
    let child = bin()
        .args([
            "run".as_ref(),
            scn.as_os_str(),
            "--out".as_ref(),
            dir.as_os_str(),
            "--quiet".as_ref(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let mut n = rows(dir);
    while n <= after {
        assert!(t0.elapsed() < Duration::from_secs(300), "no progress");
        std::thread::sleep(Duration::from_millis(2));
        n = rows(dir);
    }
    assert!(
        n <= before,
        "the run was at trial {n} when seen, past {before}: the disk filled too late"
    );
    fill();
    child.wait_with_output().unwrap()
}

/// Its one error line (after checking that there is exactly one, no panic, and exit code 2).
fn the_error(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(lines.len(), 1, "{err}");
    lines[0].to_string()
}

/// `visuomotor run --resume DIR`, which must go on to the end.
fn resume(dir: &Path) {
    let o = bin()
        .args(["run".as_ref(), "--resume".as_ref(), dir.as_os_str()])
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The rapier arm, a forearm lengthened at trial 60, snapshots: about 110 KiB of files.
fn scenario(every: usize) -> String {
    format!(
        "name = \"full\"\ntrials = 200\nrig = \"rapier\"\nseed = 13\ncheckpoint_every = {every}\n\
         snapshots = [0, 200]\n[learner]\nunits = 40\n\
         [[events]]\nkind = \"segment\"\nat_trial = 60\nsegment = \"forearm\"\ndelta_mm = 30\n"
    )
}

/// The scenario `text` in `dir`, and the folder of its run on the normal disk.
fn reference(dir: &Path, text: &str) -> (PathBuf, PathBuf) {
    let scn = dir.join("full.toml");
    std::fs::write(&scn, text).unwrap();
    let whole = dir.join("whole");
    let o = bin()
        .args([
            "run".as_ref(),
            scn.as_os_str(),
            "--out".as_ref(),
            whole.as_os_str(),
            "--quiet".as_ref(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (scn, whole)
}

/// The trial of the checkpoint in `dir`.
fn checkpoint_trial(dir: &Path) -> u64 {
    let cp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap())
            .unwrap();
    cp["trial"].as_u64().unwrap()
}

#[test]
fn a_disk_that_fills_during_a_row_stops_the_run_naming_trials_csv_and_resume_goes_on_once_freed() {
    let test = "experiment::disk_full (a row)";
    let dir = common::scratch("visuomotor-full", "row");
    let Some(disk) = Tmpfs::mount(&dir.join("disk"), "256k", test) else {
        return;
    };
    // A checkpoint every 100 trials: filled after the one of trial 100 (by trial 150), the
    // disk has room for the rows in trials.csv's last page (about 40) and no more, before the
    // next checkpoint.
    let (scn, whole) = reference(&dir, &scenario(100));
    let run = disk.0.join("run");
    let filler = disk.0.join("filler");
    let o = run_filled(&scn, &run, 100, 150, || fill(&filler, 0));
    let error = the_error(&o);
    let csv = run.join("trials.csv").display().to_string();
    assert!(
        error.contains(&csv) && error.contains("No space left on device"),
        "{error}"
    );
    eprintln!("{test}: {error}");
    assert_eq!(checkpoint_trial(&run), 100);
    // Space again: the filler deleted.
    std::fs::remove_file(&filler).unwrap();
    resume(&run);
    assert_same_files(&whole, &run);
    drop(disk);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_disk_that_fills_during_a_checkpoint_stops_the_run_naming_it_and_resume_goes_on_once_grown() {
    let test = "experiment::disk_full (a checkpoint)";
    let dir = common::scratch("visuomotor-full", "checkpoint");
    let Some(disk) = Tmpfs::mount(&dir.join("disk"), "256k", test) else {
        return;
    };
    // A checkpoint every 10 trials (about 30 KiB each); filled after that of trial 40 but for
    // half a checkpoint (by trial 48): room for the rows up to trial 50 (about 1 KiB), not for
    // the checkpoint of trial 50 beside that of trial 40.
    let (scn, whole) = reference(&dir, &scenario(10));
    let run = disk.0.join("run");
    let filler = disk.0.join("filler");
    let o = run_filled(&scn, &run, 40, 48, || {
        let half = std::fs::metadata(run.join("checkpoint.json"))
            .unwrap()
            .len()
            / 2;
        fill(&filler, half)
    });
    let error = the_error(&o);
    let cp = run.join("checkpoint.json").display().to_string();
    assert!(
        error.contains(&cp) && error.contains("No space left on device"),
        "{error}"
    );
    eprintln!("{test}: {error}");
    assert_eq!(checkpoint_trial(&run), 40, "the last checkpoint is intact");
    assert!(
        !run.join("checkpoint.json.tmp").exists(),
        "the temporary file of the failed write is removed"
    );
    // Space again: the disk made larger, the filler kept.
    disk.resize("2m");
    resume(&run);
    assert_same_files(&whole, &run);
    drop(disk);
    let _ = std::fs::remove_dir_all(dir);
}
