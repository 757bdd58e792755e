//! `visuomotor run SCENARIO --dry-run` for `rig = "hardware"`: connect to the controller, check
//! the rest pose and every planned set-target pose against the safety zones and the
//! controller's limits, and move nothing (the control task only holds). For a first run on a
//! real arm (docs/protocol.md, "First run on a real arm").

use anyhow::{Context, Result, bail};
use std::path::Path;
use visuomotor::experiment::{Stream, stream_seed};
use visuomotor::hardware::{ControllerInfo, HardwareRig};
use visuomotor::rig::Rig;
use visuomotor::robot::{ArmModel, Joints, rest_pose};
use visuomotor::safety::{SafetyChecker, TargetSampler};
use visuomotor::scenario::{RigKind, Scenario};

/// Redraws allowed per trial (as the experiment's set-target mode allows).
const REDRAWS: usize = 1000;

/// Whether `q` is inside the controller's announced joint limits; the first joint outside.
fn outside_controller(info: &ControllerInfo, q: &Joints) -> Option<usize> {
    (0..3).find(|&k| !(q[k] >= info.joint_limits[k].0 && q[k] <= info.joint_limits[k].1))
}

fn deg(q: &Joints) -> String {
    format!(
        "({:.2}, {:.2}, {:.2}) deg",
        q[0].to_degrees(),
        q[1].to_degrees(),
        q[2].to_degrees()
    )
}

/// The dry run of every run of the scenario (each point of a sweep).
pub fn run(scn: &Scenario, path: &Path) -> Result<()> {
    let runs = scn.expand(path)?;
    let mut problems = 0;
    for (label, run) in &runs {
        let label = if label.is_empty() { &run.name } else { label };
        problems += dry_run_one(label, run)?;
    }
    if problems > 0 {
        bail!("dry run: {problems} problem(s); nothing was moved");
    }
    eprintln!("dry run passed; nothing was moved");
    Ok(())
}

/// One run: connect, check, say bye. Returns the number of problems found.
fn dry_run_one(label: &str, scn: &Scenario) -> Result<usize> {
    if scn.rig != RigKind::Hardware {
        bail!(
            "--dry-run is for rig = \"hardware\" (this scenario's rig is {:?})",
            scn.rig
        );
    }
    let model = ArmModel::puma562()?;
    let safety = SafetyChecker::new(scn.safety.clone());
    let mut rig = HardwareRig::connect(model.clone(), safety.clone(), scn.motion, &scn.hardware)
        .with_context(|| format!("connect to the controller at {}", scn.hardware.controller))?;
    let info = rig.controller().clone();
    let here = rig.encoders()?;
    println!(
        "{label}: controller {} session {:#010x}, tick {} us, speed_scale {}, arm at {}",
        info.addr,
        info.session,
        (info.tick_period * 1e6).round(),
        scn.hardware.speed_scale,
        deg(&here)
    );
    let mut problems = 0;
    let mut problem = |what: String| {
        println!("  problem: {what}");
        problems += 1;
    };
    let rest = rest_pose();
    if let Err(e) = safety.check_pose(&model, &rest) {
        problem(format!("the rest pose {} is refused: {e}", deg(&rest)));
    }
    if let Some(k) = outside_controller(&info, &rest) {
        problem(format!(
            "the rest pose is outside the controller's limit of joint {}",
            k + 1
        ));
    }
    if let Err(e) = safety.check(&model, &here, &rest, &scn.motion) {
        problem(format!(
            "the path from the arm to the rest pose is refused: {e}"
        ));
    }
    let (checked, redrawn) = check_targets(scn, &model, &safety, &info, &rest, &mut problem)?;
    let stats = rig.stats();
    rig.close();
    println!(
        "  checked the rest pose and {checked} set-target poses of {} trials ({redrawn} would be drawn again: path from rest refused); {} commands sent, all holds",
        scn.trials, stats.commands_sent
    );
    Ok(problems)
}

/// Every trial's set-target pose as the experiment draws it (the sampler of the scenario's
/// seed, drawn again while the path from rest is refused), checked against the zones and the
/// controller's limits. Returns the poses checked and how many would be drawn again.
fn check_targets(
    scn: &Scenario,
    model: &ArmModel,
    safety: &SafetyChecker,
    info: &ControllerInfo,
    rest: &Joints,
    problem: &mut impl FnMut(String),
) -> Result<(usize, usize)> {
    let mut sampler = TargetSampler::new(scn.sampler, stream_seed(scn.seed, Stream::Targets));
    let (mut redrawn, mut checked) = (0usize, 0usize);
    for trial in 1..=scn.trials {
        let mut ok = false;
        for _ in 0..REDRAWS {
            let q = sampler
                .sample(model, safety)
                .map_err(|e| anyhow::anyhow!("trial {trial}: the target sampler failed: {e}"))?;
            checked += 1;
            if let Err(e) = safety.check_pose(model, &q) {
                problem(format!("trial {trial}: target {} refused: {e}", deg(&q)));
            }
            if let Some(k) = outside_controller(info, &q) {
                problem(format!(
                    "trial {trial}: target {} outside the controller's limit of joint {}",
                    deg(&q),
                    k + 1
                ));
            }
            // The experiment goes back to rest before a target it cannot reach directly, and
            // draws again when the path from rest is refused too.
            if safety.check(model, rest, &q, &scn.motion).is_ok() {
                ok = true;
                break;
            }
            redrawn += 1;
        }
        if !ok {
            problem(format!(
                "trial {trial}: no target reachable from rest in {REDRAWS} draws"
            ));
        }
    }
    Ok((checked, redrawn))
}
