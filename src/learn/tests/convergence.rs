//! Convergence on the synthetic world, and the collective scheme against independent learning
//! and tight cooperation (Fig. 8, section V).

use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Mean and median Cartesian errors (m) after the coarse move and after one fine move, over
/// `n` test targets (no learning).
pub(super) fn evaluate(learner: &mut dyn Learner, world: &ToyWorld, n: usize) -> [f64; 4] {
    let mut rng = ChaCha8Rng::seed_from_u64(1_000_003);
    let mut recall = Recall::new();
    let mut coarse = Vec::with_capacity(n);
    let mut fine = Vec::with_capacity(n);
    for _ in 0..n {
        let target = world.random_angles(&mut rng);
        let e = world.trial(learner, &mut recall, &target, false).unwrap();
        coarse.push(e.coarse_m);
        fine.push(e.fine_m);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    [
        mean(&coarse),
        median(&mut coarse),
        mean(&fine),
        median(&mut fine),
    ]
}

/// Trains `config` on the toy world and returns `evaluate` after each step count in `stops`.
fn learning_curve(config: &LearnerConfig, stops: &[usize]) -> Vec<[f64; 4]> {
    let world = ToyWorld::default();
    let mut l = build(config, 21).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut done = 0;
    stops
        .iter()
        .map(|&stop| {
            train(l.as_mut(), &world, &mut rng, stop - done);
            done = stop;
            evaluate(l.as_mut(), &world, 500)
        })
        .collect()
}

pub(super) fn mm(e: &[f64; 4]) -> String {
    format!(
        "coarse mean {:.2} median {:.2} mm, fine mean {:.2} median {:.2} mm",
        e[0] * 1e3,
        e[1] * 1e3,
        e[2] * 1e3,
        e[3] * 1e3
    )
}

/// Convergence on the synthetic world (arm of 2 × 0.5 m, workspace about 1 m, two 560 × 480
/// cameras 2.5 m away, 0.5-pixel quantisation ≈ 1.7 mm at the workspace): errors over 500
/// fixed test targets, seeds fixed. Measured (seed 21/22):
///
/// | learner, t        | coarse mean | fine (1 move) mean | fine median |
/// |-------------------|-------------|--------------------|-------------|
/// | NG 300, t = 0     | 393 mm      | 395 mm             | 401 mm      |
/// | NG 300, t = 1000  | 43.5 mm     | 9.9 mm             | 7.5 mm      |
/// | NG 300, t = 4000  | 12.3 mm     | 2.45 mm            | 1.95 mm     |
/// | SOM 7³, t = 0     | 426 mm      | 424 mm             | 438 mm      |
/// | SOM 7³, t = 4000  | 12.3 mm     | 2.54 mm            | 2.12 mm     |
///
/// Asserted with margin: after 4000 steps fine mean < 3.5 mm and coarse mean < 18 mm.
#[test]
fn learn_ng_converges_on_synthetic_map() {
    let world = ToyWorld::default();
    let config = LearnerConfig::NeuralGas(NeuralGasConfig {
        init: world.init_ranges(),
        ..NeuralGasConfig::default()
    });
    let curve = learning_curve(&config, &[0, 1000, 4000]);
    for (t, e) in [0, 1000, 4000].iter().zip(&curve) {
        println!("NG t={t}: {}", mm(e));
    }
    assert!(curve[0][2] > 0.3, "untrained: {}", mm(&curve[0]));
    assert!(curve[1][2] < 0.015, "t=1000: {}", mm(&curve[1]));
    assert!(curve[2][2] < 0.0035, "t=4000: {}", mm(&curve[2]));
    assert!(curve[2][0] < 0.018, "t=4000: {}", mm(&curve[2]));
}

#[test]
fn learn_som_converges_on_synthetic_map() {
    let world = ToyWorld::default();
    let config = LearnerConfig::ExtendedSom(ExtendedSomConfig {
        init: world.init_ranges(),
        ..ExtendedSomConfig::default()
    });
    let curve = learning_curve(&config, &[0, 4000]);
    for (t, e) in [0, 4000].iter().zip(&curve) {
        println!("SOM t={t}: {}", mm(e));
    }
    assert!(curve[0][2] > 0.3, "untrained: {}", mm(&curve[0]));
    assert!(curve[1][2] < 0.0035, "t=4000: {}", mm(&curve[1]));
    assert!(curve[1][0] < 0.018, "t=4000: {}", mm(&curve[1]));
}

/// Fig. 8 and section V on the synthetic world (fine-move mean errors, measured):
/// NG collective 9.9 mm at t = 1000 vs independent (λ' = 0) 33 mm at t = 4000 and tight
/// cooperation 13.4 mm at t = 1000; SOM collective 4.2 mm vs tight cooperation 18.3 mm at
/// t = 1000. Asserted: "after only a few hundred trials the [collective] algorithm already
/// performs better than the independently learning system ever achieves", and collective
/// learning converges faster than tight cooperation.
#[test]
fn learn_collective_beats_independent_and_tight() {
    let world = ToyWorld::default();
    let ng = |lambda_prime, output_learning| {
        LearnerConfig::NeuralGas(NeuralGasConfig {
            init: world.init_ranges(),
            lambda_prime,
            output_learning,
            ..NeuralGasConfig::default()
        })
    };
    let collective = learning_curve(
        &ng(Schedule::new(50.0, 1.0), OutputLearning::Collective),
        &[1000],
    );
    let independent = learning_curve(
        &ng(Schedule::constant(0.0), OutputLearning::Collective),
        &[4000],
    );
    let tight = learning_curve(
        &ng(Schedule::new(50.0, 1.0), OutputLearning::TightCooperation),
        &[1000],
    );
    println!("NG collective t=1000: {}", mm(&collective[0]));
    println!("NG independent t=4000: {}", mm(&independent[0]));
    println!("NG tight t=1000: {}", mm(&tight[0]));
    assert!(collective[0][2] < independent[0][2]);
    assert!(collective[0][2] < tight[0][2]);
    let som = |output_learning| {
        LearnerConfig::ExtendedSom(ExtendedSomConfig {
            init: world.init_ranges(),
            output_learning,
            ..ExtendedSomConfig::default()
        })
    };
    let collective = learning_curve(&som(OutputLearning::Collective), &[1000]);
    let tight = learning_curve(&som(OutputLearning::TightCooperation), &[1000]);
    println!("SOM collective t=1000: {}", mm(&collective[0]));
    println!("SOM tight t=1000: {}", mm(&tight[0]));
    assert!(collective[0][2] < tight[0][2]);
}
