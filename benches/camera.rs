//! One stereo observation (render the needed regions in both cameras, detect): median time.
//!
//! `cargo bench --bench camera`. A plain timing harness: each observation is timed on its own
//! over many lamp positions spread through the workspace, and the median is reported (the README
//! figure), with the 10th and 90th percentiles. The full-frame render (export only) is timed
//! too, for comparison.

#[allow(dead_code)] // the bench uses a part of the camera tests' helpers
#[path = "../tests/camera/support.rs"]
mod support;

use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;
use support::{cams, workspace_pose};
use visuomotor::robot::{ArmModel, Joints};
use visuomotor::stats::{Rule, quantile};

fn percentile(sorted: &[f64], p: f64) -> f64 {
    quantile(sorted, p, Rule::Rounded).unwrap_or(f64::NAN)
}

fn main() {
    let model = ArmModel::puma562().expect("model");
    let cams = cams();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Lamp positions in the workspace (the camera tests' sampler).
    let mut poses: Vec<(Joints, Point3<f64>)> = Vec::new();
    while poses.len() < 512 {
        let q = workspace_pose(&model, &mut rng);
        poses.push((q, model.lamp_position(&q)));
    }
    // Warm up.
    for (q, p) in poses.iter().cycle().take(20_000) {
        black_box(cams.observe(&model, q, p, &mut rng).ok());
    }
    let n = 200_000;
    let mut times = Vec::with_capacity(n);
    let mut failures = 0;
    let start = Instant::now();
    for (q, p) in poses.iter().cycle().take(n) {
        let t = Instant::now();
        let r = black_box(cams.observe(&model, black_box(q), black_box(p), &mut rng));
        times.push(t.elapsed().as_secs_f64() * 1e6);
        failures += r.is_err() as usize;
    }
    let total = start.elapsed().as_secs_f64() * 1e6 / n as f64;
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "stereo observation (regions + detect, default config, {} poses): median {:.2} us, p10 {:.2} us, p90 {:.2} us, mean incl. timer {:.2} us, failures {failures}/{n}",
        poses.len(),
        percentile(&times, 0.5),
        percentile(&times, 0.1),
        percentile(&times, 0.9),
        total
    );
    let mut full = Vec::new();
    for (q, p) in poses.iter().take(20) {
        let t = Instant::now();
        black_box(cams.render_full(0, &model, q, p, true, &mut rng));
        full.push(t.elapsed().as_secs_f64() * 1e3);
    }
    full.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "full-frame render with arm silhouette (one camera, export only): median {:.2} ms",
        percentile(&full, 0.5)
    );
}
