//! `visuomotor figures`: run the figure scenarios and write the paper's figures and report.md,
//! then print the table of claims (paper against measured).

use crate::interrupt::STOP;
use anyhow::Result;
use std::path::PathBuf;
use visuomotor::scenario::RigKind;
use visuomotor::study::{FigureOptions, figures};

#[derive(clap::Args)]
pub struct FiguresArgs {
    /// Output folder.
    #[arg(long, default_value = "out/figures")]
    out: PathBuf,
    /// Folder with the figure scenarios.
    #[arg(long, default_value = "scenarios")]
    scenarios: PathBuf,
    /// Run every scenario on this rig instead of the one it names.
    #[arg(long, value_enum)]
    rig: Option<RigKind>,
    /// Override the number of trials (a quick look; the claims need 4000).
    #[arg(long)]
    trials: Option<usize>,
    /// Reuse finished runs found in OUT/runs/.
    #[arg(long)]
    reuse: bool,
}

pub fn run(args: FiguresArgs) -> Result<()> {
    let opts = FigureOptions {
        out: args.out.clone(),
        scenarios: args.scenarios,
        rig: args.rig,
        trials: args.trials,
        reuse: args.reuse,
    };
    let t0 = std::time::Instant::now();
    let claims = figures(&opts, &STOP, &mut |m| eprintln!("{m}"))?;
    println!("| claim | paper | measured |\n|---|---|---|");
    for (a, b, m) in claims.rows {
        println!("| {a} | {b} | {m} |");
    }
    eprintln!(
        "figures and report.md in {} ({:.0} s)",
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
