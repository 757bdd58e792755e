//! The output-learning variants against each other.

use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn learn_tight_equals_collective_without_output_neighbours() {
    // With λ' = 0 (σ' = 0) only the winner learns its output, and for the winner (20) is an
    // identity: both schemes must give bit-identical networks.
    let world = ToyWorld::default();
    let ng = |ol| -> LearnerConfig {
        LearnerConfig::NeuralGas(NeuralGasConfig {
            units: 50,
            lambda_prime: Schedule::constant(0.0),
            output_learning: ol,
            init: world.init_ranges(),
            ..NeuralGasConfig::default()
        })
    };
    let som = |ol| -> LearnerConfig {
        LearnerConfig::ExtendedSom(ExtendedSomConfig {
            lattice: [4, 4, 3],
            sigma_prime: Schedule::constant(0.0),
            output_learning: ol,
            init: world.init_ranges(),
            ..ExtendedSomConfig::default()
        })
    };
    for make in [&ng as &dyn Fn(OutputLearning) -> LearnerConfig, &som] {
        let mut a = build(&make(OutputLearning::Collective), 1).unwrap();
        let mut b = build(&make(OutputLearning::TightCooperation), 1).unwrap();
        train(a.as_mut(), &world, &mut ChaCha8Rng::seed_from_u64(2), 300);
        train(b.as_mut(), &world, &mut ChaCha8Rng::seed_from_u64(2), 300);
        assert_eq!(state_bits(a.as_ref()), state_bits(b.as_ref()));
    }
}
