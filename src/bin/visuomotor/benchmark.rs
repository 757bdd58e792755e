//! `visuomotor benchmark SUITE --out DIR`: every scenario of a suite with every policy and seed
//! (src/study/benchmark.rs), then `benchmark.csv`, `runs.csv` and `benchmark.md` in DIR; the
//! tables are printed too. Run it again to go on after an interruption: finished runs are read,
//! interrupted ones resume from their checkpoints.

use crate::interrupt::STOP;
use anyhow::Result;
use std::path::PathBuf;
use visuomotor::study::{Suite, benchmark};

#[derive(clap::Args)]
pub struct BenchmarkArgs {
    /// The suite file (TOML: scenarios, policies, seeds, optional trials).
    suite: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "out/benchmark")]
    out: PathBuf,
}

pub fn run(args: BenchmarkArgs) -> Result<()> {
    let suite = Suite::load(&args.suite)?;
    let n = suite.runs().len();
    eprintln!(
        "benchmark {}: {} scenarios x {} policies x {} seeds = {n} runs into {}",
        args.suite.display(),
        suite.scenarios.len(),
        suite.policies.len(),
        suite.seeds.len(),
        args.out.display()
    );
    let t0 = std::time::Instant::now();
    benchmark(&suite, &args.out, &STOP)?;
    print!(
        "{}",
        std::fs::read_to_string(args.out.join("benchmark.md")).unwrap_or_default()
    );
    eprintln!(
        "benchmark.csv, runs.csv and benchmark.md in {} ({:.0} s)",
        args.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
