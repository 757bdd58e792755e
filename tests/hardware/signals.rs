//! Signals during a hardware-rig run through the controller emulator, where a trial lasts
//! about 1.4 s: a second SIGTERM that arrives before the current trial has ended (what a
//! plain `scancel` does on Slurm: SIGTERM from Slurm to every process of the job, and again
//! from the batch script's trap) must do nothing more than the first. The run finishes its
//! trial, writes its checkpoint and exits with 2, and `--resume` goes on from it.

use super::support::EmulatorProcess;
use crate::common::{bin, fresh_path};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The emulator as a separate process that serves one session after the other (not `--once`),
/// so that the interrupted run and its resumption can both connect to the same address (the
/// one in the scenario the checkpoint holds).
fn serving(max_seconds: u32) -> EmulatorProcess {
    EmulatorProcess::spawn_with(max_seconds, false)
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Rows of `dir/trials.csv` so far.
fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("trials.csv"))
        .map_or(0, |t| t.lines().count().saturating_sub(1))
}

fn kill(signal: &str, pid: u32) {
    let k = Command::new("kill")
        .args([signal, &pid.to_string()])
        .status()
        .unwrap();
    assert!(k.success(), "kill {signal} {pid}");
}

#[test]
fn two_sigterms_during_a_hardware_trial_checkpoint_and_the_run_resumes() {
    let _realtime = super::support::realtime();
    let emu = serving(300);
    let dir = fresh_path("visuomotor-hwsig", "two-terms");
    std::fs::create_dir_all(&dir).unwrap();
    let scn = dir.join("hw.toml");
    std::fs::write(
        &scn,
        format!(
            "seed = 3\ntrials = 8\nrig = \"hardware\"\n[hardware]\ncontroller = \"{}\"\n",
            emu.addr
        ),
    )
    .unwrap();
    let out = dir.join("o");
    let child = bin()
        .arg("run")
        .arg(&scn)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while rows(&out) < 2 {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "the hardware run wrote no rows"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // Two SIGTERMs 0.3 s apart, both inside trial 3 (a trial lasts about 1.4 s here).
    kill("-TERM", child.id());
    std::thread::sleep(Duration::from_millis(300));
    kill("-TERM", child.id());
    let o = child.wait_with_output().unwrap();
    let done = rows(&out);
    eprintln!(
        "two SIGTERMs after {done} trials: exit {:?} in {:.1} s",
        o.status.code(),
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "two SIGTERMs: the interrupted run's exit status, not a quit at once: {}",
        text(&o)
    );
    assert!(
        out.join("checkpoint.json").exists(),
        "two SIGTERMs left no checkpoint: {}",
        text(&o)
    );
    let cp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("checkpoint.json")).unwrap())
            .unwrap();
    assert_eq!(cp["trial"].as_u64(), Some(done as u64), "{cp}");
    assert!((2..8).contains(&done), "stopped after {done} trials");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true);
    // The message of the first signal, once; the second is only acknowledged.
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.matches("finishing the current trial and writing the files")
            .count(),
        1,
        "{err}"
    );
    assert!(err.contains("SIGTERM again"), "{err}");
    // Resumed on the same controller, the run ends with all its trials.
    let o = bin()
        .arg("run")
        .arg("--resume")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "--resume: {}", text(&o));
    assert!(
        text(&o).contains(&format!("resuming from trial {}", done + 1)),
        "{}",
        text(&o)
    );
    assert_eq!(rows(&out), 8);
    let trials: Vec<usize> = std::fs::read_to_string(out.join("trials.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(trials, (1..=8).collect::<Vec<_>>());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], false);
    assert_eq!(summary["trials_done"].as_u64(), Some(8));
    let _ = std::fs::remove_dir_all(&dir);
}
