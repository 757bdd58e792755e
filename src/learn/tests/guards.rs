//! The guards: non-finite, out-of-range and stale inputs are rejected with a typed error before
//! anything changes; hostile inputs never produce a NaN or an infinity.

use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use nalgebra::{Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn learn_rejects_non_finite_and_stale_inputs() {
    let world = ToyWorld::default();
    for config in [
        LearnerConfig::default(),
        LearnerConfig::ExtendedSom(ExtendedSomConfig::default()),
    ] {
        rejects_non_finite_and_stale(&config, &world);
    }
    // Invalid configurations are rejected by build.
    rejects_invalid_configs();
}

/// The guards of `learn_rejects_non_finite_and_stale_inputs` for one learner (split out of the
/// test to keep functions under 80 lines; same checks, same order).
fn rejects_non_finite_and_stale(config: &LearnerConfig, world: &ToyWorld) {
    let mut l = build(config, 5).unwrap();
    let bad = Vector4::new(1.0, f64::NAN, 0.0, 0.0);
    assert!(matches!(
        l.recall(&bad),
        Err(LearnError::NonFinite {
            field: "u_target",
            ..
        })
    ));
    assert!(matches!(
        l.recall(&Vector4::new(1e12, 0.0, 0.0, 0.0)),
        Err(LearnError::OutOfRange {
            field: "u_target",
            ..
        })
    ));
    let u = world.observe(&Vector3::new(0.1, 0.5, -1.0));
    let r = l.recall(&u).unwrap();
    let theta0 = l.coarse(&r);
    assert!(matches!(
        l.fine(&r, &Vector3::new(f64::INFINITY, 0.0, 0.0), &u),
        Err(LearnError::NonFinite {
            field: "theta_prev",
            ..
        })
    ));
    assert!(matches!(
        l.fine(&r, &theta0, &bad),
        Err(LearnError::NonFinite { field: "v_n", .. })
    ));
    let good = TrialData {
        theta0,
        v0: u,
        theta1: theta0,
        v1: u,
    };
    rejects_non_finite_trials(l.as_mut(), &r, good, bad);
    l.learn(&r, &good).unwrap();
    // The recall is now stale.
    assert!(matches!(
        l.learn(&r, &good),
        Err(LearnError::StaleRecall { .. })
    ));
    assert!(matches!(
        l.fine(&r, &theta0, &u),
        Err(LearnError::StaleRecall { .. })
    ));
    assert!(matches!(
        l.learn(&Recall::new(), &good),
        Err(LearnError::StaleRecall { .. })
    ));
}

/// A learning step with a non-finite field of the trial is rejected, naming the field, and
/// changes nothing.
fn rejects_non_finite_trials(l: &mut dyn Learner, r: &Recall, good: TrialData, bad: Vector4<f64>) {
    let before = l.save_state();
    for (field, trial) in [
        (
            "trial.theta0",
            TrialData {
                theta0: Vector3::new(f64::NAN, 0.0, 0.0),
                ..good
            },
        ),
        ("trial.v0", TrialData { v0: bad, ..good }),
        (
            "trial.theta1",
            TrialData {
                theta1: Vector3::new(0.0, f64::NEG_INFINITY, 0.0),
                ..good
            },
        ),
        (
            "trial.v1",
            TrialData {
                v1: Vector4::new(0.0, 0.0, 0.0, f64::INFINITY),
                ..good
            },
        ),
    ] {
        match l.learn(r, &trial) {
            Err(LearnError::NonFinite { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    assert_eq!(l.save_state(), before, "a rejected step changes nothing");
}

/// Invalid configurations are rejected by build.
fn rejects_invalid_configs() {
    let bad = LearnerConfig::NeuralGas(NeuralGasConfig {
        units: 0,
        ..NeuralGasConfig::default()
    });
    assert!(
        matches!(build(&bad, 0), Err(LearnError::InvalidConfig { field, .. }) if field == "units")
    );
    let bad = LearnerConfig::ExtendedSom(ExtendedSomConfig {
        lattice: [7, 7, 0],
        ..ExtendedSomConfig::default()
    });
    assert!(
        matches!(build(&bad, 0), Err(LearnError::InvalidConfig { field, .. }) if field == "lattice")
    );
}

#[test]
fn learn_stays_finite_under_hostile_inputs() {
    // Random finite inputs up to the accepted limit, with Δv from 0 to huge: no NaN, no infinity.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut draw = |scale: f64| {
        use rand::RngExt;
        let x: f64 = rng.random::<f64>() * 2.0 - 1.0;
        x * scale
    };
    for config in [
        LearnerConfig::NeuralGas(NeuralGasConfig {
            units: 40,
            min_dv_px: MIN_DV_FLOOR,
            ..NeuralGasConfig::default()
        }),
        LearnerConfig::ExtendedSom(ExtendedSomConfig {
            lattice: [3, 3, 3],
            min_dv_px: MIN_DV_FLOOR,
            ..ExtendedSomConfig::default()
        }),
    ] {
        let mut l = build(&config, 1).unwrap();
        for i in 0..3000 {
            let scale = [1.0, 1e3, 1e9][i % 3];
            let v = |d: &mut dyn FnMut(f64) -> f64| {
                Vector4::new(d(scale), d(scale), d(scale), d(scale))
            };
            let u = v(&mut draw);
            let r = l.recall(&u).unwrap();
            let v0 = v(&mut draw);
            let tiny = [1e-6, 1e-3, 1.0][(i / 3) % 3];
            let v1 = v0 + Vector4::new(draw(tiny), draw(tiny), 0.0, 0.0);
            let trial = TrialData {
                theta0: Vector3::new(draw(scale), draw(scale), draw(scale)),
                v0,
                theta1: Vector3::new(draw(scale), draw(scale), draw(scale)),
                v1,
            };
            assert!(
                l.fine(&r, &trial.theta0, &v0)
                    .unwrap()
                    .iter()
                    .all(|x| x.is_finite())
            );
            l.learn(&r, &trial).unwrap();
        }
        let state = l.save_state();
        assert!(state.units.iter().all(|u| {
            u.w.iter()
                .chain(&u.theta)
                .chain(&u.a)
                .all(|x| x.is_finite())
        }));
        assert!(
            l.output(&Vector4::new(1e9, -1e9, 1e9, -1e9))
                .unwrap()
                .iter()
                .all(|x| x.is_finite())
        );
    }
}
