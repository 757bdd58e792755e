//! The receiver drop rules (`docs/protocol.md`, "Receiver drop rules"): each check sends, in
//! place of the answer to a feedback, a hold that breaks one rule. The controller must drop it:
//! the tick is lost (`consecutive_lost` >= 1, `applied_tick` not its tick). No frame here can
//! move the arm: each is a hold (or a hello, a bye).

use super::Entry;
use super::probe::{Probe, reseal};
use crate::hardware::protocol::{Bye, Feedback, Frame, Hello, Mode, Status, next_tick};

pub(super) const DROPS: &[Entry] = &[
    ("drop.crc", "a command with a bad CRC is dropped", crc),
    (
        "drop.magic",
        "a command with another magic is dropped",
        magic,
    ),
    (
        "drop.version",
        "a command of another version is dropped",
        version,
    ),
    (
        "drop.length",
        "a command one byte too long is dropped",
        length,
    ),
    ("drop.kind", "a frame of an unknown kind is dropped", kind),
    (
        "drop.flags",
        "a command with non-zero flags is dropped",
        flags,
    ),
    (
        "drop.reserved",
        "a command with non-zero reserved bytes is dropped",
        reserved,
    ),
    (
        "drop.mode",
        "a command with an undefined mode is dropped",
        mode,
    ),
    (
        "drop.lamp",
        "a command with a lamp byte other than 0, 1 is dropped",
        lamp,
    ),
    (
        "drop.hold-setpoint",
        "a hold with a non-zero setpoint is dropped",
        hold_setpoint,
    ),
    (
        "drop.other-session",
        "a command of another session is dropped",
        other_session,
    ),
    (
        "drop.other-address",
        "a command from another address is dropped",
        other_address,
    ),
    (
        "drop.stale-tick",
        "a command echoing an older tick is late: dropped, counted",
        stale,
    ),
    (
        "drop.future-tick",
        "a command echoing a tick not yet sent is dropped",
        future,
    ),
    (
        "drop.second-command",
        "of two commands for one tick the first wins",
        second,
    ),
    (
        "drop.hello-fields",
        "a hello with a non-zero session or tick is dropped",
        bad_hello,
    ),
    (
        "drop.bye-tick",
        "a bye with a non-zero tick is dropped",
        bye_tick,
    ),
    (
        "drop.bye-session",
        "a bye of another session is dropped",
        bye_session,
    ),
];

/// Send `bytes` (from the other address if `other`) instead of the answer to the latest
/// feedback; the controller must count the tick lost.
fn must_drop(p: &mut Probe, bytes: &[u8], other: bool) -> Result<Feedback, String> {
    let f = p.current()?;
    if other {
        p.send_other(bytes);
    } else {
        p.send(bytes);
    }
    let n = p.next()?;
    if n.tick != next_tick(f.tick) {
        return Err(format!(
            "skip: feedback {} after {} (a tick was lost on the way)",
            n.tick, f.tick
        ));
    }
    if n.applied_tick == f.tick || n.consecutive_lost == 0 {
        return Err(format!(
            "acted on: applied_tick {} (the tick it echoed: {}), consecutive_lost {}",
            n.applied_tick, f.tick, n.consecutive_lost
        ));
    }
    Ok(n)
}

/// A hold for the latest feedback, changed by `edit` (the CRC recomputed after it).
fn edited(p: &mut Probe, edit: impl FnOnce(&mut Vec<u8>)) -> Result<Vec<u8>, String> {
    let f = p.current()?;
    let mut b = p.command(f.tick, Mode::Hold, [0; 3]);
    edit(&mut b);
    Ok(reseal(b))
}

fn crc(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    let mut b = p.command(f.tick, Mode::Hold, [0; 3]);
    b[35] ^= 0x01;
    must_drop(p, &b, false).map(|_| ())
}

fn magic(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[0] = b'Q')?;
    must_drop(p, &b, false).map(|_| ())
}

fn version(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[4] = 2)?;
    must_drop(p, &b, false).map(|_| ())
}

fn length(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    // A 37-byte frame: the body, one zero byte, the CRC over both.
    let mut b = p.command(f.tick, Mode::Hold, [0; 3]);
    b.truncate(32);
    b.push(0);
    b.extend_from_slice(&[0; 4]);
    must_drop(p, &reseal(b), false).map(|_| ())
}

fn kind(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[6] = 9)?;
    must_drop(p, &b, false).map(|_| ())
}

fn flags(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[7] = 0x80)?;
    must_drop(p, &b, false).map(|_| ())
}

fn reserved(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[31] = 1)?;
    must_drop(p, &b, false).map(|_| ())
}

fn mode(p: &mut Probe) -> Result<(), String> {
    // It carries the current setpoint: a controller that took the undefined mode for a
    // setpoint would not move.
    let sp = p.current()?.setpoint;
    let b = edited(p, |b| {
        b[28] = 7;
        set_setpoint(b, &sp);
    })?;
    must_drop(p, &b, false).map(|_| ())
}

/// Write `sp` into a command's setpoint field.
fn set_setpoint(b: &mut [u8], sp: &[i32; 3]) {
    for k in 0..3 {
        b[16 + 4 * k..20 + 4 * k].copy_from_slice(&sp[k].to_le_bytes());
    }
}

fn lamp(p: &mut Probe) -> Result<(), String> {
    let b = edited(p, |b| b[29] = 2)?;
    must_drop(p, &b, false).map(|_| ())
}

fn hold_setpoint(p: &mut Probe) -> Result<(), String> {
    // A hold carrying the current setpoint (were it taken as a setpoint, nothing would move).
    let f = p.current()?;
    let sp = f.setpoint;
    let b = edited(p, |b| set_setpoint(b, &sp))?;
    if sp == [0; 3] {
        return Err("skip: the setpoint is all zero".into());
    }
    must_drop(p, &b, false).map(|_| ())
}

fn other_session(p: &mut Probe) -> Result<(), String> {
    let other = p.cfg.session.wrapping_add(2);
    let b = edited(p, |b| b[8..12].copy_from_slice(&other.to_le_bytes()))?;
    must_drop(p, &b, false).map(|_| ())
}

fn other_address(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    let b = p.command(f.tick, Mode::Hold, [0; 3]);
    must_drop(p, &b, true).map(|_| ())
}

fn stale(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    // The previous tick (the one just answered and applied), across the wrap.
    let prev = if f.tick == 1 { u32::MAX } else { f.tick - 1 };
    let b = p.command(prev, Mode::Hold, [0; 3]);
    let n = must_drop(p, &b, false)?;
    if n.late_total != f.late_total.saturating_add(1) {
        return Err(format!(
            "late_total {} after {} (a lost tick with a late command)",
            n.late_total, f.late_total
        ));
    }
    Ok(())
}

fn future(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    let b = p.command(next_tick(f.tick), Mode::Hold, [0; 3]);
    must_drop(p, &b, false).map(|_| ())
}

fn second(p: &mut Probe) -> Result<(), String> {
    let f = p.current()?;
    p.lamp = true;
    let first = p.command(f.tick, Mode::Hold, [0; 3]);
    p.lamp = false;
    let second = p.command(f.tick, Mode::Hold, [0; 3]);
    p.lamp = true;
    p.send(&first);
    p.send(&second);
    let n = p.next()?;
    if n.applied_tick != f.tick || !n.status.has(Status::LAMP) {
        return Err(format!(
            "the second command won (lamp {}, applied_tick {})",
            n.status.has(Status::LAMP),
            n.applied_tick
        ));
    }
    Ok(())
}

fn bad_hello(p: &mut Probe) -> Result<(), String> {
    let nonce = 0x5a5a_0003;
    let mut b = Frame::Hello(Hello { nonce }).encode();
    b[12..16].copy_from_slice(&7u32.to_le_bytes());
    p.send(&reseal(b));
    let mut b = Frame::Hello(Hello { nonce }).encode();
    b[8..12].copy_from_slice(&p.cfg.session.to_le_bytes());
    p.send(&reseal(b));
    p.hold(4)?;
    if p.configs.contains(&nonce) {
        return Err("answered a hello with a non-zero session or tick".into());
    }
    Ok(())
}

/// Send a bye that must be dropped; the session must go on.
fn bad_bye(p: &mut Probe, session: u32, tick: u32) -> Result<(), String> {
    let mut b = Frame::Bye(Bye { session }).encode();
    b[12..16].copy_from_slice(&tick.to_le_bytes());
    p.send(&reseal(b));
    p.hold(3)
        .map(|_| ())
        .map_err(|_| "the session ended".to_string())
}

fn bye_tick(p: &mut Probe) -> Result<(), String> {
    let s = p.cfg.session;
    bad_bye(p, s, 5)
}

fn bye_session(p: &mut Probe) -> Result<(), String> {
    let s = p.cfg.session.wrapping_add(2);
    bad_bye(p, s, 0)
}
