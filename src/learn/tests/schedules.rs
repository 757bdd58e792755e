//! The schedules of section IV driving the learners' parameters.

use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use nalgebra::Vector3;

#[test]
fn learn_schedules_drive_the_learners() {
    let mut ng = NeuralGas::new(NeuralGasConfig::default(), 0).unwrap();
    let p = ng.params();
    assert_eq!(
        (p.eps, p.eps_prime, p.width, p.width_prime, p.width_mix),
        (0.3, 0.9, 150.0, 50.0, 50.0)
    );
    // t = 2000: λ = 150 (1/150)^0.5 = √150, λ' = λ_mix = √50, ε = 0.3 (1/6)^0.5
    let p = ng.params_at(2000);
    assert!(close(p.width, 150f64.sqrt()) && close(p.width_prime, 50f64.sqrt()));
    assert!(close(p.eps, 0.3 / 6f64.sqrt()));
    assert_eq!(ng.params_at(4000).width, 1.0);
    assert_eq!(ng.params_at(10_000).eps, 0.05);
    // The step count advances and the parameters follow.
    let world = ToyWorld::default();
    let mut recall = Recall::new();
    let out = world
        .trial(&mut ng, &mut recall, &Vector3::new(0.0, 0.5, -1.2), true)
        .unwrap()
        .outcome
        .unwrap();
    assert_eq!(out.step, 0);
    assert_eq!(out.params.width, 150.0);
    assert_eq!(ng.params(), ng.params_at(1));
    // Fig. 9 scaling: λ and λ' scale with N / 300, λ_mix does not.
    let scaled = NeuralGas::new(
        NeuralGasConfig {
            units: 600,
            scale_lambda_with_n: true,
            ..NeuralGasConfig::default()
        },
        0,
    )
    .unwrap();
    let p = scaled.params();
    assert_eq!((p.width, p.width_prime, p.width_mix), (300.0, 100.0, 50.0));
    // The whole schedule scaled (the default reading) ends at 2 λ_f; the other reading
    // (`scale_lambda_final = false`) starts at 2 λ_i and ends at λ_f.
    let end = scaled.neural_gas_config().params_at(4000);
    assert!(
        close(end.width, 2.0) && close(end.width_prime, 2.0),
        "{end:?}"
    );
    let initial_only = NeuralGasConfig {
        units: 600,
        scale_lambda_with_n: true,
        scale_lambda_final: false,
        ..NeuralGasConfig::default()
    };
    let (p0, p_end) = (initial_only.params_at(0), initial_only.params_at(4000));
    assert_eq!((p0.width, p0.width_prime), (300.0, 100.0));
    assert!(
        close(p_end.width, 1.0) && close(p_end.width_prime, 1.0),
        "{p_end:?}"
    );
    assert!(initial_only.params_at(2000).width < scaled.neural_gas_config().params_at(2000).width);
    // SOM: σ' reaches 0.5 at t = 2000 and stays.
    let som = ExtendedSom::new(ExtendedSomConfig::default(), 0).unwrap();
    assert_eq!(som.params_at(0).width_prime, 2.5);
    assert_eq!(som.params_at(2000).width_prime, 0.5);
    assert_eq!(som.params_at(3500).width_prime, 0.5);
    assert!(close(som.params_at(2000).width, 2.5 * (0.004f64).sqrt()));
}
