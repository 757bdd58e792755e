//! Checks of the handshake, the feedback and its timing, the lamp, and the session's end.

use super::Entry;
use super::probe::Probe;
use crate::hardware::protocol::{
    CAP_LAMP_POSITION, Frame, Hello, Mode, Status, next_tick, tick_delta,
};
use std::time::{Duration, Instant};

/// Run first, in this order.
pub(super) const HANDSHAKE: &[Entry] = &[
    (
        "hello.config",
        "the config answers the hello: its nonce, valid values",
        hello_config,
    ),
    (
        "hello.repeat",
        "a repeated hello gets the same session",
        hello_repeat,
    ),
    (
        "hello.other-address",
        "a hello from another address is ignored while a session is open",
        hello_other,
    ),
    (
        "timing.ticks",
        "feedback every tick, ticks consecutive, period as announced",
        timing,
    ),
    (
        "feedback.fields",
        "feedback: power, watchdog armed, setpoint inside the limits",
        fields,
    ),
    (
        "command.hold",
        "a hold is applied: applied_tick, no loss, not holding",
        hold,
    ),
    ("lamp.switch", "the lamp follows the commands", lamp),
];

/// Run last (they end the session).
pub(super) const SESSION: &[Entry] = &[
    ("session.bye", "after a bye no more feedback", bye),
    (
        "session.new-id",
        "a new session gets a new session id; counters start at 0",
        new_session,
    ),
];

fn hello_config(p: &mut Probe) -> Result<(), String> {
    let c = p.cfg;
    if c.session == 0 {
        return Err("session id 0".into());
    }
    if c.capabilities & !CAP_LAMP_POSITION != 0 || c.max_lost == 0 || c.tick_period_us == 0 {
        return Err(format!("invalid config {c:?}"));
    }
    Ok(())
}

fn hello_repeat(p: &mut Probe) -> Result<(), String> {
    let nonce = 0x5a5a_0001;
    p.send(&Frame::Hello(Hello { nonce }).encode());
    let end = Instant::now() + p.period() * 10;
    while Instant::now() < end && !p.configs.contains(&nonce) {
        p.hold(1)?;
    }
    if !p.configs.contains(&nonce) {
        return Err("no config for the repeated hello".into());
    }
    // The session continues with the same id (feedback of our session keeps coming).
    p.hold(2).map(|_| ())
}

fn hello_other(p: &mut Probe) -> Result<(), String> {
    p.send_other(&Frame::Hello(Hello { nonce: 0x5a5a_0002 }).encode());
    p.hold(3)?;
    match p.other_configs(p.period() * 2) {
        0 => Ok(()),
        n => Err(format!("{n} config frames to the other address")),
    }
}

fn timing(p: &mut Probe) -> Result<(), String> {
    let mut last = p.current()?;
    let mut at = Instant::now();
    let mut periods = Vec::new();
    for _ in 0..50 {
        let f = p.hold(1)?;
        let d = tick_delta(last.tick, f.tick);
        if d != 1 {
            return Err(format!("tick {} after {} (step {d})", f.tick, last.tick));
        }
        periods.push(at.elapsed().as_secs_f64());
        at = Instant::now();
        last = f;
    }
    periods.sort_by(f64::total_cmp);
    let median = periods[periods.len() / 2];
    let want = p.period().as_secs_f64();
    if (median - want).abs() > 0.1 * want {
        return Err(format!(
            "median period {:.2} ms, announced {:.2} ms",
            median * 1e3,
            want * 1e3
        ));
    }
    Ok(())
}

fn fields(p: &mut Probe) -> Result<(), String> {
    let f = p.hold(1)?;
    if !f.status.has(Status::POWER) || !f.status.has(Status::ARMED) {
        return Err(format!(
            "status {:#06x}: power or watchdog armed missing",
            f.status.0
        ));
    }
    for k in 0..3 {
        let [lo, hi] = p.cfg.limits[k];
        if f.setpoint[k] < lo || f.setpoint[k] > hi {
            return Err(format!(
                "joint {}: setpoint {} outside [{lo}, {hi}]",
                k + 1,
                f.setpoint[k]
            ));
        }
    }
    Ok(())
}

fn hold(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    let n = p.answer(Mode::Hold, [0; 3])?;
    if n.tick != next_tick(f.tick) {
        return Err(format!(
            "skip: feedback {} after {} (a tick was lost on the way)",
            n.tick, f.tick
        ));
    }
    if n.applied_tick != f.tick || n.consecutive_lost != 0 || n.status.has(Status::HOLDING) {
        return Err(format!(
            "applied_tick {} (want {}), consecutive_lost {}, status {:#06x}",
            n.applied_tick, f.tick, n.consecutive_lost, n.status.0
        ));
    }
    if n.setpoint != f.setpoint {
        return Err("the setpoint changed on a hold".into());
    }
    Ok(())
}

fn lamp(p: &mut Probe) -> Result<(), String> {
    for on in [false, true] {
        p.lamp = on;
        let f = p.hold(1)?;
        if f.status.has(Status::LAMP) != on {
            return Err(format!("lamp {} after a command with lamp {}", !on, on));
        }
    }
    Ok(())
}

fn bye(p: &mut Probe) -> Result<(), String> {
    p.bye();
    // A frame already on its way may come; none after two periods.
    std::thread::sleep(p.period() * 2);
    let _ = p.recv(Duration::from_micros(200));
    match p.recv(p.period() * 4) {
        None => Ok(()),
        Some(f) => Err(format!("feedback tick {} after the bye", f.tick)),
    }
}

fn new_session(p: &mut Probe) -> Result<(), String> {
    let old = p.cfg.session;
    p.bye();
    std::thread::sleep(p.period() * 2);
    let f = p.rehello()?;
    if p.cfg.session == old {
        return Err(format!("the new session has the old id {old:#010x}"));
    }
    if f.applied_tick != 0 || f.lost_total != 0 || f.status.has(Status::ARMED) {
        return Err(format!(
            "first feedback: applied_tick {}, lost_total {}, status {:#06x}",
            f.applied_tick, f.lost_total, f.status.0
        ));
    }
    Ok(())
}
