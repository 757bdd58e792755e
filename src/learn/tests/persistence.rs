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
        assert!(json.starts_with(r#"{"schema_version":3,"#));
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
        .replacen(r#""schema_version":3"#, r#""schema_version":999"#, 1);
    assert!(matches!(
        LearnerState::from_json(&json),
        Err(LearnError::FormatVersion {
            found: 999,
            expected: 3
        })
    ));
    // Versions 1 (the key was `format_version`) and 2 are still read, their floats written as
    // strings too (as they did when an approximate parser might have missed the number).
    for (key, version) in [("format_version", 1), ("schema_version", 2)] {
        let old = old_encoding(&state, key, version);
        let raw: serde_json::Value = serde_json::from_str(&old).unwrap();
        assert!(
            raw["units"][0]["w"][1].is_string(),
            "unit floats as strings"
        );
        let back = LearnerState::from_json(&old).unwrap();
        assert_eq!(back.format_version, version);
        assert_eq!(
            unit_bits(&back.units),
            unit_bits(&state.units),
            "a version-{version} file"
        );
        assert_eq!(back.config, state.config);
    }
    // A non-finite value comes out as `null` (no JSON number holds it) and is named on reading.
    let mut s = state.clone();
    s.units[2].theta[1] = f64::INFINITY;
    assert!(
        matches!(s.check_finite(), Err(LearnError::InvalidState { field, .. }) if field == "units[2].theta")
    );
    assert!(
        matches!(LearnerState::from_json(&s.to_json()), Err(LearnError::InvalidState { field, .. }) if field == "units[2].theta[1]")
    );
    // A string in a version-3 file is not a number.
    let v3_string = old_encoding(&state, "schema_version", 3);
    assert!(matches!(
        LearnerState::from_json(&v3_string),
        Err(LearnError::Json(_))
    ));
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

/// The bits of every float of `units`.
fn unit_bits(units: &[UnitRecord]) -> Vec<u64> {
    units
        .iter()
        .flat_map(|u| u.w.iter().chain(&u.theta).chain(&u.a))
        .map(|x| x.to_bits())
        .collect()
}

/// `state` as versions 1 and 2 could write it: the first key `key` = `version`, and every
/// unit's float after the first of each array a string holding its shortest round-trip form.
fn old_encoding(state: &LearnerState, key: &str, version: u32) -> String {
    let mut v = serde_json::to_value(state).unwrap();
    let obj = v.as_object_mut().unwrap();
    obj.remove("schema_version");
    obj.insert(key.into(), version.into());
    for unit in obj["units"].as_array_mut().unwrap() {
        for (_, values) in unit.as_object_mut().unwrap() {
            for x in values.as_array_mut().unwrap().iter_mut().skip(1) {
                *x = format!("{:?}", x.as_f64().unwrap()).into();
            }
        }
    }
    v.to_string()
}
