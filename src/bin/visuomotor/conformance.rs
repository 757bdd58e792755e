//! `visuomotor conformance`: run the conformance suite (`visuomotor::hardware::conformance`,
//! docs/protocol.md "Conformance") against a controller and print its pass/fail table; the exit
//! code is non-zero if any check failed.

use anyhow::{Context, Result, bail};
use std::net::SocketAddr;
use visuomotor::hardware::conformance::{self, ConformanceOptions, MotionBox};

#[derive(clap::Args)]
pub struct ConformanceArgs {
    /// The controller's address (IP:port).
    #[arg(long)]
    controller: SocketAddr,
    /// Local address to bind (port 0 picks one).
    #[arg(long, default_value = "0.0.0.0:0")]
    bind: SocketAddr,
    /// Also run the checks that send setpoints: a short move inside --box and setpoints beyond
    /// the limits that the controller must refuse. Without it the suite commands no motion.
    #[arg(long, requires = "joint_box")]
    allow_motion: bool,
    /// With --allow-motion: the joint box the arm may move in, degrees,
    /// `lo1,hi1,lo2,hi2,lo3,hi3`. The arm must be inside it.
    #[arg(
        long = "box",
        value_name = "DEGREES",
        id = "joint_box",
        allow_hyphen_values = true
    )]
    joint_box: Option<String>,
    /// With --allow-motion: joint speed of the move (deg/s).
    #[arg(long, default_value_t = 5.0)]
    speed: f64,
    /// Print the report as JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// The joint box from `lo1,hi1,lo2,hi2,lo3,hi3` (degrees).
fn parse_box(text: &str, speed_deg: f64) -> Result<MotionBox> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--box {text}: not six numbers"))?;
    if v.len() != 6 {
        bail!(
            "--box needs six numbers lo1,hi1,lo2,hi2,lo3,hi3 (degrees), got {}",
            v.len()
        );
    }
    let mut b = MotionBox {
        lo: [0.0; 3],
        hi: [0.0; 3],
        speed: speed_deg.to_radians(),
    };
    for k in 0..3 {
        if !(v[2 * k].is_finite() && v[2 * k + 1].is_finite() && v[2 * k] < v[2 * k + 1]) {
            bail!(
                "--box: joint {} needs lo < hi, got {} {}",
                k + 1,
                v[2 * k],
                v[2 * k + 1]
            );
        }
        b.lo[k] = v[2 * k].to_radians();
        b.hi[k] = v[2 * k + 1].to_radians();
    }
    if !(speed_deg.is_finite() && speed_deg > 0.0 && speed_deg <= 30.0) {
        bail!("--speed must be in (0, 30] deg/s, got {speed_deg}");
    }
    Ok(b)
}

pub fn run(args: ConformanceArgs) -> Result<()> {
    let motion = match (&args.joint_box, args.allow_motion) {
        (Some(b), true) => Some(parse_box(b, args.speed)?),
        (Some(_), false) => bail!("--box is for --allow-motion"),
        _ => None,
    };
    let report = conformance::run(&ConformanceOptions {
        controller: args.controller,
        bind: args.bind,
        motion,
    })
    .with_context(|| format!("no session with the controller at {}", args.controller))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table());
    }
    let failed = report.failures().count();
    if failed > 0 {
        bail!("{failed} conformance check(s) failed");
    }
    Ok(())
}
