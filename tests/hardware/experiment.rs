//! A short learning experiment through the hardware backend, against the controller emulator
//! in a separate process on loopback, gives the same error curve as the direct rapier rig on
//! the same seed.
//!
//! Tolerance: the two paths settle to within 1e-4 rad of each target but not to the same
//! 1e-4 rad (encoder quantisation of the protocol: up to 5.9e-5 rad; settling of two servo loops
//! that run the same physics), so the lamp ends up to ~0.15 mm apart. That flips an occasional
//! 0.5-pixel detector step and the two learners then see slightly different data; over 12
//! trials the per-trial errors stay within 15% + 0.5 mm of each other, and every trial has the
//! same outcome.

use super::support::EmulatorProcess;
use crate::common::{self, run, scenario_at};
use std::path::PathBuf;
use visuomotor::report::Trials;

fn tmp(name: &str) -> PathBuf {
    common::fresh_path("visuomotor-hwexp", name)
}

#[test]
fn learning_through_the_emulator_matches_the_direct_rapier_rig() {
    let _realtime = super::support::realtime();
    let mut emu = EmulatorProcess::spawn(300);
    let addr = emu.addr;

    let base = "seed = 21\ntrials = 12\nfine_moves = 1\nreturn_to_rest = false\n";
    let hw = scenario_at(
        &format!("{base}rig = \"hardware\"\n[hardware]\ncontroller = \"{addr}\"\n"),
        "hw.toml",
    );
    let sim = scenario_at(&format!("{base}rig = \"rapier\"\n"), "sim.toml");
    let (a, b) = (tmp("hw"), tmp("sim"));
    let sh = run(&hw, &a);
    let ss = run(&sim, &b);
    let _ = emu.child.kill();
    let _ = emu.child.wait();
    assert_eq!(sh.trials_done, 12);
    let (th, ts) = (
        Trials::read(&a.join("trials.csv")).unwrap(),
        Trials::read(&b.join("trials.csv")).unwrap(),
    );
    let mut worst: f64 = 0.0;
    for (h, s) in th.rows.iter().zip(&ts.rows) {
        assert_eq!(h.status, s.status, "trial {}", h.trial);
        for (x, y) in [(h.coarse, s.coarse), (h.fine[0], s.fine[0])] {
            if let (Some(x), Some(y)) = (x, y) {
                let d = (x - y).abs();
                worst = worst.max(d / (0.5 + 0.15 * y));
                assert!(
                    d <= 0.5 + 0.15 * y,
                    "trial {}: hardware {x:.3} mm, rapier {y:.3} mm",
                    h.trial
                );
            }
        }
    }
    eprintln!(
        "worst difference: {worst:.2} of the tolerance; hardware final {:?}, rapier {:?}",
        sh.final_error_mm, ss.final_error_mm
    );
}

/// `visuomotor run --dry-run` with rig = "hardware" connects, checks the rest pose and the
/// targets, and moves nothing: the emulator's report shows no setpoint applied and a setpoint
/// that never left its start.
#[test]
fn dry_run_moves_nothing() {
    let _realtime = super::support::realtime();
    use std::io::BufRead;
    let mut emu = EmulatorProcess::spawn(60);
    let dir = common::scratch("visuomotor-hwexp", "dry");
    let scn = dir.join("hw.toml");
    std::fs::write(
        &scn,
        format!(
            "seed = 3\ntrials = 40\nrig = \"hardware\"\n[hardware]\ncontroller = \"{}\"\nspeed_scale = 0.25\n",
            emu.addr
        ),
    )
    .unwrap();
    let out = common::bin()
        .args(["run", scn.to_str().unwrap(), "--dry-run", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("set-target poses of 40 trials"), "{stdout}");
    assert!(!dir.join("out").exists(), "a dry run wrote results");
    // The emulator ends after the dry run's bye (--once) and reports.
    let mut report = String::new();
    emu.stdout.read_line(&mut report).unwrap();
    let v: serde_json::Value = serde_json::from_str(&report).unwrap();
    let s = &v["status"];
    assert_eq!(s["setpoints_applied"], 0, "{report}");
    assert_eq!(s["max_setpoint_travel"], 0.0, "{report}");
    assert_eq!(s["sessions"], 1, "the dry run did not connect: {report}");
}

/// The dry run finds what the real run would trip on: targets beyond the controller's (narrower)
/// limits are problems, and the command fails; a simulated rig is refused.
#[test]
fn dry_run_reports_targets_beyond_the_controllers_limits() {
    let _realtime = super::support::realtime();
    use std::io::BufRead;
    let dir = common::scratch("visuomotor-hwexp", "dry-limits");
    let emu_cfg = dir.join("emu.toml");
    // Joint 1 limited to +-0.3 rad: the sampler draws targets in +-1 rad.
    let u = visuomotor::robot::ArmModel::puma562()
        .unwrap()
        .joint_limits();
    std::fs::write(
        &emu_cfg,
        format!(
            "joint_limits = [[-0.3, 0.3], [{}, {}], [{}, {}]]\n",
            u[1].0, u[1].1, u[2].0, u[2].1
        ),
    )
    .unwrap();
    let mut child = common::bin()
        .args([
            "emulate-controller",
            "--listen",
            "127.0.0.1:0",
            "--tick-ms",
            "8",
            "--once",
        ])
        .args(["--max-seconds", "60", "--config"])
        .arg(&emu_cfg)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line.trim().strip_prefix("listening ").unwrap().to_string();
    let scn = dir.join("hw.toml");
    std::fs::write(
        &scn,
        format!("seed = 3\ntrials = 20\nrig = \"hardware\"\n[hardware]\ncontroller = \"{addr}\"\n"),
    )
    .unwrap();
    let out = common::bin()
        .args(["run", scn.to_str().unwrap(), "--dry-run"])
        .output()
        .unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{stdout}");
    assert!(
        stdout.contains("outside the controller's limit of joint 1"),
        "{stdout}"
    );
    let sim = dir.join("sim.toml");
    std::fs::write(&sim, "trials = 2\nrig = \"rapier\"\n").unwrap();
    let out = common::bin()
        .args(["run", sim.to_str().unwrap(), "--dry-run"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--dry-run is for rig = \"hardware\""));
}
