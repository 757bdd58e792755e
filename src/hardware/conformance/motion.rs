//! Checks that send setpoints (only with `--allow-motion`): a short move inside the user's
//! joint box at the user's speed, and setpoints beyond a limit that the controller must refuse
//! (the fault precedence: joint limit before step limit, the first joint named; a setpoint under
//! a latched fault ignored).

use super::Entry;
use super::probe::Probe;
use crate::hardware::protocol::{EncoderScale, FaultCode, Mode};
use std::time::{Duration, Instant};

pub(super) const MOTION: &[Entry] = &[
    (
        "motion.move",
        "a move inside the box at the given speed: applied, settles",
        move_in_box,
    ),
    (
        "limit.joint",
        "a setpoint beyond a joint limit: fault 4, that joint, refused",
        joint_limit,
    ),
    (
        "limit.step",
        "a setpoint beyond the step limit: fault 5, that joint, refused",
        step_limit,
    ),
    (
        "limit.joint-before-step",
        "joint limit (joint 3) and step limit (joint 1): fault 4, joint 3",
        joint_before_step,
    ),
    (
        "limit.first-joint",
        "joint limits on joints 1 and 3: fault 4, joint 1",
        first_joint,
    ),
    (
        "fault.ignored-while-latched",
        "a setpoint under a latched fault is ignored",
        ignored_while_latched,
    ),
];

fn scale(p: &Probe) -> EncoderScale {
    EncoderScale {
        counts_per_rad: p.cfg.counts_per_rad,
    }
}

/// The user's box in counts, or a skip.
fn box_counts(p: &Probe) -> Result<([i32; 3], [i32; 3], f64), String> {
    let b = p.motion.ok_or("skip: needs --allow-motion")?;
    let s = scale(p);
    let c = |q: [f64; 3]| {
        s.to_counts(&crate::robot::Joints::new(q[0], q[1], q[2]))
            .ok_or("the box is beyond the encoder range".to_string())
    };
    Ok((c(b.lo)?, c(b.hi)?, b.speed))
}

fn move_in_box(p: &mut Probe) -> Result<(), String> {
    let (lo, hi, speed) = box_counts(p)?;
    let f = p.current()?;
    let start = f.setpoint;
    if (0..3).any(|k| start[k] < lo[k] || start[k] > hi[k]) {
        return Err(format!(
            "skip: the arm (setpoint {start:?}) is not inside the box"
        ));
    }
    // 0.05 rad on each joint towards the box's centre, and back.
    let cycle = p.cfg.cycle_us as f64 * 1e-6;
    let target: [i32; 3] = std::array::from_fn(|k| {
        let d = (0.05 * p.cfg.counts_per_rad[k]) as i32;
        let mid = (lo[k] + hi[k]) / 2;
        (start[k] + if mid >= start[k] { d } else { -d }).clamp(lo[k], hi[k])
    });
    let step: [i32; 3] = std::array::from_fn(|k| {
        ((speed * cycle * p.cfg.counts_per_rad[k]) as i32).clamp(1, p.cfg.max_step[k])
    });
    for goal in [target, start] {
        drive(p, goal, step)?;
    }
    Ok(())
}

/// Setpoints from the current one to `goal`, at most `step` counts a tick; then wait for the
/// encoders to come within 3 counts.
fn drive(p: &mut Probe, goal: [i32; 3], step: [i32; 3]) -> Result<(), String> {
    let mut sp = p.current()?.setpoint;
    for _ in 0..100_000 {
        if sp == goal {
            break;
        }
        sp = std::array::from_fn(|k| sp[k] + (goal[k] - sp[k]).clamp(-step[k], step[k]));
        let f = p.current()?;
        let n = p.answer(Mode::Setpoint, sp)?;
        if n.fault != FaultCode::None || n.applied_tick != f.tick {
            return Err(format!(
                "setpoint {sp:?} not applied: fault {:?} joint {}",
                n.fault, n.fault_joint
            ));
        }
    }
    let end = Instant::now() + Duration::from_secs(5);
    while Instant::now() < end {
        let n = p.answer(Mode::Setpoint, goal)?;
        if (0..3).all(|k| (n.encoders[k] - goal[k]).abs() <= 3) {
            return Ok(());
        }
    }
    Err(format!("did not settle at {goal:?}"))
}

/// Send `sp`: the controller must refuse it with `code` naming `joint`, and not track it.
fn refused_with(p: &mut Probe, sp: [i32; 3], code: FaultCode, joint: u8) -> Result<(), String> {
    let f = p.current()?;
    let n = p.answer(Mode::Setpoint, sp)?;
    if (n.fault, n.fault_joint) != (code, joint) {
        return Err(format!(
            "fault {:?} joint {} (want {code:?} joint {joint})",
            n.fault, n.fault_joint
        ));
    }
    if n.setpoint == sp || n.applied_tick == f.tick {
        return Err("the refused setpoint was tracked".into());
    }
    Ok(())
}

/// The current setpoint, for a limit check (after making sure motion is allowed).
fn base(p: &mut Probe) -> Result<[i32; 3], String> {
    box_counts(p)?;
    Ok(p.current()?.setpoint)
}

/// One step limit beyond the current setpoint on joint `k`, towards the middle of its range.
fn over_step(p: &Probe, sp: &[i32; 3], k: usize) -> i32 {
    let [lo, hi] = p.cfg.limits[k];
    let d = p.cfg.max_step[k] + 1;
    if sp[k] - lo > hi - sp[k] {
        sp[k] - d
    } else {
        sp[k] + d
    }
}

fn joint_limit(p: &mut Probe) -> Result<(), String> {
    let mut sp = base(p)?;
    sp[1] = p.cfg.limits[1][1] + 1;
    refused_with(p, sp, FaultCode::JointLimit, 2)
}

fn step_limit(p: &mut Probe) -> Result<(), String> {
    let mut sp = base(p)?;
    sp[0] = over_step(p, &sp, 0);
    refused_with(p, sp, FaultCode::StepLimit, 1)
}

fn joint_before_step(p: &mut Probe) -> Result<(), String> {
    let mut sp = base(p)?;
    sp[0] = over_step(p, &sp, 0);
    sp[2] = p.cfg.limits[2][1] + 1;
    refused_with(p, sp, FaultCode::JointLimit, 3)
}

fn first_joint(p: &mut Probe) -> Result<(), String> {
    let mut sp = base(p)?;
    sp[0] = p.cfg.limits[0][1] + 1;
    sp[2] = p.cfg.limits[2][0] - 1;
    refused_with(p, sp, FaultCode::JointLimit, 1)
}

fn ignored_while_latched(p: &mut Probe) -> Result<(), String> {
    let sp = base(p)?;
    p.answer(Mode::Stop, [0; 3])?;
    let held = p.current()?.setpoint;
    let one = [held[0] + if sp[0] > 0 { -1 } else { 1 }, held[1], held[2]];
    let n = p.answer(Mode::Setpoint, one)?;
    if n.setpoint != held || n.fault != FaultCode::HostStop {
        return Err(format!(
            "under fault 6 the setpoint went {held:?} -> {:?}, fault {:?}",
            n.setpoint, n.fault
        ));
    }
    Ok(())
}
