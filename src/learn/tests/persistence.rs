//! Saving, loading and resuming a learner bit-identically; bad states are rejected.

use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn learn_save_load_resume_is_bit_identical() {
    let world = ToyWorld::default();
    for config in [
        LearnerConfig::NeuralGas(NeuralGasConfig {
            init: world.init_ranges(),
            ..NeuralGasConfig::default()
        }),
        LearnerConfig::ExtendedSom(ExtendedSomConfig {
            init: world.init_ranges(),
            output_learning: OutputLearning::TightCooperation,
            ..ExtendedSomConfig::default()
        }),
    ] {
        let mut straight = build(&config, 11).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        train(straight.as_mut(), &world, &mut rng, 400);

        let mut first = build(&config, 11).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        train(first.as_mut(), &world, &mut rng, 200);
        let json = first.save_state().to_json();
        assert!(json.starts_with(r#"{"schema_version":2,"#));
        drop(first);
        let mut resumed = from_state(LearnerState::from_json(&json).unwrap()).unwrap();
        assert_eq!(resumed.steps(), 200);
        assert_eq!(resumed.config(), config);
        train(resumed.as_mut(), &world, &mut rng, 200);

        assert_eq!(resumed.steps(), 400);
        assert_eq!(state_bits(resumed.as_ref()), state_bits(straight.as_ref()));
    }
}

#[test]
fn learn_load_rejects_bad_states() {
    let state = build(&LearnerConfig::default(), 0).unwrap().save_state();
    let json = state
        .to_json()
        .replacen(r#""schema_version":2"#, r#""schema_version":999"#, 1);
    assert!(matches!(
        LearnerState::from_json(&json),
        Err(LearnError::FormatVersion {
            found: 999,
            expected: 2
        })
    ));
    // Version 1 (the key was `format_version`) is still read.
    let v1 = state
        .to_json()
        .replacen(r#""schema_version":2"#, r#""format_version":1"#, 1);
    assert_eq!(
        LearnerState::from_json(&v1).unwrap().units,
        state.units,
        "a version-1 file"
    );
    assert!(matches!(
        LearnerState::from_json("{"),
        Err(LearnError::Json(_))
    ));
    let mut s = state.clone();
    s.units[3].a[5] = f64::NAN;
    assert!(
        matches!(from_state(s), Err(LearnError::InvalidState { field, .. }) if field == "units[3].a")
    );
    let mut s = state.clone();
    s.units.pop();
    assert!(
        matches!(from_state(s), Err(LearnError::InvalidState { field, .. }) if field == "units")
    );
    let mut s = state;
    s.format_version = 0;
    assert!(matches!(
        from_state(s),
        Err(LearnError::FormatVersion { found: 0, .. })
    ));
}
