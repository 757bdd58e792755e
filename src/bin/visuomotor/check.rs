//! `visuomotor check`: validate a scenario file and print it with every default filled in; then
//! say what a run needs of the memory and whether this machine holds it (a warning if not: the
//! file is valid either way, exit 0; `run` refuses it on a machine that cannot hold it).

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
    let memory = crate::memory::report(&args.scenario, &runs);
    eprintln!("{}", memory.line);
    if let Some(e) = memory.refusal {
        eprintln!("warning: {e} (`visuomotor run` refuses it on this machine)");
    }
    Ok(())
}
