//! Side by side on the synthetic world (`visuomotor::learn::synthetic::ToyWorld`): a 3-joint arm
//! and two pinhole cameras with the detector's 0.5-pixel quantisation.

use super::compare::{Pair, library_config};
use super::model::{Kind, Params, Sched, Scheme};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use visuomotor::learn::TrialData;
use visuomotor::learn::synthetic::ToyWorld;

/// The schedules of the neural-gas cases, all distinct at every step: `ε < ε'`,
/// `λ > λ' > λ_mix` (`λ'` reaching its final value at `until = 1000`, the others at
/// `t_max = 1500`, so that 2000 trials also run on held final values).
pub fn neural_gas(scheme: Scheme, lambda_prime: Sched, input_box: ([f64; 4], [f64; 4])) -> Params {
    let world = ToyWorld::default();
    Params {
        kind: Kind::NeuralGas { units: 300 },
        scheme,
        t_max: 1500,
        eps: Sched::new(0.5, 0.02),
        eps_prime: Sched::new(0.8, 0.3),
        width: Sched::new(60.0, 1.5),
        width_prime: lambda_prime,
        width_mix: Sched::new(6.0, 0.4),
        min_dv_px: 1.0,
        input_box,
        output_box: (world.theta_min, world.theta_max),
        jacobian: 2e-3,
        cutoff: 0.0,
        scale_lambda_with_n: false,
        scale_final: true,
    }
}

/// The same for the extended SOM on an 8 × 6 × 5 lattice (distinct sides, so that a mixed-up
/// axis shows): `ε < ε'`, `σ > σ' > σ_mix` at every step.
pub fn som(scheme: Scheme, sigma_prime: Sched, input_box: ([f64; 4], [f64; 4])) -> Params {
    let world = ToyWorld::default();
    Params {
        kind: Kind::Som { lattice: [8, 6, 5] },
        scheme,
        t_max: 1500,
        eps: Sched::new(0.9, 0.02),
        eps_prime: Sched::new(0.95, 0.5),
        width: Sched::new(3.0, 0.6),
        width_prime: sigma_prime,
        width_mix: Sched::new(1.2, 0.2),
        min_dv_px: 1.0,
        input_box,
        output_box: (world.theta_min, world.theta_max),
        jacobian: 2e-3,
        cutoff: 0.0,
        scale_lambda_with_n: false,
        scale_final: true,
    }
}

/// The images of the world's two 560 × 480 cameras.
pub const IMAGES: ([f64; 4], [f64; 4]) = ([0.0; 4], [560.0, 480.0, 560.0, 480.0]);

/// `trials` trials of the world (targets uniform in its joint box, from a seed of their own):
/// recall, the coarse move, two fine moves (the second one only compared), the learning step;
/// the library and the reference compared all along.
pub fn drive(pair: &mut Pair, trials: usize) {
    let world = ToyWorld::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1000);
    for _ in 0..trials {
        let u = world.observe(&world.random_angles(&mut rng));
        let theta0 = pair.coarse(&u).unwrap();
        let v0 = world.observe(&theta0);
        let theta1 = pair.fine(&theta0, &v0).unwrap();
        let v1 = world.observe(&theta1);
        pair.fine(&theta1, &v1).unwrap();
        pair.learn(&TrialData {
            theta0,
            v0,
            theta1,
            v1,
        })
        .unwrap();
    }
}

/// [`drive`] for `trials` trials from a new pair (the learner's seed `seed`); returns the pair
/// for its deviations and counts.
pub fn run(name: &str, params: Params, seed: u64, trials: usize) -> Pair {
    let config = library_config(&params);
    let mut pair = Pair::new(name, params, &config, seed);
    drive(&mut pair, trials);
    eprintln!(
        "{name}: {} learning steps ({} skipped (9)), largest relative deviations: {}",
        pair.learned, pair.skipped, pair.dev
    );
    pair
}

/// A run of 2000 trials that must agree, with both branches of the `min_dv_px` test of (9)
/// taken.
pub fn agrees(name: &str, params: Params, seed: u64) {
    let pair = run(name, params, seed, 2000);
    assert_eq!(pair.learned, 2000);
    assert!(
        pair.skipped > 0 && pair.skipped < pair.learned,
        "{name}: (9) skipped in {} of {} steps: both branches must be exercised",
        pair.skipped,
        pair.learned
    );
}
