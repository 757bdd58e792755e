//! Faults without motion: the host's stop, commands ignored while a fault is latched, the first
//! fault staying latched, the reset, and the watchdog on silence and on late commands.

use super::Entry;
use super::probe::Probe;
use crate::hardware::protocol::{FaultCode, Feedback, Mode, Status};

pub(super) const FAULTS: &[Entry] = &[
    ("fault.stop", "a stop latches fault 6 and holds", stop),
    (
        "fault.refused-while-latched",
        "commands under a latched fault: applied_tick stays, watchdog fed",
        refused,
    ),
    (
        "fault.first-stays",
        "a latched fault is not replaced by a later one (silence)",
        first_stays,
    ),
    (
        "fault.reset",
        "a reset clears the fault and holds inside the limits",
        reset,
    ),
    (
        "silence.hold",
        "without commands the controller holds, counting the lost ticks",
        silence_hold,
    ),
    (
        "silence.latch",
        "max_lost lost ticks latch fault 1",
        silence_latch,
    ),
    (
        "silence.late",
        "max_lost late commands latch fault 2",
        silence_late,
    ),
];

/// Send a stop; the feedback after it.
fn do_stop(p: &mut Probe) -> Result<(Feedback, Feedback), String> {
    let f = p.current()?;
    let n = p.answer(Mode::Stop, [0; 3])?;
    Ok((f, n))
}

fn stop(p: &mut Probe) -> Result<(), String> {
    let (f, n) = do_stop(p)?;
    if n.fault != FaultCode::HostStop
        || !n.status.has(Status::FAULT)
        || !n.status.has(Status::HOLDING)
    {
        return Err(format!(
            "after a stop: fault {:?}, status {:#06x}",
            n.fault, n.status.0
        ));
    }
    if n.applied_tick != f.tick {
        return Err(format!(
            "the stop was not applied (applied_tick {})",
            n.applied_tick
        ));
    }
    Ok(())
}

fn refused(p: &mut Probe) -> Result<(), String> {
    let (f, _) = do_stop(p)?;
    for _ in 0..4 {
        let n = p.answer(Mode::Hold, [0; 3])?;
        if n.applied_tick != f.tick {
            return Err(format!(
                "applied_tick {} moved on while fault {:?} was latched (the stop's tick {})",
                n.applied_tick, n.fault, f.tick
            ));
        }
        if n.consecutive_lost != 0 {
            return Err("ignored commands did not feed the watchdog".into());
        }
    }
    Ok(())
}

fn first_stays(p: &mut Probe) -> Result<(), String> {
    do_stop(p)?;
    let max = p.cfg.max_lost as usize;
    let mut n = p.current()?;
    for _ in 0..max + 2 {
        n = p.next()?;
    }
    if n.fault != FaultCode::HostStop {
        return Err(format!("fault {:?} replaced the latched stop", n.fault));
    }
    Ok(())
}

fn reset(p: &mut Probe) -> Result<(), String> {
    do_stop(p)?;
    let f = p.current()?;
    let n = p.answer(Mode::Reset, [0; 3])?;
    if n.fault != FaultCode::None || n.status.has(Status::FAULT) || n.applied_tick != f.tick {
        return Err(format!(
            "after a reset: fault {:?}, applied_tick {} (want {})",
            n.fault, n.applied_tick, f.tick
        ));
    }
    for k in 0..3 {
        let [lo, hi] = p.cfg.limits[k];
        if n.setpoint[k] < lo || n.setpoint[k] > hi {
            return Err(format!(
                "joint {}: the reset holds {} outside [{lo}, {hi}]",
                k + 1,
                n.setpoint[k]
            ));
        }
    }
    let h = p.hold(1)?;
    if h.status.has(Status::HOLDING) {
        return Err("still holding after a reset and a hold".into());
    }
    Ok(())
}

/// Stay silent (or answer with the previous tick, `late`) until `consecutive_lost` reaches
/// `max_lost`; every frame on the way must hold. The frame that reached it.
fn go_quiet(p: &mut Probe, late: bool) -> Result<Feedback, String> {
    let start = p.current()?;
    let max = p.cfg.max_lost;
    let mut prev = start;
    for _ in 0..4 * max as usize + 8 {
        if late {
            let b = p.command(
                if prev.tick == 1 {
                    u32::MAX
                } else {
                    prev.tick - 1
                },
                Mode::Hold,
                [0; 3],
            );
            p.send(&b);
        }
        let n = p.next()?;
        if n.consecutive_lost == 0 {
            return Err(format!(
                "tick {}: consecutive_lost 0 without a command",
                n.tick
            ));
        }
        if n.consecutive_lost < max
            && (!n.status.has(Status::HOLDING) || n.setpoint != start.setpoint)
        {
            return Err(format!(
                "tick {}: not holding (status {:#06x})",
                n.tick, n.status.0
            ));
        }
        if n.consecutive_lost >= max {
            return Ok(n);
        }
        prev = n;
    }
    Err("consecutive_lost never reached max_lost".into())
}

fn silence_hold(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    let n = go_quiet(p, false)?;
    if n.lost_total < f.lost_total + p.cfg.max_lost as u32 {
        return Err(format!(
            "lost_total {} after {}",
            n.lost_total, f.lost_total
        ));
    }
    Ok(())
}

fn silence_latch(p: &mut Probe) -> Result<(), String> {
    let n = go_quiet(p, false)?;
    if n.fault != FaultCode::CommandsLost || !n.status.has(Status::FAULT) {
        return Err(format!(
            "after {} lost ticks: fault {:?}",
            n.consecutive_lost, n.fault
        ));
    }
    Ok(())
}

fn silence_late(p: &mut Probe) -> Result<(), String> {
    let n = go_quiet(p, true)?;
    if n.fault != FaultCode::CommandsLate {
        return Err(format!(
            "after {} late commands: fault {:?}",
            n.consecutive_lost, n.fault
        ));
    }
    Ok(())
}
