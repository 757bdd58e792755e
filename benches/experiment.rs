//! The whole Fig. 7 scenario (neural gas N = 300, 4000 trials, 5 fine moves, +100 mm at trial
//! 3000), wall time, release build: on the kinematic rig (median of 5 runs; target under 1 s)
//! and on the rapier rig (one run, without the oracle pass; target under 30 s).
//!
//! `cargo bench --bench experiment` (set `VISUOMOTOR_BENCH_RAPIER=0` to skip the rapier run).

#[allow(dead_code)] // the bench uses a part of the tests' helpers
#[path = "../tests/common/mod.rs"]
mod common;

use common::{root, run, temp_path};
use std::time::Instant;
use visuomotor::scenario::{RigKind, Scenario};
use visuomotor::stats::{Rule, quantile};

fn once(scn: &Scenario) -> f64 {
    let out = temp_path("visuomotor-bench", "");
    let t0 = Instant::now();
    let s = run(scn, &out);
    let dt = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    assert_eq!(s.trials_done, scn.trials);
    dt
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument selects nothing here.
    let path = root().join("scenarios/fig7-neural-gas.toml");
    let mut scn = Scenario::load(path).unwrap();
    scn.oracle = false;
    scn.rig = RigKind::Kinematic;
    let mut t: Vec<f64> = (0..5).map(|_| once(&scn)).collect();
    t.sort_by(f64::total_cmp);
    println!(
        "fig7 scenario, kinematic rig: median {:.3} s (min {:.3}, max {:.3}) over 5 runs",
        quantile(&t, 0.5, Rule::Rounded).unwrap_or(f64::NAN),
        t[0],
        t[4]
    );
    if std::env::var("VISUOMOTOR_BENCH_RAPIER").as_deref() != Ok("0") {
        scn.rig = RigKind::Rapier;
        println!("fig7 scenario, rapier rig: {:.1} s (one run)", once(&scn));
    }
}
