//! `visuomotor check`: validate a scenario file and print it with every default filled in.

use anyhow::Result;
use std::path::PathBuf;
use visuomotor::scenario::Scenario;

#[derive(clap::Args)]
pub struct CheckArgs {
    scenario: PathBuf,
}

pub fn run(args: CheckArgs) -> Result<()> {
    let scn = Scenario::load(&args.scenario)?;
    let runs = scn.expand(&args.scenario)?;
    println!("{}", scn.resolve().to_toml());
    eprintln!(
        "{}: ok ({} run{})",
        args.scenario.display(),
        runs.len(),
        if runs.len() == 1 { "" } else { "s" }
    );
    Ok(())
}
