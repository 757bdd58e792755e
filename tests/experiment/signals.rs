//! Signals that stop a run, as the command sees them (issue 26): a point of a sweep stopped
//! during its oracle pass is interrupted (its `point.json`, the exit status), `collect` refuses
//! it by name, and `--resume` finishes it. (Two SIGTERMs during a hardware-rig trial:
//! tests/hardware/signals.rs; the batch script's requeue: tests/experiment/slurm.rs.)

use crate::common::{self, bin};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    common::scratch("visuomotor-signals", name)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Rows of `file` so far (less its header).
fn rows(file: &Path) -> usize {
    std::fs::read_to_string(file).map_or(0, |t| t.lines().count().saturating_sub(1))
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// Two seeds of a kinematic run with its oracle pass, slow enough (300 units, 3 fine moves:
/// about 10 ms a trial) for a signal to land inside the oracle pass.
const ORACLE_SWEEP: &str = "name = \"oracle-sweep\"\ntrials = 3000\nrig = \"kinematic\"\n\
    oracle = true\nfine_moves = 3\ncheckpoint_every = 100\n\
    [learner]\nunits = 300\n[sweep]\nseeds = [1, 2]\n";

/// `visuomotor ARGS... --quiet`, waited for.
fn vm(args: &[&std::ffi::OsStr]) -> Output {
    bin().args(args).arg("--quiet").output().unwrap()
}

#[test]
fn a_point_stopped_in_its_oracle_pass_is_interrupted_refused_by_collect_and_resumed() {
    let dir = tmp("oracle-pass");
    let p = dir.join("sweep.toml");
    std::fs::write(&p, ORACLE_SWEEP).unwrap();
    let out = dir.join("o");
    let label = "seed=1";
    // Point 0, as a Slurm task runs it; SIGTERM once its oracle pass has written 500 rows.
    let mut child = bin()
        .arg("run")
        .arg(&p)
        .args(["--point", "0", "--out"])
        .arg(&out)
        .arg("--quiet")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let oracle_rows = out.join(label).join("oracle").join("trials.csv");
    let t0 = Instant::now();
    let mut sent = false;
    while child.try_wait().unwrap().is_none() {
        if rows(&oracle_rows) > 500 {
            let k = Command::new("kill")
                .args(["-TERM", &child.id().to_string()])
                .status()
                .unwrap();
            assert!(k.success());
            sent = true;
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(300), "no progress");
        std::thread::sleep(Duration::from_millis(5));
    }
    let o = child.wait_with_output().unwrap();
    assert!(sent, "the point ended before its oracle pass had 500 rows");
    let stopped_at = rows(&oracle_rows);
    assert!(stopped_at < 3000, "the oracle pass ran to its end");
    assert_eq!(rows(&out.join(label).join("trials.csv")), 3000);
    let point = json(&out.join(label).join("point.json"));
    assert_eq!(
        point["status"], "interrupted",
        "point.json of a point stopped after {stopped_at} oracle trials: {point}"
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "an interrupted oracle pass is an interrupted run: {}",
        text(&o)
    );
    assert_eq!(
        json(&out.join(label).join("oracle").join("summary.json"))["interrupted"],
        true
    );
    // Point 1 runs to its end; collect refuses point 0 by name, file and field.
    let o = vm(&[
        "run".as_ref(),
        p.as_os_str(),
        "--point".as_ref(),
        "1".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = bin().arg("collect").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "collect: {}", text(&o));
    let line = err
        .lines()
        .find(|l| l.starts_with("point 0 (seed=1): "))
        .unwrap_or_else(|| panic!("collect does not name point 0: {err}"));
    assert!(
        line.contains("seed=1/oracle/summary.json")
            && line.contains("\"interrupted\": true")
            && line.contains(&format!("{stopped_at} of 3000 oracle trials")),
        "{line}"
    );
    assert!(!err.contains("point 1 "), "{err}");
    // The partial oracle pass gives no number to sweep.csv.
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let row0 = csv.lines().find(|l| l.starts_with("seed=1,")).unwrap();
    assert!(
        row0.ends_with(','),
        "no oracle figure of a partial pass: {row0}"
    );
    // Resumed (the sweep's folder): the oracle pass goes on from its checkpoint, and collect
    // then gives the sweep.csv of an uninterrupted local sweep.
    let o = vm(&["run".as_ref(), "--resume".as_ref(), out.as_os_str()]);
    assert!(o.status.success(), "--resume: {}", text(&o));
    assert!(
        text(&o).contains("its oracle pass went on from trial"),
        "{}",
        text(&o)
    );
    assert_eq!(json(&out.join(label).join("point.json"))["status"], "done");
    let o = bin().arg("collect").arg(&out).output().unwrap();
    assert!(o.status.success(), "collect after --resume: {}", text(&o));
    let local = dir.join("local");
    let o = vm(&[
        "run".as_ref(),
        p.as_os_str(),
        "--out".as_ref(),
        local.as_os_str(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(out.join("sweep.csv")).unwrap(),
        std::fs::read_to_string(local.join("sweep.csv")).unwrap()
    );
    for f in [
        "trials.csv",
        "learner_state.json",
        "point.json",
        "oracle/trials.csv",
    ] {
        assert!(
            std::fs::read(out.join(label).join(f)).unwrap()
                == std::fs::read(local.join(label).join(f)).unwrap(),
            "{label}/{f}"
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}
