//! `visuomotor emulate-controller`: serve the hardware protocol (docs/protocol.md) from the
//! rapier arm, for the hardware rig's tests and for trying a host without the arm.

use anyhow::{Context, Result};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use visuomotor::emulator::{Emulator, EmulatorConfig, Misbehaviour};

#[derive(clap::Args)]
pub struct EmulateArgs {
    /// Address to listen on (port 0 picks a free one). Loopback unless --allow-remote.
    #[arg(long)]
    listen: Option<String>,
    /// Allow listening on a non-loopback address.
    #[arg(long)]
    allow_remote: bool,
    /// TOML file with the emulator's configuration (keys of `EmulatorConfig`, `[faults]`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Tick period in ms (20 = real time).
    #[arg(long)]
    tick_ms: Option<f64>,
    /// End after this many seconds.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// End when the first session ends.
    #[arg(long)]
    once: bool,
    /// Seed of the fault-injection RNG.
    #[arg(long)]
    seed: Option<u64>,
    /// Fraction of datagrams to drop.
    #[arg(long)]
    drop_rate: Option<f64>,
    /// Delay (ms) of delayed datagrams.
    #[arg(long)]
    delay_ms: Option<f64>,
    /// Fraction of datagrams to delay.
    #[arg(long)]
    delay_rate: Option<f64>,
    /// Fraction of datagrams to deliver after the next one.
    #[arg(long)]
    reorder_rate: Option<f64>,
    /// Fraction of datagrams with flipped bits.
    #[arg(long)]
    corrupt_rate: Option<f64>,
    /// Freeze the feedback this many seconds after the hello.
    #[arg(long)]
    freeze_feedback_at: Option<f64>,
    /// Press the e-stop this many seconds after the hello.
    #[arg(long)]
    estop_at: Option<f64>,
    /// Break a rule of the protocol on purpose, to see the conformance suite catch it
    /// (repeatable).
    #[arg(long, value_name = "NAME")]
    misbehave: Vec<Misbehaviour>,
    /// Seed the session ids (default: the operating system's randomness).
    #[arg(long)]
    session_seed: Option<u64>,
}

pub fn run(args: EmulateArgs) -> Result<()> {
    let emu = Emulator::new(config(args)?)?;
    let stop = Arc::new(AtomicBool::new(false));
    // Ctrl-C, SIGTERM or SIGHUP ends the loop at the next tick; the report still prints.
    for signal in [SIGINT, SIGTERM, SIGHUP] {
        let _ = signal_hook::flag::register(signal, stop.clone());
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "listening {}", emu.addr())?;
    out.flush()?;
    drop(out);
    let report = emu.run(&stop);
    // The listener may be gone by now (a broken pipe is no error of ours).
    let _ = writeln!(std::io::stdout(), "{}", serde_json::to_string(&report)?);
    Ok(())
}

/// The emulator's configuration: the file's (or the defaults), then the flags on top.
fn config(a: EmulateArgs) -> Result<EmulatorConfig> {
    let mut cfg = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            toml::from_str::<EmulatorConfig>(&text)
                .with_context(|| format!("{} is not a valid emulator configuration", p.display()))?
        }
        None => EmulatorConfig::default(),
    };
    if let Some(l) = a.listen {
        cfg.listen = l;
    }
    cfg.allow_remote |= a.allow_remote;
    cfg.misbehave.extend(a.misbehave);
    cfg.session_seed = a.session_seed.or(cfg.session_seed);
    cfg.once |= a.once;
    if let Some(t) = a.tick_ms {
        cfg.tick_period = t / 1e3;
    }
    if let Some(s) = a.max_seconds {
        cfg.max_seconds = s;
    }
    let f = &mut cfg.faults;
    f.seed = a.seed.unwrap_or(f.seed);
    f.drop_rate = a.drop_rate.unwrap_or(f.drop_rate);
    f.delay = a.delay_ms.map_or(f.delay, |d| d / 1e3);
    f.delay_rate = a.delay_rate.unwrap_or(f.delay_rate);
    f.reorder_rate = a.reorder_rate.unwrap_or(f.reorder_rate);
    f.corrupt_rate = a.corrupt_rate.unwrap_or(f.corrupt_rate);
    f.freeze_feedback_at = a.freeze_feedback_at.or(f.freeze_feedback_at);
    f.estop_at = a.estop_at.or(f.estop_at);
    Ok(cfg)
}
