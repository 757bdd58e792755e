//! The paper's Fig. 5: half-pixel plateaus along a transversal test move.

use super::support::{cams, in_workspace, solve_ik};
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::robot::{ArmModel, rest_pose};

/// The paper's Fig. 5: a straight transversal horizontal test move of the lamp in small steps,
/// repeated five times (round trip), gives image coordinates that rise in 0.5-pixel plateaus,
/// with flanks only as wide as pixel jitter (our simulated arm repeats exactly).
/// Set VISUOMOTOR_FIG5_CSV=path to write the curves.
#[test]
fn fig5_transversal_move_rises_in_half_pixel_plateaus() {
    let model = ArmModel::puma562().unwrap();
    let cams = cams();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Start near the workspace centre, 2.7 m from the cameras (3.7 mm per pixel).
    let start = Point3::new(0.6, -0.06, 0.74);
    let q0 = solve_ik(&model, &start, rest_pose());
    assert!(in_workspace(&start, 0.95));
    let step = 0.2e-3; // 0.2 mm
    let steps = 60; // 12 mm
    let mut qs = Vec::new();
    let mut q = q0;
    for i in 0..=steps {
        let p = start + Vector3::new(0.0, i as f64 * step, 0.0);
        q = solve_ik(&model, &p, q);
        qs.push((p, q));
    }
    // 5 round trips: rows of (displacement index, u).
    let mut runs: Vec<Vec<(usize, nalgebra::Vector4<f64>)>> = Vec::new();
    for _ in 0..5 {
        for forward in [true, false] {
            let order: Vec<usize> = if forward {
                (0..=steps).collect()
            } else {
                (0..=steps).rev().collect()
            };
            let run = order
                .into_iter()
                .map(|i| {
                    let (p, q) = &qs[i];
                    (i, cams.observe(&model, q, p, &mut rng).unwrap())
                })
                .collect();
            runs.push(run);
        }
    }
    if let Ok(path) = std::env::var("VISUOMOTOR_FIG5_CSV") {
        let mut s = String::from("pass,displacement_mm,u1,u2,u3,u4,exact1,exact2,exact3,exact4\n");
        for (r, run) in runs.iter().enumerate() {
            for (i, u) in run {
                let e = cams.project_stereo(&qs[*i].0).unwrap();
                s += &format!(
                    "{r},{:.2},{},{},{},{},{:.4},{:.4},{:.4},{:.4}\n",
                    *i as f64 * step * 1e3,
                    u[0],
                    u[1],
                    u[2],
                    u[3],
                    e[0],
                    e[1],
                    e[2],
                    e[3]
                );
            }
        }
        std::fs::write(path, s).unwrap();
    }
    let mut table = vec![vec![Vec::new(); steps + 1]; 4];
    for run in &runs {
        for (i, u) in run {
            for c in 0..4 {
                assert_eq!(
                    (u[c] * 2.0).fract(),
                    0.0,
                    "u{} = {} off the 0.5 grid",
                    c + 1,
                    u[c]
                );
                table[c][*i].push(u[c]);
            }
        }
    }
    // The horizontal coordinates u1, u3 rise (+y is to the right in both cameras) by several
    // half-pixel plateaus; each plateau spans many 0.2 mm steps.
    let first = &runs[0];
    for c in [0, 2] {
        let vals: Vec<f64> = first.iter().map(|(_, u)| u[c]).collect();
        let rise = vals[steps] - vals[0];
        let levels = {
            let mut v: Vec<i64> = vals.iter().map(|x| (x * 2.0) as i64).collect();
            v.dedup();
            v.len()
        };
        assert!(rise >= 2.5, "u{} rises only {rise} px over 12 mm", c + 1);
        assert!(levels >= 6, "u{}: only {levels} plateaus", c + 1);
        // Plateaus: consecutive values mostly equal; changes are half-pixel steps.
        let changes: Vec<f64> = vals
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d != 0.0)
            .collect();
        assert!(
            changes.iter().all(|d| d.abs() <= 1.0),
            "u{}: jumps {changes:?}",
            c + 1
        );
        let halves = changes.iter().filter(|d| d.abs() == 0.5).count();
        assert!(
            halves * 10 >= changes.len() * 9,
            "u{}: steps {changes:?}",
            c + 1
        );
        let mean_plateau = (steps + 1) as f64 / changes.len() as f64;
        assert!(
            mean_plateau >= 3.0,
            "u{}: plateaus {mean_plateau:.1} steps long",
            c + 1
        );
        // Narrow flanks: at each displacement, the ten passes agree within one half-pixel step.
        for (i, col) in table[c].iter().enumerate() {
            let (lo, hi) = col
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            assert!(hi - lo <= 0.5, "u{} at step {i}: spread {lo}..{hi}", c + 1);
        }
    }
}
