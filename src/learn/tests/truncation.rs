//! Truncation of the neighbourhood (`cutoff`) against the exact untruncated algorithm.

use super::convergence::{evaluate, mm};
use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn with_cutoff(config: &LearnerConfig, cutoff: f64) -> LearnerConfig {
    match config {
        LearnerConfig::NeuralGas(c) => LearnerConfig::NeuralGas(NeuralGasConfig {
            cutoff,
            ..c.clone()
        }),
        LearnerConfig::ExtendedSom(c) => LearnerConfig::ExtendedSom(ExtendedSomConfig {
            cutoff,
            ..c.clone()
        }),
        // The table has no neighbourhood to truncate.
        LearnerConfig::NearestTable(_) => config.clone(),
    }
}

fn paper_configs(world: &ToyWorld) -> [LearnerConfig; 2] {
    [
        LearnerConfig::NeuralGas(NeuralGasConfig {
            init: world.init_ranges(),
            ..NeuralGasConfig::default()
        }),
        LearnerConfig::ExtendedSom(ExtendedSomConfig {
            init: world.init_ranges(),
            ..ExtendedSomConfig::default()
        }),
    ]
}

/// One step from the same state with the default cutoff 1e-6 and without truncation: every
/// skipped unit has a weight below the cutoff, so it misses less than `cutoff` times its full
/// update. Checked per unit against bounds computed from the state before the step:
/// `|Δw| ≤ ε cutoff ‖u - w‖`, `|Δθ| ≤ 2 ε' cutoff ‖θ0 - θ - A (v0 - w)‖`,
/// `|ΔA| ≤ ε' cutoff ‖Δθ - A Δv‖ / ‖Δv‖`, and for the coarse output: the skipped mixing
/// weights sum to at most `N cutoff`, and `|Δθ0_out| ≤ 2 (s_full - s_cut) / s_full ·
/// max ‖θ_μ(u) - θ0_out‖`.
#[test]
fn learn_truncation_matches_untruncated_per_step() {
    let world = ToyWorld::default();
    for config in paper_configs(&world) {
        let mut trained = build(&config, 3).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut done = 0;
        for t in [0, 300, 1000, 2000, 3000, 4000] {
            train(trained.as_mut(), &world, &mut rng, t - done);
            done = t;
            let mut state = trained.save_state();
            state.config = with_cutoff(&config, 1e-6);
            let cut = from_state(state.clone()).unwrap();
            state.config = with_cutoff(&config, 0.0);
            let full = from_state(state).unwrap();
            let cutoff = 1e-6;
            for _ in 0..20 {
                let u = world.observe(&world.random_angles(&mut rng));
                let (rc, rf) = (cut.recall(&u).unwrap(), full.recall(&u).unwrap());
                assert_eq!(rc.winner(), rf.winner());
                // coarse output (16)
                let (oc, of) = (cut.coarse(&rc), full.coarse(&rf));
                let spread = (0..full.unit_count())
                    .map(|i| (full.unit(i).unwrap().output(&u) - of).norm())
                    .fold(0.0, f64::max);
                // every skipped mixing weight is below the cutoff
                let skipped = rf.mix_weight_sum() - rc.mix_weight_sum();
                assert!(
                    skipped <= full.unit_count() as f64 * cutoff,
                    "t={t}: {skipped:e}"
                );
                let tail = skipped / rf.mix_weight_sum();
                assert!(
                    (oc - of).norm() <= 2.0 * tail * spread + 1e-13,
                    "t={t}: coarse {:e} vs bound {:e}",
                    (oc - of).norm(),
                    2.0 * tail * spread
                );
                // one learning step
                let theta0 = of;
                let v0 = world.observe(&theta0);
                let theta1 = full.fine(&rf, &theta0, &v0).unwrap();
                let v1 = world.observe(&theta1);
                let trial = TrialData {
                    theta0,
                    v0,
                    theta1,
                    v1,
                };
                let (mut lc, mut lf) = (cut.clone_box(), full.clone_box());
                let p = lc.learn(&rc, &trial).unwrap().params;
                lf.learn(&rf, &trial).unwrap();
                let dv = v1 - v0;
                for i in 0..full.unit_count() {
                    let before = full.unit(i).unwrap();
                    let (a, b) = (lc.unit(i).unwrap(), lf.unit(i).unwrap());
                    let bw = p.eps * cutoff * (u - before.w).norm();
                    assert!((a.w - b.w).norm() <= bw + 1e-12, "t={t} unit {i} w");
                    let resid = theta0 - before.theta - before.a * (v0 - before.w);
                    let bt = 2.0 * p.eps_prime * cutoff * resid.norm();
                    assert!((a.theta - b.theta).norm() <= bt + 1e-14, "t={t} unit {i} θ");
                    let ba = if dv.norm() >= 0.5 {
                        p.eps_prime * cutoff * (theta1 - theta0 - before.a * dv).norm() / dv.norm()
                    } else {
                        0.0
                    };
                    assert!((a.a - b.a).norm() <= ba + 1e-16, "t={t} unit {i} A");
                }
            }
        }
    }
}

/// 4000 steps, both learners fed the same trials (those of the truncated one): the networks
/// stay close (measured for the neural gas: `w` within 4.3e-4 pixel, `θ` within 7.3e-6 rad,
/// coarse outputs within 1.8e-6 rad) and position equally well (identical to 0.01 mm). For the
/// SOM a near-tie of the winner (11) can eventually flip between the two, after which one unit
/// differs visibly (measured 1.6 pixel); so only the positioning errors are compared there.
#[test]
fn learn_truncation_matches_untruncated_over_training() {
    let world = ToyWorld::default();
    for config in paper_configs(&world) {
        let is_ng = matches!(config, LearnerConfig::NeuralGas(_));
        let mut a = build(&config, 3).unwrap();
        let mut b = build(&with_cutoff(&config, 0.0), 3).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (mut ra, mut rb) = (Recall::new(), Recall::new());
        let mut max_dcoarse = 0f64;
        for _ in 0..4000 {
            let u = world.observe(&world.random_angles(&mut rng));
            a.recall_into(&u, &mut ra).unwrap();
            b.recall_into(&u, &mut rb).unwrap();
            let theta0 = a.coarse(&ra);
            max_dcoarse = max_dcoarse.max((b.coarse(&rb) - theta0).amax());
            let v0 = world.observe(&theta0);
            let theta1 = a.fine(&ra, &theta0, &v0).unwrap();
            let v1 = world.observe(&theta1);
            let trial = TrialData {
                theta0,
                v0,
                theta1,
                v1,
            };
            a.learn(&ra, &trial).unwrap();
            b.learn(&rb, &trial).unwrap();
        }
        if is_ng {
            let (mut dw, mut dth) = (0f64, 0f64);
            for i in 0..a.unit_count() {
                let (x, y) = (a.unit(i).unwrap(), b.unit(i).unwrap());
                dw = dw.max((x.w - y.w).amax());
                dth = dth.max((x.theta - y.theta).amax());
            }
            assert!(
                dw < 1e-2 && dth < 1e-4 && max_dcoarse < 1e-4,
                "{dw} {dth} {max_dcoarse}"
            );
        }
        let (ea, eb) = (
            evaluate(a.as_mut(), &world, 500),
            evaluate(b.as_mut(), &world, 500),
        );
        for k in 0..4 {
            assert!(
                (ea[k] - eb[k]).abs() <= 0.02 * eb[k],
                "{} vs {}",
                mm(&ea),
                mm(&eb)
            );
        }
    }
}
