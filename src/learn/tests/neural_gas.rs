//! Hand-computed single steps of the neural gas: the ranking (2), the averaged output (16)-(18),
//! the collective step (3)-(10), tight cooperation (20)-(21), the small-`Δv` guard and
//! independent output learning (λ' = 0).

use super::fixtures::*;
use crate::learn::synthetic::ToyWorld;
use crate::learn::*;
use nalgebra::{Matrix3x4, Vector3, Vector4};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Neural gas with constant ε = ε' = 0.5, λ = λ' = λ_mix = 1, no truncation.
fn ng_const(units: usize) -> NeuralGasConfig {
    NeuralGasConfig {
        units,
        eps: Schedule::constant(0.5),
        eps_prime: Schedule::constant(0.5),
        lambda: Schedule::constant(1.0),
        lambda_prime: Schedule::constant(1.0),
        lambda_mix: Schedule::constant(1.0),
        cutoff: 0.0,
        ..NeuralGasConfig::default()
    }
}

/// The two units of the hand-computed neural-gas cases:
/// U0: w = (0,0,0,0), θ = (0,0,0), A = 0;  U1: w = (4,0,0,0), θ = (1,1,1), A row 0 = (0.1,0,0,0).
fn ng_pair(config: NeuralGasConfig) -> NeuralGas {
    let units = vec![
        unit([0.0; 4], [0.0; 3], 0, [0.0; 4]),
        unit([4.0, 0.0, 0.0, 0.0], [1.0; 3], 0, [0.1, 0.0, 0.0, 0.0]),
    ];
    NeuralGas::from_parts(config, 0, 0, units).unwrap()
}

/// u_target = (1,0,0,0): ‖w0 - u‖ = 1 < ‖w1 - u‖ = 3, so μ0 = U0 (k = 0), μ1 = U1 (k = 1).
fn u_pair() -> Vector4<f64> {
    Vector4::new(1.0, 0.0, 0.0, 0.0)
}

/// θ0 = (0.2, 0.1, 0), v0 = (1,1,0,0), θ1 = (1.2, 0.1, 0), v1 = (4,5,0,0):
/// Δθ01 = (1, 0, 0), Δv01 = (3, 4, 0, 0), ‖Δv01‖² = 25.
fn trial_pair() -> TrialData {
    TrialData {
        theta0: Vector3::new(0.2, 0.1, 0.0),
        v0: Vector4::new(1.0, 1.0, 0.0, 0.0),
        theta1: Vector3::new(1.2, 0.1, 0.0),
        v1: Vector4::new(4.0, 5.0, 0.0, 0.0),
    }
}

#[test]
fn learn_ng_ranking_eq2() {
    // u = 0; ‖w0‖ = 3, ‖w1‖ = 1, ‖w2‖ = 2, ‖w3‖ = 1 (a tie with w1: lower index first).
    let units = vec![
        unit([3.0, 0.0, 0.0, 0.0], [0.0; 3], 0, [0.0; 4]),
        unit([1.0, 0.0, 0.0, 0.0], [0.0; 3], 0, [0.0; 4]),
        unit([0.0, 2.0, 0.0, 0.0], [0.0; 3], 0, [0.0; 4]),
        unit([0.0, 0.0, -1.0, 0.0], [0.0; 3], 0, [0.0; 4]),
    ];
    let ng = NeuralGas::from_parts(ng_const(4), 0, 0, units).unwrap();
    let r = ng.recall(&Vector4::zeros()).unwrap();
    assert_eq!(r.ranking().collect::<Vec<_>>(), vec![1, 3, 2, 0]);
    assert_eq!(r.winner(), 1);
}

#[test]
fn learn_ng_partial_ranking_matches_full_sort() {
    // λ = λ' = λ_mix = 1, cutoff 1e-6: K = floor(1 · ln 1e6) + 1 = 14 ranks are sorted.
    let config = NeuralGasConfig {
        cutoff: 1e-6,
        ..ng_const(500)
    };
    let ng = NeuralGas::new(config, 3).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let world = ToyWorld::default();
    for _ in 0..20 {
        let u = world.observe(&world.random_angles(&mut rng));
        let r = ng.recall(&u).unwrap();
        let got: Vec<usize> = r.ranking().collect();
        assert_eq!(got.len(), 14);
        let mut all: Vec<(f64, usize)> = ng
            .reference_vectors()
            .iter()
            .enumerate()
            .map(|(i, w)| ((w - u).norm(), i))
            .collect();
        all.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let want: Vec<usize> = all[..14].iter().map(|&(_, i)| i).collect();
        assert_eq!(got, want);
    }
}

#[test]
fn learn_ng_coarse_eq16_and_fine_eq18() {
    let ng = ng_pair(ng_const(2));
    let r = ng.recall(&u_pair()).unwrap();
    // (1) per unit at u = (1,0,0,0):
    //   U0: θ + A (u - w) = 0
    //   U1: (1,1,1) + A1 (1-4, 0, 0, 0) = (1 + 0.1·(-3), 1, 1) = (0.7, 1, 1)
    // (17): g_mix(0) = 1, g_mix(1) = e^-1, s = 1 + e^-1
    // (16): θ0_out = (1·0 + e^-1 (0.7, 1, 1)) / (1 + e^-1)
    let e = e1();
    let f = e / (1.0 + e);
    assert_vec(ng.coarse(&r).as_slice(), &[0.7 * f, f, f]);
    assert!(close(r.mix_weight_sum(), 1.0 + e));
    // (18) with θ_prev = (0.2, 0.1, 0), v_n = (0.5, 2, 0, 0): u - v_n = (0.5, -2, 0, 0)
    //   s⁻¹ Σ g_mix A = (0 + e^-1 A1) / (1 + e^-1): row 0 = (0.1 f, 0, 0, 0)
    //   θ1 = θ_prev + (0.1 f · 0.5, 0, 0) = (0.2 + 0.05 f, 0.1, 0)
    let theta1 = ng
        .fine(
            &r,
            &Vector3::new(0.2, 0.1, 0.0),
            &Vector4::new(0.5, 2.0, 0.0, 0.0),
        )
        .unwrap();
    assert_vec(theta1.as_slice(), &[0.2 + 0.05 * f, 0.1, 0.0]);
}

#[test]
fn learn_ng_collective_step_eqs_3_to_10() {
    let mut ng = ng_pair(ng_const(2));
    let r = ng.recall(&u_pair()).unwrap();
    let out = ng.learn(&r, &trial_pair()).unwrap();
    assert_eq!(out.jacobian, JacobianUpdate::Applied);
    assert_eq!((out.step, out.winner, out.dv_norm), (0, 0, 5.0));
    assert_eq!((out.input_updates, out.output_updates), (2, 2));
    assert_eq!(ng.steps(), 1);
    let e = e1();
    let (u0, u1) = (ng.unit(0).unwrap(), ng.unit(1).unwrap());

    // U0, k = 0, g = g' = 1, ε' g' = 0.5:
    // (9): ΔA = (Δθ - A Δv) Δvᵀ / 25 = (1,0,0)(3,4,0,0) / 25: row 0 = (0.12, 0.16, 0, 0)
    // (5): A = 0 + 0.5 ΔA: row 0 = (0.06, 0.08, 0, 0)
    assert_vec(&row(&u0.a, 0), &[0.06, 0.08, 0.0, 0.0]);
    assert_vec(&row(&u0.a, 1), &[0.0; 4]);
    // (10) with the updated A and old w: v0 - w = (1,1,0,0), A (v0 - w) = (0.14, 0, 0)
    //   Δθ = (0.2, 0.1, 0) - 0 - (0.14, 0, 0) = (0.06, 0.1, 0)
    // (4): θ = 0 + 0.5 Δθ = (0.03, 0.05, 0)
    assert_vec(u0.theta.as_slice(), &[0.03, 0.05, 0.0]);
    // (3): w = 0 + 0.5 · 1 · (u - 0) = (0.5, 0, 0, 0)
    assert_vec(u0.w.as_slice(), &[0.5, 0.0, 0.0, 0.0]);

    // U1, k = 1, g = g' = e^-1, ε' g' = 0.5 e^-1:
    // (9): A1 Δv = (0.1 · 3, 0, 0) = (0.3, 0, 0); Δθ - A1 Δv = (0.7, 0, 0)
    //   ΔA = (0.7,0,0)(3,4,0,0) / 25: row 0 = (0.084, 0.112, 0, 0)
    // (5): A = (0.1, 0, 0, 0) + 0.5 e^-1 (0.084, 0.112, 0, 0) = (0.1 + 0.042 e^-1, 0.056 e^-1, 0, 0)
    assert_vec(&row(&u1.a, 0), &[0.1 + 0.042 * e, 0.056 * e, 0.0, 0.0]);
    // (10): v0 - w1 = (-3, 1, 0, 0); A (v0 - w1) = -3 (0.1 + 0.042 e^-1) + 0.056 e^-1
    //                                            = -0.3 - 0.07 e^-1
    //   Δθ = (0.2, 0.1, 0) - (1, 1, 1) - (-0.3 - 0.07 e^-1, 0, 0) = (-0.5 + 0.07 e^-1, -0.9, -1)
    // (4): θ = (1,1,1) + 0.5 e^-1 Δθ
    assert_vec(
        u1.theta.as_slice(),
        &[
            1.0 + 0.5 * e * (-0.5 + 0.07 * e),
            1.0 - 0.45 * e,
            1.0 - 0.5 * e,
        ],
    );
    // (3): w = 4 + 0.5 e^-1 (1 - 4) = 4 - 1.5 e^-1
    assert_vec(u1.w.as_slice(), &[4.0 - 1.5 * e, 0.0, 0.0, 0.0]);
}

#[test]
fn learn_ng_tight_cooperation_eqs_20_21() {
    let config = NeuralGasConfig {
        output_learning: OutputLearning::TightCooperation,
        ..ng_const(2)
    };
    let mut ng = ng_pair(config);
    let r = ng.recall(&u_pair()).unwrap();
    ng.learn(&r, &trial_pair()).unwrap();
    let e = e1();
    let (u0, u1) = (ng.unit(0).unwrap(), ng.unit(1).unwrap());
    // Winner U0 evaluates (9)-(10) exactly as in the collective case:
    //   ΔA0 row 0 = (0.12, 0.16, 0, 0), so A* = A0 + ΔA0: row 0 = (0.12, 0.16, 0, 0)
    //   A0 = (0.06, 0.08, 0, 0), Δθ0 = (0.06, 0.1, 0), θ* = θ0 + Δθ0 = (0.06, 0.1, 0)
    assert_vec(&row(&u0.a, 0), &[0.06, 0.08, 0.0, 0.0]);
    assert_vec(u0.theta.as_slice(), &[0.03, 0.05, 0.0]);
    // U1 is pulled (21): A1 += 0.5 e^-1 (A* - A1) = (0.1 + 0.5 e^-1 · 0.02, 0.5 e^-1 · 0.16, 0, 0)
    assert_vec(&row(&u1.a, 0), &[0.1 + 0.01 * e, 0.08 * e, 0.0, 0.0]);
    //   θ1 += 0.5 e^-1 (θ* - θ1) = (1 + 0.5 e^-1 (0.06 - 1), 1 + 0.5 e^-1 (0.1 - 1), 1 - 0.5 e^-1)
    assert_vec(
        u1.theta.as_slice(),
        &[1.0 - 0.47 * e, 1.0 - 0.45 * e, 1.0 - 0.5 * e],
    );
    // (3) is unchanged by the variant.
    assert_vec(u1.w.as_slice(), &[4.0 - 1.5 * e, 0.0, 0.0, 0.0]);
}

#[test]
fn learn_ng_small_dv_skips_jacobian_only() {
    let mut ng = ng_pair(ng_const(2));
    let r = ng.recall(&u_pair()).unwrap();
    // Δv = (0.3, 0.3, 0, 0): ‖Δv‖ = 0.424 < 0.5 pixel, so (9) is skipped.
    let trial = TrialData {
        v1: Vector4::new(1.3, 1.3, 0.0, 0.0),
        ..trial_pair()
    };
    let out = ng.learn(&r, &trial).unwrap();
    assert_eq!(out.jacobian, JacobianUpdate::SkippedSmallDv);
    assert!(close(out.dv_norm, 0.18f64.sqrt()));
    let e = e1();
    let (u0, u1) = (ng.unit(0).unwrap(), ng.unit(1).unwrap());
    // A unchanged.
    assert_eq!(u0.a, Matrix3x4::zeros());
    assert_vec(&row(&u1.a, 0), &[0.1, 0.0, 0.0, 0.0]);
    // (10) still applies: U0: Δθ = (0.2, 0.1, 0) - 0 - 0 -> θ = 0.5 Δθ = (0.1, 0.05, 0)
    assert_vec(u0.theta.as_slice(), &[0.1, 0.05, 0.0]);
    // U1: A (v0 - w1) = (-0.3, 0, 0): Δθ = (0.2,0.1,0) - (1,1,1) + (0.3,0,0) = (-0.5, -0.9, -1)
    assert_vec(
        u1.theta.as_slice(),
        &[1.0 - 0.25 * e, 1.0 - 0.45 * e, 1.0 - 0.5 * e],
    );
    // (3) still applies.
    assert_vec(u0.w.as_slice(), &[0.5, 0.0, 0.0, 0.0]);

    // Δv = 0 exactly: no division, no NaN.
    let r = ng.recall(&u_pair()).unwrap();
    let trial = TrialData {
        v1: trial_pair().v0,
        ..trial_pair()
    };
    let out = ng.learn(&r, &trial).unwrap();
    assert_eq!(out.jacobian, JacobianUpdate::SkippedSmallDv);
    assert_eq!(out.dv_norm, 0.0);
    let u0 = ng.unit(0).unwrap();
    assert!(u0.a.iter().chain(u0.theta.iter()).all(|x| x.is_finite()));
}

#[test]
fn learn_ng_non_collective_lambda_prime_zero() {
    // Fig. 8 (a): λ' = 0, so g'(0) = 1 and g'(1) = 0: only the winner learns its output.
    let config = NeuralGasConfig {
        lambda_prime: Schedule::constant(0.0),
        ..ng_const(2)
    };
    let mut ng = ng_pair(config);
    let r = ng.recall(&u_pair()).unwrap();
    // λ_mix keeps its schedule: the coarse output still averages both units.
    let f = e1() / (1.0 + e1());
    assert_vec(ng.coarse(&r).as_slice(), &[0.7 * f, f, f]);
    let out = ng.learn(&r, &trial_pair()).unwrap();
    assert_eq!((out.input_updates, out.output_updates), (2, 1));
    let (u0, u1) = (ng.unit(0).unwrap(), ng.unit(1).unwrap());
    assert_vec(u0.theta.as_slice(), &[0.03, 0.05, 0.0]);
    assert_eq!(u1.theta, Vector3::new(1.0, 1.0, 1.0));
    assert_vec(&row(&u1.a, 0), &[0.1, 0.0, 0.0, 0.0]);
    assert_vec(u1.w.as_slice(), &[4.0 - 1.5 * e1(), 0.0, 0.0, 0.0]);
}
